//! Harm in the closed loop depends on predictions: at an intersection the
//! automated ego takes the right of way from where it predicts crossing traffic
//! will be, so a predictor that misses the traffic sends it into conflicts; the
//! human who takes over drives as the simulator's own drivers do.

use predict::{ConstantVelocity, Point, PredictError, Predictor, PredictorKind};
use sim::NativeBackend;
use stack::closed_loop::{Handover, LoopConfig, Outcome, closed_loop};
use stack::monitor::{Monitor, MonitorConfig, Watch};
use stack::record::NullRecorder;

fn scenario(name: &str) -> scenarios::Scenario {
    scenarios::builtin(name).unwrap().load().unwrap()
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

/// Runs with a collision among `seeds`.
fn collided(
    name: &str,
    seeds: std::ops::RangeInclusive<u64>,
    predictor: &dyn Predictor,
    handover: Handover,
) -> usize {
    seeds
        .filter(|&seed| outcome(name, seed, predictor, handover).collisions > 0)
        .count()
}

#[test]
fn a_predictor_blind_to_crossing_traffic_sends_the_ego_into_conflicts() {
    let sampling = *scenario("intersection-ood").sampling();
    let (l_i, l_o) = (sampling.history_frames, sampling.future_frames);
    let cv = ConstantVelocity::new(l_i, l_o).unwrap();
    let standing = Standing(l_i, l_o);
    let seeds = 1..=100;
    let with_cv = collided("intersection-ood", seeds.clone(), &cv, Handover::Never);
    let blind = collided(
        "intersection-ood",
        seeds.clone(),
        &standing,
        Handover::Never,
    );
    assert!(
        blind >= with_cv + 10,
        "runs with a collision: {blind} expecting everyone to stand, {with_cv} with cv"
    );
    // The simulator's own driver, handed control at the start, takes the right of
    // way as every simulated driver does.
    let human = collided("intersection-ood", seeds, &standing, Handover::Oracle);
    assert!(human < blind, "{human} with the human vs {blind}");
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
