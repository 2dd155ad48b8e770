//! Harm in the closed loop depends on predictions: at an intersection the
//! automated ego takes the right of way from where it predicts crossing traffic
//! will be, so a predictor that misses the traffic sends it into conflicts; the
//! human who takes over drives as the simulator's own drivers do. On a straight
//! road a predictor that sends cars into the ego's path brakes it for nothing,
//! and the follower's time-to-collision measures the rear-end conflict.

use predict::{ConstantVelocity, Point, PredictError, Predictor, PredictorKind};
use sim::NativeBackend;
use stack::closed_loop::{Handover, LoopConfig, Outcome, SEVERE_TTC_S, closed_loop};
use stack::monitor::{Monitor, MonitorConfig, Watch};
use stack::record::NullRecorder;

/// A busy junction reached within seconds: a short west arm for the ego, who
/// turns left across traffic from every arm.
const BUSY_JUNCTION: &str = r#"
[scenario]
name = "busy-junction"
description = "a busy four-way intersection the ego reaches at once"
seed = 4
duration_s = 60.0
[sampling]
preset = "apolloscape"
[road]
layout = "intersection"
lanes = 1
arm_length_m = 150.0
speed_limit_mps = 13.0
[traffic]
vehicles = 12
inflow_vph = 200.0
desired_speed_mps = { mean = 12.0, std = 1.0 }
turns = { left = 0.25, straight = 0.5, right = 0.25 }
[traffic.driver]
time_headway_s = { min = 0.8, max = 2.2 }
max_accel_mps2 = { min = 1.0, max = 2.5 }
comfort_decel_mps2 = { min = 1.5, max = 3.0 }
accel_noise_mps2 = 1.2
accel_noise_s = 6.0
reaction_s = { min = 0.5, max = 1.2 }
[ego]
arm = "west"
lane = 0
position_m = 60.0
speed_mps = 10.0
desired_speed_mps = 12.0
turn = "left"
[monitor]
radius_m = 40.0
[ood]
onset_s = 0.0
[perception]
position_noise_m = { min = 0.05, max = 0.5 }
correlation_s = 0.3
"#;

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

fn scenario(name: &str) -> scenarios::Scenario {
    let fixture = match name {
        "busy-junction" => Some(BUSY_JUNCTION),
        "dense-straight" => Some(DENSE_STRAIGHT),
        _ => None,
    };
    match fixture {
        Some(toml) => scenarios::Scenario::from_toml_str(toml, name).unwrap(),
        None => scenarios::builtin(name).unwrap().load().unwrap(),
    }
}

/// A predictor that expects every road user to stand where it was last seen.
struct Standing(usize, usize);

impl Predictor for Standing {
    fn kind(&self) -> PredictorKind {
        PredictorKind::Cv
    }
    fn history_len(&self) -> usize {
        self.0
    }
    fn horizon(&self) -> usize {
        self.1
    }
    fn predict_into(&self, history: &[Point], out: &mut Vec<Point>) -> Result<(), PredictError> {
        out.clear();
        out.extend(std::iter::repeat_n(history[history.len() - 1], self.1));
        Ok(())
    }
}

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

/// The outcome of `name` with `seed` in closed loop under `handover`, the ego
/// planning with `predictor`'s predictions of its neighbours within 80 m, seen
/// through the scenario's tracker.
fn outcome(name: &str, seed: u64, predictor: &dyn Predictor, handover: Handover) -> Outcome {
    let s = scenario(name).with_seed(seed);
    let config = MonitorConfig {
        predict_radius_m: 80.0,
        ..MonitorConfig::scoring(Watch::from(s.monitor()), 10.0)
    };
    let mut monitor = Monitor::new(predictor, config).perceiving(&s);
    let mut world = NativeBackend::new();
    closed_loop(
        &mut world,
        &s,
        &mut monitor,
        handover,
        &LoopConfig::default(),
        &mut NullRecorder,
    )
    .unwrap()
}

/// Runs among `seeds` with a collision, and with a time-to-collision below 1.5 s.
fn harmed(
    name: &str,
    seeds: std::ops::RangeInclusive<u64>,
    predictor: &dyn Predictor,
    handover: Handover,
) -> (usize, usize) {
    let outcomes: Vec<Outcome> = seeds
        .map(|seed| outcome(name, seed, predictor, handover))
        .collect();
    let collided = outcomes.iter().filter(|o| o.collisions > 0).count();
    let close = outcomes
        .iter()
        .filter(|o| o.min_ttc_s.is_some_and(|t| t < SEVERE_TTC_S))
        .count();
    (collided, close)
}

#[test]
fn a_predictor_blind_to_crossing_traffic_sends_the_ego_into_conflicts() {
    let sampling = *scenario("busy-junction").sampling();
    let (l_i, l_o) = (sampling.history_frames, sampling.future_frames);
    let cv = ConstantVelocity::new(l_i, l_o).unwrap();
    let standing = Standing(l_i, l_o);
    let seeds = 1..=100;
    let with_cv = harmed("busy-junction", seeds.clone(), &cv, Handover::Never);
    let blind = harmed("busy-junction", seeds.clone(), &standing, Handover::Never);
    // Crossing drivers brake for an ego that drives in without the right of way,
    // so most of its misjudgements end as close calls rather than collisions.
    assert!(
        blind.0 > with_cv.0 && blind.1 >= with_cv.1 + 15,
        "runs with a collision, and with a time-to-collision below 1.5 s: {blind:?} \
         expecting everyone to stand, {with_cv:?} with cv"
    );
    // The simulator's own driver, handed control at the start, takes the right of
    // way as every simulated driver does.
    let human = harmed("busy-junction", seeds, &standing, Handover::Oracle);
    assert!(human.0 < blind.0, "{human:?} with the human vs {blind:?}");
}

#[test]
fn conflicts_short_of_a_collision_are_measured_at_the_junction() {
    let sampling = *scenario("busy-junction").sampling();
    let standing = Standing(sampling.history_frames, sampling.future_frames);
    let (mut crashed, mut clear) = (Vec::new(), Vec::new());
    for seed in 1..=40 {
        let o = outcome("busy-junction", seed, &standing, Handover::Never);
        let pet = o.min_pet_s.expect("the ego crosses the box of every run");
        assert!(pet >= 0.0 && o.time_below_severe_ttc_s >= 0.0);
        if o.collisions > 0 {
            &mut crashed
        } else {
            &mut clear
        }
        .push(pet);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    assert!(!crashed.is_empty() && !clear.is_empty());
    let severe = crashed
        .iter()
        .chain(&clear)
        .filter(|&&p| p < SEVERE_TTC_S)
        .count();
    assert!(
        severe > 0,
        "no run with a post-encroachment time below 1.5 s"
    );
    let (crashed, clear) = (median(&mut crashed), median(&mut clear));
    assert!(
        crashed < clear,
        "median post-encroachment time {crashed} s with a collision, {clear} s without"
    );
    // A road without an intersection has no post-encroachment time.
    let cv = ConstantVelocity::new(sampling.history_frames, sampling.future_frames).unwrap();
    assert_eq!(
        outcome("straight-id", 1, &cv, Handover::Never).min_pet_s,
        None
    );
}

#[test]
fn the_takeover_time_is_drawn_per_seed_and_shared_by_the_policies() {
    let sampling = *scenario("straight-deceptive").sampling();
    let cv = ConstantVelocity::new(sampling.history_frames, sampling.future_frames).unwrap();
    let (a, b) = (
        outcome("straight-deceptive", 3, &cv, Handover::Oracle),
        outcome("straight-deceptive", 3, &cv, Handover::Never),
    );
    assert_eq!(a.takeover_s, b.takeover_s);
    let other = outcome("straight-deceptive", 4, &cv, Handover::Oracle);
    assert_ne!(a.takeover_s, other.takeover_s);
    let (alarm, human) = (a.alarm_s.unwrap(), a.human_from_s.unwrap());
    assert!(
        (human - alarm - a.takeover_s).abs() <= 0.1 + 1e-9,
        "the human drives one takeover time after the alarm: {alarm} {human} {}",
        a.takeover_s
    );
}

#[test]
fn phantom_braking_doubles_the_hard_brakes_and_followers_who_see_the_gap_at_once_keep_clear() {
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let phantom = IntoTheNextLane(ConstantVelocity::new(6, 6).unwrap());
    let (mut measured, mut brakes, mut closest) = (0, (0, 0), f64::INFINITY);
    for seed in 1..=40 {
        let (a, b) = (
            outcome("dense-straight", seed, &cv, Handover::Never),
            outcome("dense-straight", seed, &phantom, Handover::Never),
        );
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

#[test]
fn hard_brakes_are_split_at_the_onset() {
    let sampling = *scenario("intersection-ood").sampling();
    let cv = ConstantVelocity::new(sampling.history_frames, sampling.future_frames).unwrap();
    let (mut before, mut after) = (0, 0);
    for seed in 1..=10 {
        let o = outcome("intersection-ood", seed, &cv, Handover::Never);
        assert!(o.onset_s.is_some(), "seed {seed} reaches its onset");
        assert!(o.hard_brakes_after_onset <= o.hard_brakes, "{o:?}");
        before += o.hard_brakes - o.hard_brakes_after_onset;
        after += o.hard_brakes_after_onset;
    }
    assert!(before > 0 && after > 0, "{before} before, {after} after");
    // Without an onset every hard brake comes before it.
    for seed in 1..=3 {
        let o = outcome("straight-id", seed, &cv, Handover::Never);
        assert!(o.hard_brakes > 0, "seed {seed}: {o:?}");
        assert_eq!(o.hard_brakes_after_onset, 0, "seed {seed}");
    }
}
