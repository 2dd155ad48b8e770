//! Each kind of bad input gives an error naming the file, the line and the field.

use scenarios::{
    BUILTINS, BackendOptions, HighwayEnvId, Scenario, ScenarioError, SumoJunction, builtin,
};

/// A small valid scenario; every case below edits one line of it.
const BASE: &str = r#"[scenario]
name = "base"
description = "A small valid scenario"
seed = 9
duration_s = 60.0
step_s = 0.1

[sampling]
preset = "ngsim"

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

[[agents]]
id = 1
lane = 1
position_m = 120.0
speed_mps = 20.0

[monitor]
target = 1

[[deviations]]
time_s = 30.0
agent = 1
kind = "braking"
duration_s = 3.0
decel_mps2 = 1.0
"#;

fn with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "the base has no `{from}`");
    BASE.replacen(from, to, 1)
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle in text")
        + 1
}

/// Checks that `text` fails at the line containing `at`, on `field`, with a message
/// containing `message`.
#[track_caller]
fn fails(text: &str, at: &str, field: &str, message: &str) {
    let err = Scenario::from_toml_str(text, "case.toml").expect_err("should fail");
    let shown = err.to_string();
    assert_eq!(err.line(), Some(line_of(text, at)), "line of: {shown}");
    assert_eq!(err.field(), Some(field), "field of: {shown}");
    assert!(
        shown.starts_with(&format!("case.toml:{}: {field}: ", line_of(text, at))),
        "{shown}"
    );
    assert!(shown.contains(message), "`{shown}` lacks `{message}`");
}

#[test]
fn base_is_valid() {
    let s = Scenario::from_toml_str(BASE, "base.toml").unwrap();
    assert_eq!(s.sampling().history_frames, 15);
    assert_eq!(s.sampling().future_frames, 25);
    assert_eq!(s.steps_per_frame(), 2);
    assert_eq!(s.simulated().unwrap().first_background_id(), 2);
}

#[test]
fn unknown_field() {
    fails(
        &with("lanes = 2", "lanes = 2\nlane_count = 2"),
        "lane_count",
        "road.lane_count",
        "unknown field",
    );
}

#[test]
fn wrong_type() {
    fails(
        &with("length_m = 800.0", "length_m = \"long\""),
        "length_m",
        "road.length_m",
        "invalid type",
    );
}

#[test]
fn missing_field() {
    let err = Scenario::from_toml_str(&with("seed = 9\n", ""), "case.toml").unwrap_err();
    assert!(matches!(err, ScenarioError::Parse { .. }));
    assert!(err.to_string().contains("missing field `seed`"), "{err}");
}

#[test]
fn not_toml() {
    let err = Scenario::from_toml_str(&with("lanes = 2", "lanes = = 2"), "case.toml").unwrap_err();
    assert_eq!(err.line(), Some(line_of(BASE, "lanes = 2")), "{err}");
}

#[test]
fn negative_length() {
    fails(
        &with("length_m = 800.0", "length_m = -5.0"),
        "length_m",
        "road.length_m",
        "between 50 and",
    );
}

#[test]
fn zero_lanes() {
    fails(
        &with("lanes = 2", "lanes = 0"),
        "lanes = 0",
        "road.lanes",
        "at least 1 (got 0)",
    );
}

#[test]
fn zero_history() {
    fails(
        &with(
            "preset = \"ngsim\"",
            "preset = \"ngsim\"\nhistory_frames = 0",
        ),
        "history_frames",
        "sampling.history_frames",
        "at least 1",
    );
}

#[test]
fn unknown_preset() {
    fails(
        &with("\"ngsim\"", "\"waymo\""),
        "preset",
        "sampling.preset",
        "`apolloscape`, `ngsim`, `nuscenes`",
    );
}

#[test]
fn frame_step_not_a_multiple_of_the_step() {
    fails(
        &with(
            "preset = \"ngsim\"",
            "preset = \"ngsim\"\nframe_step_s = 0.25",
        ),
        "frame_step_s",
        "sampling.frame_step_s",
        "multiple of the simulation step",
    );
}

#[test]
fn sampling_without_preset_needs_values() {
    fails(
        &with("preset = \"ngsim\"", "history_frames = 4"),
        "[sampling]",
        "sampling.frame_step_s",
        "is required",
    );
}

#[test]
fn deviation_after_the_end() {
    fails(
        &with("time_s = 30.0", "time_s = 60.0"),
        "time_s = 60.0",
        "deviations[0].time_s",
        "after the end of the run",
    );
}

#[test]
fn deviation_of_an_agent_that_does_not_exist() {
    fails(
        &with("agent = 1", "agent = 7"),
        "agent = 7",
        "deviations[0].agent",
        "agent 7 does not exist (placed agents are 1)",
    );
}

#[test]
fn monitor_target_that_does_not_exist() {
    fails(
        &with("target = 1", "target = 3"),
        "target = 3",
        "monitor.target",
        "does not exist",
    );
}

#[test]
fn field_of_another_deviation_kind() {
    fails(
        &with("decel_mps2 = 1.0", "offset_m = 1.0"),
        "offset_m",
        "deviations[0].offset_m",
        "not used by kind `braking`",
    );
}

#[test]
fn missing_magnitude() {
    fails(
        &with("decel_mps2 = 1.0", ""),
        "[[deviations]]",
        "deviations[0].decel_mps2",
        "is required for kind `braking`",
    );
}

#[test]
fn braking_that_is_not_gentle() {
    fails(
        &with("decel_mps2 = 1.0", "decel_mps2 = 8.0"),
        "decel_mps2",
        "deviations[0].decel_mps2",
        "between 0.05 and 4",
    );
}

#[test]
fn drift_out_of_the_lane() {
    let text = with("kind = \"braking\"", "kind = \"lateral-drift\"")
        .replace("decel_mps2 = 1.0", "offset_m = 1.5");
    fails(
        &text,
        "offset_m",
        "deviations[0].offset_m",
        "inside its lane",
    );
}

#[test]
fn late_lane_change_off_the_road() {
    let text = with("kind = \"braking\"", "kind = \"late-lane-change\"")
        .replace("decel_mps2 = 1.0", "direction = \"left\"");
    fails(
        &text,
        "direction",
        "deviations[0].direction",
        "no lane to its left",
    );
}

#[test]
fn lane_that_does_not_exist() {
    fails(
        &with("lane = 0", "lane = 2"),
        "lane = 2",
        "ego.lane",
        "from 0 to 1 (got 2)",
    );
}

#[test]
fn overlapping_agents() {
    fails(
        &with("position_m = 120.0", "position_m = 102.0").replace("lane = 1\n", "lane = 0\n"),
        "position_m = 102.0",
        "agents[0].position_m",
        "overlaps the ego",
    );
}

#[test]
fn agent_id_zero_is_the_ego() {
    fails(
        &with("id = 1", "id = 0"),
        "id = 0",
        "agents[0].id",
        "0 is the ego",
    );
}

#[test]
fn field_of_another_layout() {
    fails(
        &with("length_m = 800.0", "length_m = 800.0\narm_length_m = 50.0"),
        "arm_length_m",
        "road.arm_length_m",
        "not used by layout `straight`",
    );
}

#[test]
fn too_many_vehicles() {
    fails(
        &with("vehicles = 10", "vehicles = 1000"),
        "vehicles",
        "traffic.vehicles",
        "do not fit",
    );
}

#[test]
fn inflow_on_a_periodic_road() {
    fails(
        &with("vehicles = 10", "vehicles = 10\ninflow_vph = 100.0")
            .replace("length_m = 800.0", "length_m = 800.0\nperiodic = true"),
        "inflow_vph",
        "traffic.inflow_vph",
        "periodic",
    );
}

#[test]
fn onset_after_the_end() {
    fails(
        &format!("{BASE}\n[ood]\nonset_s = 75.0\n"),
        "onset_s",
        "ood.onset_s",
        "must be in the run",
    );
}

#[test]
fn a_derived_onset_needs_an_intersection_and_no_fixed_one_beside_it() {
    fails(
        &format!("{BASE}\n[ood]\nonset = \"junction\"\n"),
        "onset",
        "ood.onset",
        "needs a simulated road with an intersection",
    );
    fails(
        &format!("{BASE}\n[ood]\nonset = \"junction\"\nonset_s = 5.0\n"),
        "onset",
        "ood.onset",
        "not both",
    );
    fails(
        &format!("{BASE}\n[ood]\nonset = \"roundabout\"\n"),
        "onset",
        "ood.onset",
        "unknown derived onset `roundabout`",
    );
}

#[test]
fn duration_shorter_than_a_window() {
    fails(
        &with("duration_s = 60.0", "duration_s = 5.0"),
        "duration_s",
        "scenario.duration_s",
        "history and future window",
    );
}

#[test]
fn reading_a_missing_file_names_it() {
    let err = Scenario::from_path(std::path::Path::new("/nonexistent/x.toml")).unwrap_err();
    assert!(
        err.to_string().starts_with("/nonexistent/x.toml: "),
        "{err}"
    );
}

#[test]
fn every_builtin_is_valid_and_named_after_itself() {
    assert!(BUILTINS.len() >= 5);
    for b in BUILTINS {
        let s = b.load().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.name(), b.name);
    }
    assert!(matches!(
        builtin("nope"),
        Err(ScenarioError::UnknownBuiltin { .. })
    ));
}

#[test]
fn backend_tables_are_typed() {
    let s = builtin("straight-id").unwrap().load().unwrap();
    let b = s.backends();
    assert_eq!(b.sumo.step_length_s, Some(0.1));
    assert_eq!(b.sumo.junction, SumoJunction::Priority);
    assert_eq!(b.highway_env.env, Some(HighwayEnvId::HighwayV0));
    let text = format!(
        "{BASE}\n[backend.native]\n\n[backend.sumo]\njunction = \"traffic_light\"\n\n\
         [backend.highway_env]\nenv = \"highway-fast-v0\"\n"
    );
    let s = Scenario::from_toml_str(&text, "case.toml").unwrap();
    assert_eq!(s.backends().sumo.junction, SumoJunction::TrafficLight);
    assert_eq!(s.backends().sumo.step_length_s, None);
    assert_eq!(
        s.backends().highway_env.env,
        Some(HighwayEnvId::HighwayFastV0)
    );
    // Absent tables give the defaults.
    let s = Scenario::from_toml_str(BASE, "case.toml").unwrap();
    assert_eq!(s.backends(), &BackendOptions::default());
    assert_eq!(
        HighwayEnvId::default_for(&s.simulated().unwrap().road),
        Some(HighwayEnvId::HighwayV0)
    );
}

#[test]
fn unknown_backend() {
    fails(
        &format!("{BASE}\n[backend.carla]\nx = 1\n"),
        "carla",
        "backend.carla",
        "unknown field",
    );
}

#[test]
fn misspelt_key_in_backend_sumo() {
    fails(
        &format!("{BASE}\n[backend.sumo]\nstep_lenght_s = 0.1\n"),
        "step_lenght_s",
        "backend.sumo.step_lenght_s",
        "unknown field `step_lenght_s`, expected `step_length_s` or `junction`",
    );
}

#[test]
fn unknown_key_appended_at_the_end_in_a_backend_table() {
    // The last table of the file is a backend table: a key appended at the end of
    // the file lands in it.
    let text =
        format!("{BASE}\n[backend.highway_env]\nenv = \"highway-v0\"\nvehicles_count = 50\n");
    fails(
        &text,
        "vehicles_count",
        "backend.highway_env.vehicles_count",
        "unknown field `vehicles_count`, expected `env`",
    );
    let builtin_text = format!(
        "{}\nlanes_count = 3\n",
        builtin("straight-id").unwrap().toml
    );
    fails(
        &builtin_text,
        "lanes_count",
        "backend.highway_env.lanes_count",
        "unknown field",
    );
}

#[test]
fn the_native_backend_takes_no_options() {
    fails(
        &format!("{BASE}\n[backend.native]\nthreads = 2\n"),
        "threads",
        "backend.native.threads",
        "unknown field `threads`, there are no fields",
    );
}

#[test]
fn wrong_type_in_a_backend_table() {
    fails(
        &format!("{BASE}\n[backend.sumo]\nstep_length_s = \"fast\"\n"),
        "\"fast\"",
        "backend.sumo.step_length_s",
        "invalid type",
    );
    fails(
        &format!("{BASE}\n[backend.highway_env]\nenv = 2\n"),
        "env = 2",
        "backend.highway_env.env",
        "invalid type",
    );
    // A backend's table must be a table.
    fails(
        &format!("{BASE}\n[backend]\nsumo = 1\n"),
        "sumo = 1",
        "backend.sumo",
        "invalid type",
    );
}

#[test]
fn sumo_step_that_differs_from_the_scenario_step() {
    fails(
        &format!("{BASE}\n[backend.sumo]\nstep_length_s = 0.2\n"),
        "step_length_s",
        "backend.sumo.step_length_s",
        "must equal scenario.step_s (0.1 s)",
    );
    // An integer is a number.
    let text = with("step_s = 0.1", "step_s = 1").replace(
        "preset = \"ngsim\"",
        "preset = \"ngsim\"\nframe_step_s = 1.0",
    );
    let s = Scenario::from_toml_str(
        &format!("{text}\n[backend.sumo]\nstep_length_s = 1\n"),
        "case.toml",
    )
    .unwrap();
    assert_eq!(s.backends().sumo.step_length_s, Some(1.0));
}

#[test]
fn unknown_sumo_junction() {
    fails(
        &format!("{BASE}\n[backend.sumo]\njunction = \"roundabout\"\n"),
        "roundabout",
        "backend.sumo.junction",
        "unknown value `roundabout`, expected one of `priority`, `traffic_light`, \
         `right_before_left`, `allway_stop`",
    );
}

#[test]
fn highway_env_of_another_layout_or_unknown() {
    fails(
        &format!("{BASE}\n[backend.highway_env]\nenv = \"intersection-v2\"\n"),
        "intersection-v2",
        "backend.highway_env.env",
        "`intersection-v2` does not run layout `straight`; use one of `highway-v0`, `highway-fast-v0`",
    );
    fails(
        &format!("{BASE}\n[backend.highway_env]\nenv = \"racetrack-v0\"\n"),
        "racetrack-v0",
        "backend.highway_env.env",
        "unknown value `racetrack-v0`",
    );
    let intersection = builtin("intersection-ood").unwrap().toml;
    let text = format!("{intersection}\n[backend.highway_env]\nenv = \"highway-v0\"\n");
    fails(
        &text,
        "highway-v0",
        "backend.highway_env.env",
        "use one of `intersection-v2`, `intersection-v1`, `intersection-v0`",
    );
    let text = format!("{intersection}\n[backend.highway_env]\nenv = \"intersection-v1\"\n");
    let s = Scenario::from_toml_str(&text, "case.toml").unwrap();
    assert_eq!(
        s.backends().highway_env.env,
        Some(HighwayEnvId::IntersectionV1)
    );
}

/// Every table of the format, `[[array]]` elements and inline tables included,
/// refuses a key it does not know, naming file, line and field.
#[test]
fn every_table_refuses_an_unknown_key() {
    let full = format!(
        "{}\n[traffic.driver]\npoliteness = 0.3\n\n[ood]\nonset_s = 31.0\n\n\
         [backend.native]\n\n[backend.sumo]\njunction = \"priority\"\n\n\
         [backend.highway_env]\nenv = \"highway-v0\"\n",
        with(
            "vehicles = 10",
            "vehicles = 10\ndesired_speed_mps = { mean = 20.0, std = 1.0 }"
        )
    );
    Scenario::from_toml_str(&full, "full.toml").unwrap();
    let headers: Vec<(usize, String)> = full
        .lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with('['))
        .map(|(i, l)| (i, l.trim_matches(['[', ']']).to_owned()))
        .collect();
    assert_eq!(headers.len(), 13, "{headers:?}");
    for (i, table) in headers {
        let mut lines: Vec<&str> = full.lines().collect();
        lines.insert(i + 1, "not_a_key = 1");
        let text = lines.join("\n");
        let field = match table.as_str() {
            "agents" => "agents[0].not_a_key".to_owned(),
            "deviations" => "deviations[0].not_a_key".to_owned(),
            t => format!("{t}.not_a_key"),
        };
        fails(&text, "not_a_key", &field, "unknown field `not_a_key`");
    }
    let inline = full.replace("std = 1.0 }", "std = 1.0, median = 20.0 }");
    fails(
        &inline,
        "median",
        "traffic.desired_speed_mps.median",
        "unknown field `median`",
    );
}

#[test]
fn absurd_inflow() {
    fails(
        &with("vehicles = 10", "vehicles = 10\ninflow_vph = 1e9"),
        "inflow_vph",
        "traffic.inflow_vph",
        "between 0 and 20000",
    );
}
