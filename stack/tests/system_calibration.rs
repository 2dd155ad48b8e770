//! System-level calibration on simulated in-distribution driving: the handover's
//! false-alarm rate over every watched agent meets its target on held-out runs.

use detector::{DetectorKind, DetectorOptions, McOptions};
use predict::{ConstantVelocity, Metric, Predictor};
use sim::BackendKind;
use stack::WorldBackends;
use stack::calibration::{CalibrationSpec, Pools, calibrate_detectors, collect_pools};
use stack::experiment::ExperimentConfig;
use stack::monitor::{MonitorConfig, Watch};
use stack::system_calibration::{ReferenceRuns, SystemSpec, calibrate_system};

fn scenario(name: &str) -> scenarios::Scenario {
    scenarios::builtin(name).unwrap().load().unwrap()
}

/// The loop of every pipeline run, with generous perturbation limits.
fn experiment() -> ExperimentConfig {
    ExperimentConfig::standard(
        DetectorKind::Mix,
        stack::closed_loop::LoopConfig::default(),
        predict::KinematicLimits {
            speed_mps: 40.0,
            accel_mps2: 10.0,
            jerk_mps3: 30.0,
        },
        10.0,
    )
}

/// System-level calibration of one `kind` detector between N(1, 0.5²) and
/// N(2, 0.5²) on `reference`, watched with constant velocity.
fn calibrate_one(
    reference: &scenarios::Scenario,
    kind: DetectorKind,
    target: &SystemSpec,
) -> anyhow::Result<Vec<stack::system_calibration::SystemThreshold>> {
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let f = detector::Gmm::single(detector::Gaussian::new(1.0, 0.5).unwrap());
    let g = detector::Gmm::single(detector::Gaussian::new(2.0, 0.5).unwrap());
    let slot = stack::monitor::DetectorSlot {
        metric: Metric::Ade,
        detector: detector::AnyDetector::build(kind, &f, &g, &DetectorOptions::default(), 5.0)
            .unwrap(),
    };
    let experiment = experiment();
    let runs = ReferenceRuns {
        backends: &WorldBackends,
        reference,
        backend: BackendKind::Native,
        predictor: &cv as &dyn Predictor,
        experiment: &experiment,
    };
    calibrate_system(&runs, vec![slot], &DetectorOptions::default(), target)
}

#[test]
fn system_thresholds_meet_the_target_on_held_out_runs() {
    let (id, ood) = (scenario("straight-id"), scenario("straight-deceptive"));
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let pool_config =
        |s: &scenarios::Scenario| MonitorConfig::scoring(Watch::from(s.monitor()), 10.0);
    let mut world = sim::NativeBackend::new();
    let pre = collect_pools(&mut world, &id, 1..4, &cv, &pool_config(&id)).unwrap();
    let post = collect_pools(&mut world, &ood, 1..4, &cv, &pool_config(&ood)).unwrap();
    // A target of 4 false handovers per hour: 20 h give some 80 alarms.
    let per_hour = 4.0;
    let frames_per_hour = 3600.0 / 0.5;
    let spec = CalibrationSpec {
        detectors: vec![DetectorKind::Mix, DetectorKind::ChiSquare],
        metric: Metric::Ade,
        mtfa_frames: frames_per_hour / per_hour,
        mc: McOptions {
            trials: 300,
            seed: 1,
            max_len: 100_000,
        },
        options: DetectorOptions::default(),
        max_k: 3,
        block_frames: Some(30),
    };
    let calibration = calibrate_detectors(
        &Pools::streams(&pre.pre, Metric::Ade),
        &post.values(Metric::Ade).1,
        &spec,
    )
    .unwrap();
    let experiment = experiment();
    let runs = ReferenceRuns {
        backends: &WorldBackends,
        reference: &id,
        backend: BackendKind::Native,
        predictor: &cv as &dyn Predictor,
        experiment: &experiment,
    };
    // Tiered alarms: a warning three times as often, on the same runs.
    let warning_per_hour = 3.0 * per_hour;
    let target = SystemSpec {
        per_hour,
        warning_per_hour: Some(warning_per_hour),
        hours: 20.0,
        validation_hours: 20.0,
        first_seed: 500,
    };
    let slots: Vec<_> = calibration
        .detectors
        .iter()
        .map(|d| d.slot.clone())
        .collect();
    let found = calibrate_system(&runs, slots.clone(), &spec.options, &target).unwrap();
    let mix = &found[0];
    assert_eq!(mix.detector, DetectorKind::Mix);
    assert!(mix.feasible);
    // On the calibration runs the rate is at most the target, and held-out runs
    // bear it out: the target lies in their 95 % interval.
    assert!(mix.calibration.per_hour <= per_hour, "{mix:?}");
    let (lo, hi) = mix.validation.ci95_per_hour;
    assert!(lo <= per_hour && per_hour <= hi, "{mix:?}");
    assert!(mix.validation.alarms >= 30, "{mix:?}");
    // The warning comes lower, at its own rate, borne out on the same held-out runs.
    let warning = mix.warning.as_ref().unwrap();
    assert!(
        warning.feasible && warning.threshold < mix.threshold,
        "{mix:?}"
    );
    assert!(
        warning.calibration.per_hour <= warning_per_hour,
        "{warning:?}"
    );
    assert!(
        warning.calibration.alarms > mix.calibration.alarms,
        "{warning:?}"
    );
    let (lo, hi) = warning.validation.ci95_per_hour;
    assert!(
        lo <= warning_per_hour && warning_per_hour <= hi,
        "{warning:?}"
    );
    // Never above the alarm's threshold, whatever the detector.
    let chi = &found[1];
    assert!(
        chi.warning.as_ref().unwrap().threshold <= chi.threshold,
        "{chi:?}"
    );
}

#[test]
fn a_reference_that_scores_nobody_is_refused_rather_than_given_a_zero_threshold() {
    // Nobody is ever within a metre of the ego.
    let text = scenarios::builtin("straight-id")
        .unwrap()
        .toml
        .replace("radius_m = 60.0", "radius_m = 1.0");
    let lonely = scenarios::Scenario::from_toml_str(&text, "lonely.toml").unwrap();
    let target = SystemSpec {
        per_hour: 1.0,
        warning_per_hour: None,
        hours: 0.1,
        validation_hours: 0.1,
        first_seed: 1,
    };
    let err = calibrate_one(&lonely, DetectorKind::Mix, &target)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("nothing to calibrate the handover on"),
        "{err}"
    );
}

#[test]
fn a_reference_whose_runs_end_at_their_onset_still_gets_the_hours_asked() {
    // `intersection-ood` is its own reference, each run ending at its derived
    // onset (some 20-40 s of listening of its 90 s): runs reckoned from its whole
    // duration would give about a third of the hours.
    let reference = scenario("intersection-ood");
    // A target no run reaches in so few hours: no alarm ends a run's listening, so
    // the rates' hours are the runs' whole listening time.
    let target = SystemSpec {
        per_hour: 1.0,
        warning_per_hour: None,
        hours: 0.3,
        validation_hours: 0.2,
        first_seed: 1,
    };
    let found = calibrate_one(&reference, DetectorKind::Single, &target).unwrap();
    let single = &found[0];
    assert_eq!(single.calibration.alarms, 0, "{single:?}");
    assert!(single.calibration.hours >= 0.3, "{single:?}");
    assert!(single.validation.hours >= 0.2, "{single:?}");
    // Topped up in rounds sized from the runs before: not far beyond what was asked.
    assert!(single.calibration.hours < 0.45, "{single:?}");
}
