//! Deviations happen at the declared time with the declared magnitude.

mod support;

use scenarios::{Deviation, DeviationKind, Scenario};
use sim::{BackendError, Frame, NativeBackend, TrafficBackend, run};
use support::scenario;

const LANE_WIDTH_M: f64 = 3.5;

/// A free three-lane road with the ego and agent 1 cruising at their desired speed,
/// and one deviation of agent 1 at 10 s.
fn with_deviation(deviation: &str) -> Scenario {
    with_traffic(deviation, "")
}

/// [`with_deviation`] with `traffic` (TOML tables) before the ego's table.
fn with_traffic(deviation: &str, traffic: &str) -> Scenario {
    scenario(&format!(
        r#"
[scenario]
name = "deviation"
description = "one deviation on a free road"
seed = 5
duration_s = 30.0
[sampling]
preset = "ngsim"
[road]
layout = "straight"
lanes = 3
length_m = 2000.0
{traffic}
[ego]
lane = 0
position_m = 50.0
speed_mps = 20.0
[[agents]]
id = 1
lane = 1
position_m = 100.0
speed_mps = 20.0
[monitor]
target = 1
[[deviations]]
time_s = 10.0
agent = 1
{deviation}
"#
    ))
}

/// Agent 1 at every simulation step: time, state, lane name, lateral offset.
fn trace(s: &Scenario) -> Vec<(f64, sim::AgentState, String, f64)> {
    // Drive the backend step by step (the runner only hands out sampled frames),
    // injecting at the step that starts at the deviation's time, as the runner does.
    let mut world = NativeBackend::from_scenario(s).unwrap();
    let mut out = Vec::new();
    for step in 0..s.steps() {
        let f: &Frame = world.frame();
        let a = *f.agent(1).unwrap();
        out.push((
            f.time_s,
            a,
            world.lane_name(a.lane).unwrap().to_owned(),
            world.lateral_offset_m(1).unwrap(),
        ));
        for d in s.deviations() {
            if (d.time_s / s.step_s()).round() as u64 == step {
                world.inject(d).unwrap();
            }
        }
        world.step().unwrap();
    }
    out
}

fn at(
    trace: &[(f64, sim::AgentState, String, f64)],
    t: f64,
) -> &(f64, sim::AgentState, String, f64) {
    trace
        .iter()
        .find(|e| (e.0 - t).abs() < 1e-6)
        .expect("time in trace")
}

#[test]
fn lateral_drift_starts_on_time_and_reaches_its_offset() {
    let s = with_deviation("kind = \"lateral-drift\"\nduration_s = 4.0\noffset_m = -0.7");
    let tr = trace(&s);
    let centre = 1.5 * LANE_WIDTH_M;
    for e in tr.iter().filter(|e| e.0 <= 10.0 + 1e-9) {
        assert_eq!(
            e.1.y_m, centre,
            "no drift before the declared time (t = {})",
            e.0
        );
        assert_eq!(e.1.heading_rad, 0.0);
    }
    assert!(at(&tr, 10.1).1.y_m < centre, "the drift starts right away");
    assert!(
        (at(&tr, 14.0).1.y_m - (centre - 0.7)).abs() < 1e-9,
        "full offset after the duration"
    );
    assert!(
        at(&tr, 12.0).1.heading_rad < -1e-3,
        "the heading follows the drift"
    );
    for e in tr.iter().filter(|e| e.0 >= 14.0 - 1e-9) {
        assert!((e.3 + 0.7).abs() < 1e-9, "the offset is held (t = {})", e.0);
        assert_eq!(e.2, "road:1", "still in its lane");
    }
}

#[test]
fn a_drifted_driver_keeps_its_own_variability() {
    // With a random acceleration, agent 1 varies its speed before and after its
    // drift alike: a deviation must not leave driving that is easier to predict.
    let s = with_traffic(
        "kind = \"lateral-drift\"\nduration_s = 4.0\noffset_m = -0.7",
        "[traffic]\nvehicles = 0\n[traffic.driver]\naccel_noise_mps2 = 1.2\naccel_noise_s = 6.0",
    );
    let tr = trace(&s);
    // Without a random acceleration the free-road IDM relaxes monotonically
    // towards the desired speed; with one, the speed turns up and down.
    let turns = |from: f64, to: f64| {
        let dv: Vec<f64> = tr
            .windows(2)
            .filter(|w| w[0].0 >= from && w[1].0 < to)
            .map(|w| w[1].1.speed_mps - w[0].1.speed_mps)
            .filter(|d| d.abs() > 1e-9)
            .collect();
        dv.windows(2)
            .filter(|p| p[0].signum() != p[1].signum())
            .count()
    };
    let (before, after) = (turns(0.0, 10.0), turns(14.0, 30.0));
    assert!(before > 0, "the speed turns before the drift");
    assert!(after > 0, "and after it: {after} turns");
}

#[test]
fn braking_decelerates_at_the_declared_rate_for_the_declared_time() {
    let s = with_deviation("kind = \"braking\"\nduration_s = 3.0\ndecel_mps2 = 1.5");
    let tr = trace(&s);
    let v10 = at(&tr, 10.0).1.speed_mps;
    assert!((v10 - 20.0).abs() < 1e-9, "cruising before: {v10}");
    for k in 1..=30 {
        let t = 10.0 + 0.1 * f64::from(k);
        let v = at(&tr, t).1.speed_mps;
        assert!(
            (v - (v10 - 1.5 * 0.1 * f64::from(k))).abs() < 1e-9,
            "t = {t}: {v}"
        );
    }
    let after = at(&tr, 20.0).1.speed_mps;
    assert!(
        after > at(&tr, 13.0).1.speed_mps + 1.0,
        "it speeds up again afterwards: {after}"
    );
}

#[test]
fn late_lane_change_moves_one_lane_over_the_declared_duration() {
    let s = with_deviation("kind = \"late-lane-change\"\nduration_s = 1.5\ndirection = \"left\"");
    let tr = trace(&s);
    assert_eq!(at(&tr, 10.0).2, "road:1");
    assert_eq!(at(&tr, 10.0).1.y_m, 1.5 * LANE_WIDTH_M);
    assert_eq!(
        at(&tr, 10.1).2,
        "road:2",
        "it belongs to the new lane at once"
    );
    let mid = at(&tr, 10.7).1.y_m;
    assert!(
        mid > 1.5 * LANE_WIDTH_M && mid < 2.5 * LANE_WIDTH_M,
        "moving across: {mid}"
    );
    assert!(
        (at(&tr, 11.5).1.y_m - 2.5 * LANE_WIDTH_M).abs() < 1e-9,
        "centred in the new lane"
    );
    // Positions are continuous through the change.
    for w in tr.windows(2) {
        assert!(
            (w[1].1.y_m - w[0].1.y_m).abs() < 0.4,
            "lateral jump at t = {}",
            w[1].0
        );
    }
}

#[test]
fn the_runner_injects_on_time_and_leaves_perturbations_to_the_monitor() {
    let s = with_deviation("kind = \"history-perturbation\"\nduration_s = 5.0\nmagnitude_m = 0.5");
    let mut world = NativeBackend::new();
    let summary = run(&mut world, &s, |_, _, _: &NativeBackend| {
        Ok::<(), std::io::Error>(())
    })
    .unwrap();
    assert_eq!(summary.deviations.len(), 1);
    assert!(!summary.deviations[0].behavioural);
    assert_eq!(summary.deviations[0].time_s, 10.0);
    assert_eq!(world.stats().deviations, 0, "the world executes nothing");
    let d = s.deviations()[0];
    assert!(matches!(
        world.inject(&d),
        Err(BackendError::NotBehavioural(_))
    ));

    let s = with_deviation("kind = \"braking\"\nduration_s = 3.0\ndecel_mps2 = 1.0");
    let summary = run(&mut world, &s, |_, _, _: &NativeBackend| {
        Ok::<(), std::io::Error>(())
    })
    .unwrap();
    assert!(summary.deviations[0].behavioural);
    assert_eq!(world.stats().deviations, 1);
}

#[test]
fn injecting_for_a_missing_agent_or_a_missing_lane_fails() {
    let s = with_deviation("kind = \"braking\"\nduration_s = 3.0\ndecel_mps2 = 1.0");
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    let ghost = Deviation {
        time_s: 0.0,
        agent: Some(99),
        duration_s: 1.0,
        kind: DeviationKind::Braking { decel_mps2: 1.0 },
    };
    assert!(matches!(
        world.inject(&ghost),
        Err(BackendError::UnknownAgent(99))
    ));
    let right = Deviation {
        time_s: 0.0,
        agent: Some(0),
        duration_s: 1.0,
        kind: DeviationKind::LateLaneChange {
            direction: scenarios::Side::Right,
        },
    };
    let err = world.inject(&right).unwrap_err();
    assert!(
        err.to_string().contains("no lane to the right of `road:0`"),
        "{err}"
    );
}

#[test]
fn the_deceptive_builtin_drifts_its_target_at_forty_seconds() {
    let s = scenarios::builtin("straight-deceptive")
        .unwrap()
        .load()
        .unwrap();
    let mut world = NativeBackend::new();
    let mut before = Vec::new();
    run(&mut world, &s, |_, f, w: &NativeBackend| {
        if f.time_s < 40.0 {
            before.push(w.lateral_offset_m(1).unwrap());
        }
        Ok::<(), std::io::Error>(())
    })
    .unwrap();
    assert!(before.iter().all(|&o| o == 0.0));
    assert!((world.lateral_offset_m(1).unwrap() + 0.7).abs() < 1e-9);
}
