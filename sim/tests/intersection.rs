//! Intersections: background traffic crosses without collisions and really turns.

mod support;

use std::collections::HashMap;

use scenarios::builtin;
use sim::backend::EgoCommand;
use sim::geometry::wrap_angle;
use sim::{NativeBackend, TrafficBackend};
use support::{assert_continuous_motion, assert_no_collisions, drive, scenario};

fn busy_intersection(lanes: u32, inflow_vph: f64, seed: u64) -> String {
    let left_lane = lanes - 1;
    format!(
        r#"
[scenario]
name = "busy"
description = "busy four-way intersection"
seed = {seed}
duration_s = 900.0
[sampling]
preset = "apolloscape"
[road]
layout = "intersection"
lanes = {lanes}
arm_length_m = 150.0
[traffic]
vehicles = 16
inflow_vph = {inflow_vph}
desired_speed_mps = {{ mean = 12.0, std = 1.5 }}
turns = {{ left = 0.3, straight = 0.4, right = 0.3 }}
[ego]
arm = "south"
lane = {left_lane}
position_m = 20.0
speed_mps = 8.0
desired_speed_mps = 12.0
turn = "left"
[monitor]
radius_m = 40.0
"#
    )
}

#[test]
fn no_collisions_at_a_busy_single_lane_intersection_over_fifteen_minutes() {
    let s = scenario(&busy_intersection(1, 200.0, 31));
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    assert_no_collisions(&mut world, 9_000, &[]);
    let stats = world.stats();
    // 16 initial vehicles and 4 arms x 200 veh/h x 0.25 h = 200 arrivals expected:
    // nearly all must be through (the rest are on their way).
    assert!(stats.spawned > 170, "arrivals come in: {stats:?}");
    assert!(
        stats.exited as f64 > 0.9 * stats.spawned as f64,
        "traffic flows: {stats:?}"
    );
    assert_eq!(stats.turned_away, 0, "no entry stays blocked: {stats:?}");
}

#[test]
fn no_collisions_at_a_two_lane_intersection() {
    let s = scenario(&busy_intersection(2, 300.0, 32));
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    assert_no_collisions(&mut world, 6_000, &[]);
    // 16 + 4 x 300 x 1/6 = 216 vehicles expected.
    let stats = world.stats();
    assert!(stats.spawned > 170, "arrivals come in: {stats:?}");
    assert!(
        stats.exited as f64 > 0.9 * stats.spawned as f64,
        "traffic flows: {stats:?}"
    );
}

#[test]
fn vehicles_really_turn_left_and_right() {
    let s = scenario(&busy_intersection(1, 200.0, 33));
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    // Heading when first seen and heading when last seen, per agent.
    let mut first: HashMap<u32, f64> = HashMap::new();
    let mut last: HashMap<u32, (f64, String)> = HashMap::new();
    let mut prev = world.frame().clone();
    drive(&mut world, 6_000, |w| {
        assert_continuous_motion(&prev, w.frame(), 0.1, f64::INFINITY);
        prev = w.frame().clone();
        for a in &w.frame().agents {
            first.entry(a.id).or_insert(a.heading_rad);
            last.insert(
                a.id,
                (a.heading_rad, w.lane_name(a.lane).unwrap().to_owned()),
            );
        }
    });
    let (mut left, mut right, mut straight) = (0, 0, 0);
    for (id, h0) in &first {
        let (h1, lane) = &last[id];
        if !lane.starts_with("out:") {
            continue;
        }
        let turn = wrap_angle(h1 - h0);
        if (turn - std::f64::consts::FRAC_PI_2).abs() < 1e-6 {
            left += 1;
        } else if (turn + std::f64::consts::FRAC_PI_2).abs() < 1e-6 {
            right += 1;
        } else if turn.abs() < 1e-6 {
            straight += 1;
        } else {
            panic!("agent {id} left the box turned by {turn} rad");
        }
    }
    assert!(
        left > 20 && right > 20 && straight > 30,
        "left {left}, right {right}, straight {straight}"
    );
}

#[test]
fn highway_to_intersection_crosses_without_collisions_and_its_onset_comes_after_listening_starts() {
    let s = builtin("highway-to-intersection").unwrap().load().unwrap();
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    assert_no_collisions(&mut world, s.steps(), &[]);
    assert!(
        world.stats().ego_entered_intersection_s.is_some(),
        "the ego reaches the intersection"
    );
    // The derived onset: 20 s or more after the detectors start listening (10 s),
    // and before the ego itself enters the junction.
    assert_eq!(s.ood_onset(), Some(scenarios::OodOnset::Junction));
    for seed in [1, 2, 3, s.seed()] {
        let s = s.clone().with_seed(seed);
        let mut world = NativeBackend::from_scenario(&s).unwrap();
        let summary = sim::run(&mut world, &s, |_, _, _| {
            Ok::<(), std::convert::Infallible>(())
        })
        .unwrap();
        let onset = summary.ood_onset_s.expect("the junction is reached");
        let entered = world.stats().ego_entered_intersection_s.unwrap_or(f64::MAX);
        assert!(
            (30.0..entered).contains(&onset),
            "seed {seed}: onset {onset} s, ego in at {entered} s"
        );
    }
}

#[test]
fn the_left_turning_ego_of_intersection_ood_gets_through() {
    let s = builtin("intersection-ood").unwrap().load().unwrap();
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    let mut lanes = Vec::new();
    drive(&mut world, s.steps(), |w| {
        let lane = w
            .lane_name(w.frame().agent(0).unwrap().lane)
            .unwrap()
            .to_owned();
        if lanes.last() != Some(&lane) {
            lanes.push(lane);
        }
    });
    assert_eq!(lanes, ["in:west:0", "west:0:left", "out:north:0"]);
}

#[test]
fn the_ego_knows_its_stop_line_and_path_until_it_has_crossed() {
    let s = builtin("intersection-ood").unwrap().load().unwrap();
    let mut world = NativeBackend::from_scenario(&s).unwrap();
    let first = world
        .ego_junction()
        .expect("the ego approaches the junction");
    assert!(first.to_stop_line_m > 0.0, "{first:?}");
    assert!(first.path.len() > 10, "a left turn, sampled every metre");
    assert!(first.speed_limit_mps < 13.0, "turns are slower: {first:?}");
    let (start, end) = (first.path[0], first.path[first.path.len() - 1]);
    let heading = |p: sim::geometry::Vec2, q: sim::geometry::Vec2| (q.y - p.y).atan2(q.x - p.x);
    assert!(
        (wrap_angle(
            heading(first.path[0], first.path[1]) - heading(first.path[first.path.len() - 2], end)
        ))
        .abs()
            > 1.2,
        "the path turns: {start:?} to {end:?}"
    );
    let (mut inside, mut left) = (false, false);
    for _ in 0..600 {
        world.step().unwrap();
        match world.ego_junction() {
            Some(j) if j.to_stop_line_m < 0.0 => {
                inside = true;
                assert_eq!(j.path, first.path, "the same way through");
            }
            Some(j) => assert!(!inside, "no stop line ahead once inside: {j:?}"),
            None => {
                left = inside;
                break;
            }
        }
    }
    assert!(inside && left, "the ego crosses the junction and leaves it");
}

/// The seeds (of `seeds`) in which the ego of a busy intersection (its traffic all
/// arriving, none ahead of the ego), driven straight in at a constant 8 m/s without
/// ever asking for the right of way, touches a car on another lane. `takeover`:
/// the simulator's driver logic takes the ego over as it enters the box (a human
/// taking over), and every such car counts; otherwise it drives on at 8 m/s, and
/// only a car still on its approach when the ego entered counts (one already in
/// the box can only go on).
fn runs_where_an_unbidden_ego_is_hit(seeds: std::ops::Range<u64>, takeover: bool) -> Vec<u64> {
    seeds
        .filter(|&seed| {
            let text = busy_intersection(1, 400.0, seed)
                .replace("turn = \"left\"", "turn = \"straight\"")
                .replace("vehicles = 16", "vehicles = 0");
            let mut world = NativeBackend::from_scenario(&scenario(&text)).unwrap();
            world
                .command_ego(EgoCommand::Speed { speed_mps: 8.0 })
                .unwrap();
            let lane_of = |w: &NativeBackend, id| {
                let lane = w.frame().agent(id).expect("agent").lane;
                w.lane_name(lane).expect("lane").to_owned()
            };
            let mut approaching: Option<Vec<sim::AgentId>> = None;
            let mut hit = false;
            for _ in 0..400 {
                world.step().unwrap();
                let ego_lane = lane_of(&world, scenarios::EGO_ID);
                let in_box = !ego_lane.starts_with("in:") && !ego_lane.starts_with("out:");
                if in_box && approaching.is_none() {
                    let f = world.frame();
                    let on_approach = f
                        .agents
                        .iter()
                        .filter(|a| lane_of(&world, a.id).starts_with("in:"));
                    approaching = Some(on_approach.map(|a| a.id).collect());
                    if takeover {
                        world
                            .command_ego(EgoCommand::Driver { reaction_s: 0.0 })
                            .unwrap();
                    }
                }
                let Some(approaching) = &approaching else {
                    continue;
                };
                let w = &world;
                hit |= support::overlaps(w.frame(), |id| w.agent_size(id).expect("size"))
                    .into_iter()
                    .filter_map(|(a, b)| match (a, b) {
                        (scenarios::EGO_ID, o) | (o, scenarios::EGO_ID) => Some(o),
                        _ => None,
                    })
                    .any(|o| (takeover || approaching.contains(&o)) && lane_of(w, o) != ego_lane);
            }
            hit
        })
        .collect()
}

#[test]
fn crossing_drivers_see_an_ego_that_enters_without_the_right_of_way() {
    // Drivers blind to it (before they yielded to a car entering unbidden) hit such
    // an ego in 11 of these 120 runs; seeing it, they stop before their zone in all
    // of them. A car too close to its zone to stop at full braking could still hit
    // it, hence the margin.
    let hit = runs_where_an_unbidden_ego_is_hit(0..120, false);
    assert!(
        hit.len() <= 2,
        "hit in {} of 120 runs: seeds {hit:?}",
        hit.len()
    );
}

#[test]
fn a_human_taking_over_in_the_box_waits_for_the_cars_that_could_not_stop() {
    // Taking over as it enters, the simulator's driver yields to the cars too close
    // to stop for it while it can still stop before their zone, and clears the
    // zone when it cannot: touched in 4 of these 120 runs, 13 when it yielded to
    // nobody and 5 when it also braked for zones it could no longer stop before.
    // The 4 stop just short of the zone of a car turning left from the right, whose
    // body sweeps past the zone's edge.
    let hit = runs_where_an_unbidden_ego_is_hit(0..120, true);
    assert!(
        hit.len() <= 4,
        "touched in {} of 120 runs: seeds {hit:?}",
        hit.len()
    );
}
