//! Reaction times: a driver sees how fast the vehicle ahead goes one reaction
//! time late. Ordinary traffic stays free of collisions; a sudden stop ahead
//! calls for harder braking, or ends in a rear-end collision.

mod support;

use sim::{EgoCommand, NativeBackend, TrafficBackend};
use support::{assert_no_collisions, scenario};

/// A single-lane road with the ego at 15 m/s and one placed follower 25 m behind,
/// whose driver has the reaction time `reaction_s`.
fn ego_and_follower(reaction_s: f64) -> String {
    format!(
        r#"
[scenario]
name = "follower"
description = "a follower behind the ego"
seed = 3
duration_s = 60.0
[sampling]
preset = "apolloscape"
[road]
layout = "straight"
lanes = 1
length_m = 2000.0
[traffic]
vehicles = 0
[traffic.driver]
time_headway_s = 1.0
reaction_s = {reaction_s}
[ego]
lane = 0
position_m = 200.0
speed_mps = 15.0
desired_speed_mps = 15.0
[[agents]]
id = 1
lane = 0
position_m = 175.0
speed_mps = 15.0
desired_speed_mps = 15.0
[monitor]
target = 1
"#
    )
}

/// The hardest braking of the follower, and the smallest bumper gap to the ego,
/// after the ego (commanded) brakes at 8 m/s² from 15 m/s to a stop.
fn phantom_stop(reaction_s: f64) -> (f64, f64) {
    let s = scenario(&ego_and_follower(reaction_s));
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    for _ in 0..50 {
        world.step().unwrap();
    }
    world
        .command_ego(EgoCommand::Acceleration { accel_mps2: -8.0 })
        .unwrap();
    braking_and_gap(&mut world, 1, 0)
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
    let s = scenario(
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
desired_speed_mps = { mean = 12.0, std = 1.5 }
turns = { left = 0.3, straight = 0.4, right = 0.3 }
[traffic.driver]
time_headway_s = { min = 0.8, max = 2.2 }
reaction_s = { min = 0.5, max = 1.2 }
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
"#,
    );
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    assert_no_collisions(&mut world, 6_000, &[]);
    assert!(world.stats().exited > 100, "{:?}", world.stats());
}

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
