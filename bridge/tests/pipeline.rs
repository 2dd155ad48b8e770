//! The full pipeline on each Python backend: predictor, monitor, calibrated
//! detectors and the closed loop with its three handover policies.

use detector::{DetectorKind, DetectorOptions, McOptions};
use predict::{ConstantVelocity, KinematicLimits, Metric, Search};
use sim::{BackendKind, TrafficBackend};
use stack::calibration::{CalibrationSpec, Pools, calibrate_detectors, collect_pools};
use stack::closed_loop::{Handover, LoopConfig};
use stack::experiment::{ExperimentConfig, run_experiment};
use stack::monitor::{MonitorConfig, Watch};
use stack::record::MemoryRecorder;

fn pipeline(backend: BackendKind, scenario: &str) {
    let id = scenarios::builtin("straight-id").unwrap().load().unwrap();
    let ood = scenarios::builtin(scenario).unwrap().load().unwrap();
    let s = ood.sampling();
    let cv = ConstantVelocity::new(s.history_frames, s.future_frames).unwrap();
    let pools_of = |sc: &scenarios::Scenario| {
        let config = MonitorConfig::scoring(Watch::from(sc.monitor()), 10.0);
        let mut world = bridge::backend(backend).unwrap();
        collect_pools(world.as_mut(), sc, [1], &cv, &config).unwrap()
    };
    let (pre, post) = (pools_of(&id), pools_of(&ood));
    // The errors of the backend's own traffic, ID against OOD.
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (pre_ade, post_ade) = (pre.values(Metric::Ade).0, post.values(Metric::Ade).1);
    assert!(
        mean(&post_ade) > mean(&pre_ade),
        "{backend}: OOD {} vs ID {}",
        mean(&post_ade),
        mean(&pre_ade)
    );
    let spec = CalibrationSpec {
        detectors: vec![DetectorKind::Mix, DetectorKind::ZScore],
        metric: Metric::Ade,
        mtfa_frames: 500.0,
        mc: McOptions {
            trials: 200,
            seed: 1,
            max_len: 5000,
        },
        options: DetectorOptions {
            window: 20,
            ..DetectorOptions::default()
        },
        max_k: 2,
        block_frames: Some(30),
    };
    let calibration =
        calibrate_detectors(&Pools::streams(&pre.pre, Metric::Ade), &post_ade, &spec).unwrap();
    let config = ExperimentConfig {
        handover: DetectorKind::Mix,
        loop_config: LoopConfig::default(),
        predict_radius_m: 80.0,
        perturbation_limits: KinematicLimits {
            speed_mps: 40.0,
            accel_mps2: 10.0,
            jerk_mps3: 30.0,
        },
        perturbation_search: Search::Gradient { steps: 4 },
        settle_s: 10.0,
        score_frames: None,
        fusion: stack::monitor::Fusion::Max,
    };
    let mut make = || bridge::backend(backend).map(|b| b as Box<dyn TrafficBackend>);
    let mut recorder = MemoryRecorder::default();
    let (result, world) =
        run_experiment(&mut make, &ood, &cv, &calibration, &config, &mut recorder).unwrap();
    // Viewers get the road even from a backend that cannot draw it itself.
    let road = &recorder
        .info
        .as_ref()
        .expect("the run announced itself")
        .road;
    assert!(
        !road.is_empty() && road.iter().all(|l| l.len() >= 2),
        "{backend}: lane lines for the recording"
    );
    assert_eq!(world.kind(), backend);
    assert_eq!(result.backend, backend);
    let policies: Vec<Handover> = result.outcomes.iter().map(|o| o.handover).collect();
    assert_eq!(
        policies,
        [Handover::Monitor, Handover::Never, Handover::Oracle]
    );
    assert!(
        result
            .outcomes
            .iter()
            .all(|o| (o.duration_s - ood.duration_s()).abs() < 1e-6)
    );
    assert_eq!(result.detectors.len(), 2);
    assert!(
        !result.stream.is_empty(),
        "{backend}: the monitor scored predictions"
    );
    // The oracle hands over at the onset the run reached (derived from the
    // frames, on any backend); the monitored run used the same code.
    let oracle = &result.outcomes[2];
    assert!(
        oracle.onset_s.is_some(),
        "{backend}: the junction is reached"
    );
    assert_eq!(oracle.alarm_s, oracle.onset_s);
}

#[test]
fn the_full_pipeline_runs_on_sumo() {
    pipeline(BackendKind::Sumo, "intersection-ood");
}

#[test]
fn the_full_pipeline_runs_on_highway_env() {
    pipeline(BackendKind::HighwayEnv, "intersection-ood");
}
