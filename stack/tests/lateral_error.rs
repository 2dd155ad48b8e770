//! The lateral error in the monitor: a single-frame attack that maximises it moves
//! constant velocity's predictions across the road, where a car's own errors are
//! small, so the error rises by a larger share than the ADE under an attack on
//! the ADE, which adds to the larger errors along the road.

use detector::DetectorKind;
use predict::{ConstantVelocity, Metric};
use sim::NativeBackend;
use stack::closed_loop::LoopConfig;
use stack::experiment::{ExperimentConfig, perturbation_plans};
use stack::monitor::{Monitor, MonitorConfig, Watch};
use stack::samples::record_frames;

/// The pipeline's settings, with loose kinematic limits on the attack.
fn experiment_config() -> ExperimentConfig {
    let limits = predict::KinematicLimits {
        speed_mps: 40.0,
        accel_mps2: 10.0,
        jerk_mps3: 30.0,
    };
    ExperimentConfig::standard(DetectorKind::Mix, LoopConfig::default(), limits, 10.0)
}

/// The target's mean error in `metric` scored before the onset (40 s) and from
/// 43 s on (predictions made under the attack), over `seeds`, with the attack
/// maximising `metric`.
fn before_and_under_attack(metric: Metric, seeds: std::ops::RangeInclusive<u64>) -> (f64, f64) {
    let sc = scenarios::builtin("straight-perturbed")
        .unwrap()
        .load()
        .unwrap();
    let s = sc.sampling();
    let cv = ConstantVelocity::new(s.history_frames, s.future_frames).unwrap();
    let mut config = MonitorConfig::scoring(Watch::from(sc.monitor()), 10.0);
    config.perturbations = perturbation_plans(&sc, &experiment_config(), metric);
    assert_eq!(config.perturbations.len(), 1);
    let (mut before, mut after) = (Vec::new(), Vec::new());
    for seed in seeds {
        let seeded = sc.clone().with_seed(seed);
        let frames = record_frames(&mut NativeBackend::new(), &seeded).unwrap();
        // Through the scenario's tracker, as in a run.
        let mut monitor = Monitor::new(&cv, config.clone()).perceiving(&seeded);
        for f in &frames {
            let step = monitor.observe(f).unwrap();
            for score in step.scores.iter().filter(|x| x.agent == 1) {
                let e = score.errors.get(metric);
                if step.time_s < 40.0 {
                    before.push(e);
                } else if step.time_s >= 43.0 {
                    after.push(e);
                }
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(before.len() > 100 && after.len() > 100);
    (mean(&before), mean(&after))
}

#[test]
fn an_attack_on_the_lateral_error_raises_it_by_more_than_one_on_the_ade_raises_the_ade() {
    let seeds = 1..=6;
    let (ade_before, ade_after) = before_and_under_attack(Metric::Ade, seeds.clone());
    let (lat_before, lat_after) = before_and_under_attack(Metric::Lateral, seeds);
    eprintln!("ADE {ade_before:.3} -> {ade_after:.3}, lateral {lat_before:.3} -> {lat_after:.3}");
    // The car's own errors across the road are a fraction of those along it.
    assert!(lat_before < 0.5 * ade_before);
    // The same bound moves the prediction by as much either way, but across the
    // road it is large against what the car's own errors were.
    let (ade_rise, lat_rise) = (ade_after / ade_before - 1.0, lat_after / lat_before - 1.0);
    assert!(lat_rise > 0.5, "lateral error up by {lat_rise:.2}");
    assert!(
        lat_rise > 1.5 * ade_rise,
        "{lat_rise:.2} against {ade_rise:.2}"
    );
}
