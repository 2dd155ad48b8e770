//! The monitor through a scenario's tracker: noisy histories, and scores against
//! the observed or the true future.

use predict::ConstantVelocity;
use scenarios::{Perception, ScoreAgainst, Spread};
use sim::{AgentState, Frame, LaneId};
use stack::monitor::{Monitor, MonitorConfig, Watch};

/// Ten agents at constant velocity, every 0.5 s: constant velocity predicts them
/// exactly.
fn frames() -> Vec<Frame> {
    (0..400_u32)
        .map(|k| {
            let t = f64::from(k) * 0.5;
            let agents = (0..=10_u32)
                .map(|id| AgentState {
                    id,
                    x_m: 15.0 * t + 30.0 * f64::from(id),
                    y_m: 3.5 * f64::from(id % 3),
                    heading_rad: 0.0,
                    speed_mps: 15.0,
                    lane: LaneId(0),
                })
                .collect();
            Frame {
                index: u64::from(k),
                time_s: t,
                agents,
            }
        })
        .collect()
}

fn mean_ade(perception: Perception) -> f64 {
    let scenario = scenarios::builtin("straight-id")
        .unwrap()
        .load()
        .unwrap()
        .with_perception(perception);
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let config = MonitorConfig::scoring(Watch::All, 0.0);
    let mut monitor = Monitor::new(&cv, config).perceiving(&scenario);
    let (mut sum, mut n) = (0.0, 0);
    for f in frames() {
        for s in &monitor.observe(&f).unwrap().scores {
            sum += s.errors.ade_m;
            n += 1;
        }
    }
    assert_eq!(n, 10 * (400 - 11), "every agent scored on every frame");
    sum / f64::from(n)
}

fn noisy(score_against: ScoreAgainst) -> Perception {
    Perception {
        position_noise_m: Spread::Fixed(0.3),
        correlation_s: 0.3,
        dropout_prob: 0.0,
        score_against,
    }
}

#[test]
fn noise_raises_the_errors_of_an_exact_predictor_most_against_the_observed_future() {
    let exact = mean_ade(Perception::EXACT);
    let truth = mean_ade(noisy(ScoreAgainst::Truth));
    let observed = mean_ade(noisy(ScoreAgainst::Observed));
    assert!(exact < 1e-9, "exact perception, exact predictor: {exact}");
    // Against the truth only the noisy history errs; against the observed future
    // the future's own noise adds to it.
    assert!(truth > 0.1, "{truth}");
    assert!(
        observed > 1.05 * truth,
        "observed {observed}, truth {truth}"
    );
}

#[test]
fn dropouts_restart_histories() {
    let scenario = scenarios::builtin("straight-id")
        .unwrap()
        .load()
        .unwrap()
        .with_perception(Perception {
            dropout_prob: 0.1,
            ..noisy(ScoreAgainst::Observed)
        });
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let config = MonitorConfig::scoring(Watch::All, 0.0);
    let mut monitor = Monitor::new(&cv, config).perceiving(&scenario);
    let scored: usize = frames()
        .iter()
        .map(|f| monitor.observe(f).unwrap().scores.len())
        .sum();
    // A window needs 12 consecutive observed frames: (0.9)^12 ≈ 0.28 of them.
    let share = scored as f64 / (10.0 * 389.0);
    assert!((0.15..0.45).contains(&share), "{share}");
}
