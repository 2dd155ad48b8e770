//! Glances away from the road (`glance_interval_s`, `glance_s`): a driver who
//! looks away while the car ahead brakes answers it only when it looks back,
//! and may run into it; the traffic is otherwise the one without glances.

mod support;

use sim::{EgoCommand, NativeBackend, TrafficBackend};
use support::{ego_and_follower_with, scenario};

/// A single-lane road with the ego at 15 m/s and one placed follower 25 m
/// behind (headway 1 s, reaction time 1 s, seed `seed`), whose driver glances
/// away as `glances` says (lines of `[traffic.driver]`, or none).
fn ego_and_follower(seed: u64, glances: &str) -> String {
    ego_and_follower_with(
        seed,
        &format!("time_headway_s = 1.0\nreaction_s = 1.0\n{glances}"),
    )
}

/// Nearly always looking away, for 2.5 s at a time.
const DISTRACTED: &str = "glance_interval_s = 0.1\nglance_s = 2.5";

/// The follower's smallest bumper gap to the ego (both 4.5 m long) over the
/// 20 s after the ego (commanded) brakes at 8 m/s² from `at_s` on.
fn gap_after_a_stop(text: &str, at_s: f64) -> f64 {
    let mut world = NativeBackend::from_scenario(&scenario(text)).unwrap();
    for _ in 0..(at_s * 10.0).round() as usize {
        world.step().unwrap();
    }
    world
        .command_ego(EgoCommand::Acceleration { accel_mps2: -8.0 })
        .unwrap();
    (0..200)
        .map(|_| {
            world.step().unwrap();
            let f = world.frame();
            f.agent(0).unwrap().x_m - f.agent(1).unwrap().x_m - 4.5
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_follower_looking_away_when_the_ego_stops_runs_into_it() {
    // The stop comes at a different moment of the follower's glances in each
    // run; it runs into the ego (its bumper gap falls below zero) when the
    // glance has long enough to go (10 of these 20 runs).
    let (mut attentive, mut distracted) = (0, 0);
    for k in 0..20 {
        let at_s = 5.0 + 0.13 * f64::from(k);
        let gap_watching = gap_after_a_stop(&ego_and_follower(3, ""), at_s);
        let gap_glancing = gap_after_a_stop(&ego_and_follower(3, DISTRACTED), at_s);
        attentive += usize::from(gap_watching < 0.0);
        distracted += usize::from(gap_glancing < 0.0);
    }
    assert_eq!(attentive, 0);
    assert!(distracted >= 8, "{distracted} of 20 runs collide");
}

#[test]
fn looking_away_leaves_steady_following_and_the_traffic_as_they_were() {
    let frames = |glances: &str| {
        let mut world =
            NativeBackend::from_scenario(&scenario(&ego_and_follower(5, glances))).unwrap();
        (0..300)
            .map(|_| {
                world.step().unwrap();
                world.frame().agent(1).unwrap().x_m
            })
            .collect::<Vec<_>>()
    };
    // Glances so rare that none falls due: the same run, draw for draw.
    assert_eq!(
        frames(""),
        frames("glance_interval_s = 1e12\nglance_s = 2.0")
    );
    // Behind an ego at a steady speed, looking away changes the follower's
    // position by centimetres.
    let drift = frames("")
        .iter()
        .zip(frames(DISTRACTED))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(drift < 0.1, "{drift} m");
}

#[test]
fn glances_are_checked() {
    let load = |glances: &str| {
        scenarios::Scenario::from_toml_str(&ego_and_follower(1, glances), "test")
            .map(|_| ())
            .map_err(|e| e.to_string())
    };
    assert!(load("glance_interval_s = 8.0\nglance_s = { min = 0.5, max = 2.5 }").is_ok());
    for (lines, field) in [
        ("glance_interval_s = 8.0", "traffic.driver.glance_s"),
        ("glance_s = 1.0", "traffic.driver.glance_interval_s"),
        (
            "glance_interval_s = 0.0\nglance_s = 1.0",
            "traffic.driver.glance_interval_s",
        ),
        (
            "glance_interval_s = 8.0\nglance_s = 3.5",
            "traffic.driver.glance_s",
        ),
        (
            "glance_interval_s = 8.0\nglance_s = 0.0",
            "traffic.driver.glance_s",
        ),
    ] {
        let e = load(lines).unwrap_err();
        assert!(e.contains(field), "{lines}: {e}");
    }
}
