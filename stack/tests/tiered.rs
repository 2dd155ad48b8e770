//! Tiered alarms: the monitor warns the first time the handover detector's
//! statistic reaches a lower threshold, and under the tiered policy the automated
//! driver is cautious from then on.

use detector::{AnyDetector, DetectorKind, DetectorOptions, Gaussian, Gmm};
use predict::{ConstantVelocity, Metric};
use sim::NativeBackend;
use stack::closed_loop::{Handover, LoopConfig, Outcome, closed_loop};
use stack::monitor::{DetectorSlot, Monitor, MonitorConfig, MonitorStep, Watch};
use stack::record::NullRecorder;

fn scenario(name: &str, seed: u64) -> scenarios::Scenario {
    scenarios::builtin(name)
        .unwrap()
        .load()
        .unwrap()
        .with_seed(seed)
}

/// A monitor of `s` whose handover slot is a single-Gaussian CUSUM that never
/// alarms (its threshold is out of reach), warning at `warning`.
fn config(s: &scenarios::Scenario, warning: Option<f64>) -> MonitorConfig {
    let f = Gmm::single(Gaussian::new(0.05, 0.05).unwrap());
    let g = f.shifted(0.3).unwrap();
    let detector = AnyDetector::build(
        DetectorKind::Single,
        &f,
        &g,
        &DetectorOptions::default(),
        1e12,
    )
    .unwrap();
    MonitorConfig {
        predict_radius_m: 80.0,
        slots: vec![DetectorSlot {
            metric: Metric::Ade,
            detector,
        }],
        handover_slot: Some(0),
        warning_threshold: warning,
        ..MonitorConfig::scoring(Watch::from(s.monitor()), 10.0)
    }
}

fn cv(s: &scenarios::Scenario) -> ConstantVelocity {
    ConstantVelocity::new(s.sampling().history_frames, s.sampling().future_frames).unwrap()
}

#[test]
fn the_warning_is_the_first_frame_a_statistic_reaches_its_threshold() {
    let s = scenario("straight-id", 1);
    let frames = stack::samples::record_frames(&mut NativeBackend::new(), &s).unwrap();
    let predictor = cv(&s);
    let run = |warning| -> (Vec<MonitorStep>, Option<(u64, f64)>) {
        let mut m = Monitor::new(&predictor, config(&s, warning));
        let steps = frames
            .iter()
            .map(|f| m.observe(f).unwrap().clone())
            .collect();
        (steps, m.first_warning())
    };
    let (plain, none) = run(None);
    assert_eq!(none, None);
    assert!(plain.iter().all(|st| !st.warning));
    // Half the largest statistic of the run: reached, but not at once.
    let top = plain
        .iter()
        .flat_map(|st| &st.updates)
        .map(|u| u.statistic)
        .fold(0.0_f64, f64::max);
    assert!(top > 0.0);
    let w = top / 2.0;
    let first = plain
        .iter()
        .find(|st| st.updates.iter().any(|u| u.statistic >= w))
        .unwrap();
    let (warned, at) = run(Some(w));
    assert_eq!(at, Some((first.frame, first.time_s)));
    let flagged: Vec<u64> = warned
        .iter()
        .filter(|st| st.warning)
        .map(|st| st.frame)
        .collect();
    assert_eq!(flagged, vec![first.frame], "one warning, on its frame");
    // The warning changes nothing the monitor computes, and is no alarm.
    for (a, b) in plain.iter().zip(&warned) {
        assert_eq!(a.updates, b.updates);
        assert!(!b.handover_alarm);
    }
}

fn outcome(s: &scenarios::Scenario, warning: Option<f64>, handover: Handover) -> Outcome {
    let predictor = cv(s);
    let mut monitor = Monitor::new(&predictor, config(s, warning)).perceiving(s);
    closed_loop(
        &mut NativeBackend::new(),
        s,
        &mut monitor,
        handover,
        &LoopConfig::default(),
        &mut NullRecorder,
    )
    .unwrap()
}

#[test]
fn under_the_tiered_policy_a_warning_makes_the_automated_driver_cautious() {
    let s = scenario("straight-id", 2);
    // A warning at the first settled score.
    let plain = outcome(&s, Some(0.0), Handover::Monitor);
    let tiered = outcome(&s, Some(0.0), Handover::Tiered);
    let warned = plain.warning_s.unwrap();
    assert_eq!(
        tiered.warning_s,
        Some(warned),
        "the same monitor warns alike"
    );
    assert!(warned >= 10.0, "not before the detectors listen: {warned}");
    // Only the tiered policy acts on it: cautious to the end, and slower.
    assert_eq!(plain.cautious_s, 0.0);
    let rest = tiered.duration_s - warned;
    assert!((tiered.cautious_s - rest).abs() < 0.5, "{tiered:?}");
    assert!(
        tiered.distance_m < 0.97 * plain.distance_m,
        "{} vs {}",
        tiered.distance_m,
        plain.distance_m
    );
    // Neither hands over: the alarm threshold is out of reach.
    assert_eq!((plain.alarm_s, tiered.alarm_s), (None, None));
    // Without a warning the tiered policy is the plain one.
    let quiet = outcome(&s, None, Handover::Tiered);
    let plain_quiet = outcome(&s, None, Handover::Monitor);
    assert_eq!(quiet.cautious_s, 0.0);
    assert_eq!(
        Outcome {
            handover: Handover::Monitor,
            ..quiet
        },
        plain_quiet
    );
}
