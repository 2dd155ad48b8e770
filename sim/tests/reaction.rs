//! Reaction times: a driver sees how fast the vehicle ahead goes one reaction
//! time late, and with `reaction_lag = "gap-and-speed"` the gap too. Ordinary
//! traffic stays free of collisions; a sudden stop ahead calls for harder
//! braking, or ends in a rear-end collision.

mod support;

use sim::{EgoCommand, NativeBackend, TrafficBackend};
use support::{assert_no_collisions, ego_and_follower_with, scenario};

/// A single-lane road with the ego at 15 m/s and one placed follower 25 m behind,
/// whose driver has the reaction time `reaction_s` and sees the leader's speed
/// late.
fn ego_and_follower(reaction_s: f64) -> String {
    lagging(reaction_s, "speed")
}

/// [`ego_and_follower`] with the reaction time delaying `lag` (a
/// `reaction_lag`).
fn lagging(reaction_s: f64, lag: &str) -> String {
    ego_and_follower_with(
        3,
        &format!("time_headway_s = 1.0\nreaction_s = {reaction_s}\nreaction_lag = \"{lag}\""),
    )
}

/// The hardest braking of the follower, and the smallest bumper gap to the ego,
/// after the ego (commanded) brakes at 8 m/s² from 15 m/s to a stop.
fn phantom_stop(reaction_s: f64) -> (f64, f64) {
    phantom_stop_in(&ego_and_follower(reaction_s))
}

/// [`phantom_stop`] in the scenario `text`.
fn phantom_stop_in(text: &str) -> (f64, f64) {
    let mut world = braking_ego(text);
    braking_and_gap(&mut world, 1, 0)
}

/// The world of `text` after 5 s.
fn after_5_s(text: &str) -> NativeBackend {
    let mut world = NativeBackend::from_scenario(&scenario(text)).unwrap();
    for _ in 0..50 {
        world.step().unwrap();
    }
    world
}

/// The world of `text` after 5 s, its ego (commanded) braking at 8 m/s² from
/// then on.
fn braking_ego(text: &str) -> NativeBackend {
    let mut world = after_5_s(text);
    world
        .command_ego(EgoCommand::Acceleration { accel_mps2: -8.0 })
        .unwrap();
    world
}

/// Steps until the follower of [`braking_ego`] brakes harder than 1 m/s².
fn steps_to_answer(text: &str) -> usize {
    let mut world = braking_ego(text);
    let mut previous = world.frame().agent(1).unwrap().speed_mps;
    (1..=100)
        .find(|_| {
            world.step().unwrap();
            let speed = world.frame().agent(1).unwrap().speed_mps;
            let braking = (previous - speed) / 0.1 > 1.0;
            previous = speed;
            braking
        })
        .expect("the follower brakes")
}

/// Over the next 20 s: the hardest braking of `follower` and its smallest bumper
/// gap to `leader` (both 4.5 m long).
fn braking_and_gap(world: &mut NativeBackend, follower: u32, leader: u32) -> (f64, f64) {
    let (mut hardest, mut min_gap) = (0.0_f64, f64::INFINITY);
    let mut previous = world.frame().agent(follower).unwrap().speed_mps;
    for _ in 0..200 {
        world.step().unwrap();
        let f = world.frame();
        let (lead, follow) = (f.agent(leader).unwrap(), f.agent(follower).unwrap());
        hardest = hardest.max((previous - follow.speed_mps) / 0.1);
        previous = follow.speed_mps;
        min_gap = min_gap.min(lead.x_m - follow.x_m - 4.5);
    }
    (hardest, min_gap)
}

#[test]
fn a_follower_that_sees_its_leader_brake_late_must_brake_harder() {
    let (at_once, gap_at_once) = phantom_stop(0.0);
    let (late, gap_late) = phantom_stop(1.0);
    assert!(late > at_once + 2.0, "{late} vs {at_once} m/s²");
    assert!(
        gap_at_once > 1.5 && gap_late > 1.5,
        "{gap_at_once}, {gap_late}"
    );
}

#[test]
fn a_long_enough_reaction_time_ends_in_a_rear_end_collision() {
    let (hardest, gap) = phantom_stop(1.8);
    assert!(
        (hardest - sim::idm::MAX_BRAKING_MPS2).abs() < 1e-9,
        "braking is bounded: {hardest}"
    );
    assert!(gap < 0.0, "the follower runs into the ego: gap {gap}");
}

#[test]
fn a_follower_that_sees_the_gap_late_too_answers_a_stop_no_sooner() {
    let at_once = steps_to_answer(&lagging(0.0, "gap-and-speed"));
    let whole = steps_to_answer(&lagging(1.0, "gap-and-speed"));
    let speed_only = steps_to_answer(&lagging(1.0, "speed"));
    // Seeing the ego's speed late already delays the answer by most of the
    // reaction time (the gap shrinks slowly at first); seeing the gap late
    // too leaves the whole of it unanswered.
    assert!(at_once <= 6, "{at_once} steps");
    assert!(whole >= at_once + 10, "{whole} against {at_once} steps");
    assert!(whole >= speed_only, "{whole} against {speed_only} steps");
    // Same headway: a reaction time the speed-only follower survives with a
    // metre to spare ends in a rear-end collision.
    let (_, gap_speed) = phantom_stop_in(&lagging(1.5, "speed"));
    let (hardest, gap_whole) = phantom_stop_in(&lagging(1.5, "gap-and-speed"));
    assert!(gap_speed > 0.5, "{gap_speed} m");
    assert!(gap_whole < 0.0, "{gap_whole} m");
    assert!(
        (hardest - sim::idm::MAX_BRAKING_MPS2).abs() < 1e-9,
        "braking is bounded: {hardest}"
    );
    // Following is about what it was: with the gap carried forward, the
    // follower keeps the gap of the speed-only one to a few centimetres until
    // the ego brakes.
    let gap_before_braking = |lag: &str| {
        let world = after_5_s(&lagging(1.0, lag));
        let f = world.frame();
        f.agent(0).unwrap().x_m - f.agent(1).unwrap().x_m
    };
    let (a, b) = (
        gap_before_braking("speed"),
        gap_before_braking("gap-and-speed"),
    );
    assert!((a - b).abs() < 0.1, "{a} against {b} m");
}

#[test]
fn the_ego_driven_by_the_simulator_sees_its_leader_with_the_commanded_delay() {
    let hardest = |reaction_s: f64| {
        let text = ego_and_follower(0.0).replace("position_m = 175.0", "position_m = 225.0")
            + "[[deviations]]\ntime_s = 5.0\nagent = 1\nkind = \"braking\"\ndecel_mps2 = 4.0\nduration_s = 4.0\n";
        let mut world = NativeBackend::from_scenario(&scenario(&text)).unwrap();
        world
            .command_ego(EgoCommand::Driver { reaction_s })
            .unwrap();
        for _ in 0..50 {
            world.step().unwrap();
        }
        let d = &world_deviation(&text);
        world.inject(d).unwrap();
        braking_and_gap(&mut world, 0, 1).0
    };
    let (at_once, late) = (hardest(0.0), hardest(1.0));
    assert!(late > at_once + 1.0, "{late} vs {at_once} m/s²");
    let s = scenario(&ego_and_follower(0.0));
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    assert!(
        world
            .command_ego(EgoCommand::Driver { reaction_s: -1.0 })
            .is_err()
    );
}

/// The first deviation of the scenario `text`.
fn world_deviation(text: &str) -> scenarios::Deviation {
    scenario(text).deviations()[0]
}

#[test]
fn drivers_with_reaction_times_cross_a_busy_intersection_without_collisions() {
    for lag in ["speed", "gap-and-speed"] {
        busy_intersection_without_collisions(lag);
    }
}

fn busy_intersection_without_collisions(lag: &str) {
    let s = scenario(&format!(
        r#"
[scenario]
name = "busy"
description = "busy four-way intersection, drivers with reaction times"
seed = 31
duration_s = 600.0
[sampling]
preset = "apolloscape"
[road]
layout = "intersection"
lanes = 1
arm_length_m = 150.0
[traffic]
vehicles = 16
inflow_vph = 200.0
desired_speed_mps = {{ mean = 12.0, std = 1.5 }}
turns = {{ left = 0.3, straight = 0.4, right = 0.3 }}
[traffic.driver]
time_headway_s = {{ min = 0.8, max = 2.2 }}
reaction_s = {{ min = 0.5, max = 1.2 }}
reaction_lag = "{lag}"
accel_noise_mps2 = 1.2
accel_noise_s = 6.0
[ego]
arm = "south"
lane = 0
position_m = 20.0
speed_mps = 8.0
desired_speed_mps = 12.0
turn = "left"
[monitor]
radius_m = 40.0
"#
    ));
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    assert_no_collisions(&mut world, 6_000, &[]);
    assert!(world.stats().exited > 100, "{lag}: {:?}", world.stats());
}

/// Seeing the gap late too (`gap-and-speed`) is not collision-free here: on
/// this road's crowded traffic its drivers touched 7 times in the 600 s
/// (docs/limits.md).
#[test]
fn drivers_with_reaction_times_keep_a_crowded_road_free_of_collisions() {
    let s = scenario(
        r#"
[scenario]
name = "crowded"
description = "crowded three-lane road, drivers with reaction times"
seed = 21
duration_s = 600.0
[sampling]
preset = "apolloscape"
[road]
layout = "straight"
lanes = 3
length_m = 2000.0
periodic = true
[traffic]
vehicles = 150
desired_speed_mps = { mean = 26.0, std = 3.0 }
[traffic.driver]
time_headway_s = { min = 0.8, max = 2.2 }
reaction_s = { min = 0.5, max = 1.2 }
reaction_lag = "speed"
accel_noise_mps2 = 1.2
accel_noise_s = 6.0
[ego]
lane = 0
position_m = 5.0
speed_mps = 15.0
desired_speed_mps = 26.0
[monitor]
radius_m = 50.0
"#,
    );
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    assert_no_collisions(&mut world, 6_000, &[]);
}
