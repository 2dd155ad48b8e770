//! `[perception]` and the driver population of `[traffic.driver]`: values read,
//! defaults kept, bad values named.

use scenarios::{Perception, ReactionLag, Scenario, ScoreAgainst, Spread, builtin};

/// A small simulated scenario; the cases below append tables to it.
const BASE: &str = r#"[scenario]
name = "base"
description = "A small valid scenario"
seed = 9
duration_s = 60.0

[sampling]
preset = "apolloscape"

[road]
layout = "straight"
lanes = 2
length_m = 800.0

[traffic]
vehicles = 10

[ego]
lane = 0
position_m = 100.0
speed_mps = 20.0

[monitor]
radius_m = 50.0
"#;

fn load(extra: &str) -> Result<Scenario, scenarios::ScenarioError> {
    Scenario::from_toml_str(&format!("{BASE}{extra}"), "s.toml")
}

fn refused(extra: &str, field: &str, words: &str) {
    let e = load(extra).expect_err("refused");
    assert_eq!(e.field(), Some(field), "{e}");
    assert!(e.to_string().contains(words), "{e}");
    assert!(e.to_string().starts_with("s.toml:"), "{e}");
}

#[test]
fn without_the_tables_perception_is_exact_and_drivers_are_alike() {
    let s = load("").unwrap();
    assert_eq!(*s.perception(), Perception::EXACT);
    assert!(s.perception().is_exact());
    let t = &s.simulated().unwrap().traffic;
    assert!(t.drivers.is_uniform());
    assert_eq!(t.driver, t.drivers.central());
    assert_eq!(t.driver.time_headway_s, 1.5);
    assert_eq!(t.drivers.reaction_lag, ReactionLag::Speed);
}

#[test]
fn what_the_reaction_time_delays_is_read_and_a_bad_value_named() {
    let s =
        load("\n[traffic.driver]\nreaction_s = 1.0\nreaction_lag = \"gap-and-speed\"\n").unwrap();
    let d = &s.simulated().unwrap().traffic.drivers;
    assert_eq!(d.reaction_lag, ReactionLag::GapAndSpeed);
    assert_eq!(d.reaction_lag.name(), "gap-and-speed");
    refused(
        "\n[traffic.driver]\nreaction_lag = \"gap\"\n",
        "traffic.driver.reaction_lag",
        "unknown value `gap`, expected one of `speed`, `gap-and-speed`",
    );
}

#[test]
fn perception_is_read() {
    let s = load(
        "\n[perception]\nposition_noise_m = { min = 0.1, max = 0.5 }\ncorrelation_s = 2.0\n\
         dropout_prob = 0.05\nscore_against = \"truth\"\n",
    )
    .unwrap();
    let p = s.perception();
    assert_eq!(p.position_noise_m, Spread::Uniform { min: 0.1, max: 0.5 });
    assert_eq!(p.correlation_s, 2.0);
    assert_eq!(p.dropout_prob, 0.05);
    assert_eq!(p.score_against, ScoreAgainst::Truth);
    assert!(!p.is_exact());
}

#[test]
fn bad_perception_is_named() {
    refused(
        "\n[perception]\nposition_noise_m = -0.2\n",
        "perception.position_noise_m",
        "must be at least 0",
    );
    refused(
        "\n[perception]\nposition_noise_m = { mean = 0.1, std = 0.1 }\n",
        "perception.position_noise_m",
        "mean ± 2 std",
    );
    refused(
        "\n[perception]\ndropout_prob = 0.9\n",
        "perception.dropout_prob",
        "between 0 and 0.5",
    );
    refused(
        "\n[perception]\ncorrelation_s = 0\n",
        "perception.correlation_s",
        "positive",
    );
    refused(
        "\n[perception]\nscore_against = \"ground\"\n",
        "perception.score_against",
        "`observed`, `truth`",
    );
    let e = load("\n[perception]\nsigma_m = 0.3\n").unwrap_err();
    assert!(e.to_string().contains("unknown field `sigma_m`"), "{e}");
}

#[test]
fn driver_spreads_are_read() {
    let s = load(
        "\n[traffic.driver]\ntime_headway_s = { min = 1.0, max = 2.0 }\n\
         politeness = { mean = 0.3, std = 0.1 }\nlane_change_s = { min = 2.0, max = 6.0 }\n\
         accel_noise_mps2 = 0.2\naccel_noise_s = 2.0\nmin_gap_m = 2\n",
    )
    .unwrap();
    let t = &s.simulated().unwrap().traffic;
    let d = &t.drivers;
    assert_eq!(d.time_headway_s, Spread::Uniform { min: 1.0, max: 2.0 });
    assert_eq!(
        d.politeness,
        Spread::Normal {
            mean: 0.3,
            std: 0.1
        }
    );
    assert_eq!(d.min_gap_m, Spread::Fixed(2.0));
    assert_eq!((d.accel_noise_mps2, d.accel_noise_s), (0.2, 2.0));
    assert!(!d.is_uniform());
    assert_eq!(t.driver.time_headway_s, 1.5);
    assert_eq!(t.driver.lane_change_s, 4.0);
    // A draw takes values only from the spreads that vary, in field order.
    let mut asked = Vec::new();
    let drawn = d.draw(|s| {
        asked.push(*s);
        s.bounds().1
    });
    assert_eq!(asked.len(), 2);
    assert_eq!((drawn.time_headway_s, drawn.politeness), (2.0, 0.5));
    assert_eq!(drawn.min_gap_m, 2.0);
}

#[test]
fn bad_driver_values_are_named() {
    refused(
        "\n[traffic.driver]\npoliteness = { mean = 0.5, std = 0.4 }\n",
        "traffic.driver.politeness",
        "between 0 and 1",
    );
    refused(
        "\n[traffic.driver]\ntime_headway_s = { min = 0.0, max = 1.0 }\n",
        "traffic.driver.time_headway_s",
        "must be positive over the whole range",
    );
    refused(
        "\n[traffic.driver]\nmax_accel_mps2 = { min = 2.0, max = 1.0 }\n",
        "traffic.driver.max_accel_mps2",
        "min must not exceed max",
    );
    refused(
        "\n[traffic.driver]\naccel_noise_mps2 = -1\n",
        "traffic.driver.accel_noise_mps2",
        "zero or positive",
    );
    let e = load("\n[traffic.driver]\ntime_headway_s = { min = 1.0, mean = 2.0 }\n").unwrap_err();
    assert!(
        e.to_string().contains("expected { min = .., max = .. }"),
        "{e}"
    );
}

#[test]
fn builtin_traffic_has_varied_drivers_and_a_tracker() {
    for name in ["straight-id", "straight-deceptive", "intersection-ood"] {
        let s = builtin(name).unwrap().load().unwrap();
        assert!(!s.perception().is_exact(), "{name}");
        assert!(
            !s.simulated().unwrap().traffic.drivers.is_uniform(),
            "{name}"
        );
    }
}

#[test]
fn the_monitor_can_watch_every_agent() {
    let text = BASE.replace("radius_m = 50.0", "all = true");
    let s = Scenario::from_toml_str(&text, "s.toml").unwrap();
    assert_eq!(*s.monitor(), scenarios::Monitor::All);
    let both = BASE.replace("radius_m = 50.0", "radius_m = 50.0\nall = true");
    let e = Scenario::from_toml_str(&both, "s.toml").unwrap_err();
    assert_eq!(e.field(), Some("monitor.all"), "{e}");
    assert!(e.to_string().contains("not several"), "{e}");
}
