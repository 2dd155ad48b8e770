//! The rear-end conflict of phantom braking, measured: a predictor that sends the
//! cars of the next lane into the ego's puts phantom leaders in its corridor, the
//! ego brakes hard for them, and the follower's time-to-collision says how close
//! the car behind came to running into it.

use predict::{ConstantVelocity, Point, PredictError, Predictor, PredictorKind};
use sim::NativeBackend;
use stack::closed_loop::{Handover, LoopConfig, Outcome, SEVERE_TTC_S, closed_loop};
use stack::monitor::{Monitor, MonitorConfig, Watch};
use stack::record::NullRecorder;

/// Dense three-lane traffic, with a car placed close behind the ego that wants
/// to go faster than it (and may not change lanes), so it follows the ego.
const DENSE_STRAIGHT: &str = r#"
[scenario]
name = "dense-straight"
description = "dense three-lane traffic with a car close behind the ego"
seed = 1
duration_s = 40.0
[sampling]
preset = "apolloscape"
[road]
layout = "straight"
lanes = 3
lane_width_m = 3.5
length_m = 2000.0
speed_limit_mps = 30.0
[traffic]
vehicles = 60
inflow_vph = 3600.0
desired_speed_mps = { mean = 24.0, std = 2.0 }
[traffic.driver]
time_headway_s = { min = 0.8, max = 2.2 }
max_accel_mps2 = { min = 1.0, max = 2.5 }
comfort_decel_mps2 = { min = 1.5, max = 3.0 }
accel_noise_mps2 = 1.2
accel_noise_s = 6.0
reaction_s = { min = 0.5, max = 1.2 }
[ego]
lane = 1
position_m = 300.0
speed_mps = 22.0
desired_speed_mps = 22.0
[[agents]]
id = 1
lane = 1
position_m = 285.0
speed_mps = 22.0
desired_speed_mps = 27.0
[monitor]
radius_m = 40.0
[perception]
position_noise_m = { min = 0.05, max = 0.5 }
correlation_s = 0.3
"#;

/// Constant velocity, but every road user is predicted to move one lane to the
/// right within a second: the cars of the lane left of the ego are predicted
/// into its path.
struct IntoTheNextLane(ConstantVelocity);

impl Predictor for IntoTheNextLane {
    fn kind(&self) -> PredictorKind {
        PredictorKind::Cv
    }
    fn history_len(&self) -> usize {
        self.0.history_len()
    }
    fn horizon(&self) -> usize {
        self.0.horizon()
    }
    fn predict_into(&self, history: &[Point], out: &mut Vec<Point>) -> Result<(), PredictError> {
        self.0.predict_into(history, out)?;
        for (k, p) in out.iter_mut().enumerate() {
            let share = ((k + 1) as f64 / 2.0).min(1.0);
            *p = p.plus(Point::new(0.0, -3.5 * share));
        }
        Ok(())
    }
}

/// The run of seed `seed` without a handover, the ego planning with `predictor`.
fn outcome(seed: u64, predictor: &dyn Predictor) -> Outcome {
    let s = scenarios::Scenario::from_toml_str(DENSE_STRAIGHT, "dense-straight")
        .unwrap()
        .with_seed(seed);
    let config = MonitorConfig {
        predict_radius_m: 80.0,
        ..MonitorConfig::scoring(Watch::from(s.monitor()), 10.0)
    };
    let mut monitor = Monitor::new(predictor, config).perceiving(&s);
    closed_loop(
        &mut NativeBackend::new(),
        &s,
        &mut monitor,
        Handover::Never,
        &LoopConfig::default(),
        &mut NullRecorder,
    )
    .unwrap()
}

#[test]
fn phantom_braking_doubles_the_hard_brakes_and_followers_who_see_the_gap_at_once_keep_clear() {
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let phantom = IntoTheNextLane(ConstantVelocity::new(6, 6).unwrap());
    let (mut measured, mut brakes, mut closest) = (0, (0, 0), f64::INFINITY);
    for seed in 1..=40 {
        let (a, b) = (outcome(seed, &cv), outcome(seed, &phantom));
        brakes = (brakes.0 + a.hard_brakes, brakes.1 + b.hard_brakes);
        for o in [&a, &b] {
            let severe = o.min_rear_ttc_s.is_some_and(|t| t < SEVERE_TTC_S);
            assert_eq!(
                severe,
                o.time_below_severe_rear_ttc_s > 0.0,
                "seed {seed}: {o:?}"
            );
        }
        if let Some(t) = b.min_rear_ttc_s {
            measured += 1;
            closest = closest.min(t);
        }
    }
    assert!(
        brakes.1 > 2 * brakes.0,
        "hard brakes cv / phantom {brakes:?}"
    );
    assert!(
        measured >= 35,
        "a follower closed in on {measured} of 40 runs"
    );
    // A follower sees its leader's speed one reaction time late but the gap at
    // once, and the gap alone brakes it in time (docs/limits.md): the rear-end
    // conflict of the paper's Fig. 4 does not arise in the native simulator.
    assert!(
        closest >= SEVERE_TTC_S,
        "closest follower's time-to-collision {closest} s"
    );
}
