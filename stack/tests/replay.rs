//! The replay backend on small files in the NGSIM, ApolloScape and oodwatch layouts,
//! written here: units, coordinates, gaps, resampling, refusals, and a native run
//! replayed from its own CSV.

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use detector::{DetectorKind, DetectorOptions, McOptions};
use predict::{ConstantVelocity, KinematicLimits, Metric, Search};
use scenarios::{EGO_ID, Scenario};
use sim::trajectories::TrajectoryWriter;
use sim::{BackendError, EgoCommand, Frame, NativeBackend, ReplayBackend, TrafficBackend};
use stack::calibration::{CalibrationSpec, Pools, calibrate_detectors, collect_pools};
use stack::closed_loop::LoopConfig;
use stack::experiment::{ExperimentConfig, run_experiment};
use stack::monitor::{Monitor, MonitorConfig, Watch};
use stack::record::MemoryRecorder;
use stack::samples::record_frames;

const NGSIM_HEADER: &str = "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway";

/// A fresh folder for one test's files.
fn folder(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("replay")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// An NGSIM row: vehicle, frame, Local_X, Local_Y (ft), speed (ft/s), lane.
fn ngsim_row(id: u32, frame: i64, local_x: f64, local_y: f64, speed: f64, lane: i64) -> String {
    format!(
        "{id},{frame},100,{},{local_x},{local_y},0,0,15.0,6.0,2,{speed},0.0,{lane},0,0,0.0,0.0",
        1_118_846_980_200 + 100 * frame
    )
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A replay scenario over `file`; `extra` adds `[replay]` keys and other tables.
fn replay_scenario(
    file: &Path,
    format: &str,
    span: (f64, f64),
    sampling: &str,
    extra: &str,
) -> Scenario {
    let text = format!(
        r#"[scenario]
name = "fixture"
description = "A fixture"
seed = 1

[sampling]
{sampling}

[replay]
file = "{}"
format = "{format}"
start_s = {}
end_s = {}
{extra}"#,
        file.display(),
        span.0,
        span.1
    );
    Scenario::from_toml_str(&text, "fixture.toml").unwrap_or_else(|e| panic!("{e}"))
}

const FINE: &str = "frame_step_s = 0.1\nhistory_frames = 2\nfuture_frames = 2";

fn replay(scenario: &Scenario) -> Result<ReplayBackend, BackendError> {
    let mut b = ReplayBackend::new();
    b.reset(scenario)?;
    Ok(b)
}

#[test]
fn ngsim_feet_become_metres_in_oodwatch_coordinates() {
    let dir = folder("ngsim-units");
    // Vehicle 7 drives 1 ft per 0.1 s frame (10 ft/s) in lane 2, 12 ft from the left
    // edge; its front is at Local_Y.
    let rows: Vec<String> = (1..=11)
        .map(|f| ngsim_row(7, f, 12.0, 100.0 + (f - 1) as f64, 10.0, 2))
        .collect();
    let file = write(
        &dir,
        "us101.csv",
        &format!("{NGSIM_HEADER}\n{}\n", rows.join("\n")),
    );
    let s = replay_scenario(
        &file,
        "ngsim",
        (0.1, 1.1),
        FINE,
        "\n[monitor]\ntarget = 7\n",
    );
    let world = replay(&s).unwrap();
    let a = *world.frame().agent(7).unwrap();
    assert_eq!(world.frame().time_s, 0.0);
    assert!((a.speed_mps - 3.048).abs() < 1e-12, "10 ft/s is 3.048 m/s");
    // The centre is half a length (7.5 ft) behind the front; left is +y.
    assert!((a.x_m - 92.5 * 0.3048).abs() < 1e-12, "{}", a.x_m);
    assert!((a.y_m + 12.0 * 0.3048).abs() < 1e-12, "{}", a.y_m);
    assert!(a.heading_rad.abs() < 1e-12, "it moves along +x");
    assert_eq!(world.lane_name(a.lane), Some("lane-2"));
    let size = world.agent_size(7).unwrap();
    assert!((size.length_m - 4.572).abs() < 1e-12 && (size.width_m - 1.8288).abs() < 1e-12);
    // Ten steps of 0.1 s to the end of the span.
    let mut world = world;
    for _ in 0..10 {
        world.step().unwrap();
    }
    assert!((world.frame().time_s - 1.0).abs() < 1e-12);
    assert!((world.frame().agent(7).unwrap().x_m - (102.5 * 0.3048)).abs() < 1e-9);
    assert!(world.step().is_err(), "the span is over");
}

#[test]
fn apolloscape_keeps_its_vehicles_and_derives_their_speeds() {
    let dir = folder("apolloscape");
    let mut text = String::new();
    for f in 0..6 {
        let x = 5.0 * f as f64;
        // A small vehicle at 10 m/s, a pedestrian, a big vehicle standing.
        text.push_str(&format!("{f} 1 1 {x} 2.0 0.0 4.2 1.8 1.5 0.25\n"));
        text.push_str(&format!(
            "{f} 2 3 1.0 {} 0.0 0.5 0.5 1.7 1.57\n",
            0.5 * f as f64
        ));
        text.push_str(&format!("{f} 3 2 40.0 -3.0 0.0 9.0 2.5 3.2 0.0\n"));
    }
    let file = write(&dir, "result_9048_1_frame.txt", &text);
    let s = replay_scenario(
        &file,
        "apolloscape",
        (0.0, 2.5),
        "preset = \"apolloscape\"\nhistory_frames = 2\nfuture_frames = 2",
        "\n[monitor]\ntarget = 1\n",
    );
    let world = replay(&s).unwrap();
    let ids: Vec<u32> = world.frame().agents.iter().map(|a| a.id).collect();
    assert_eq!(ids, [1, 3], "the pedestrian is left out by default");
    let car = world.frame().agent(1).unwrap();
    assert!((car.speed_mps - 10.0).abs() < 1e-12, "{}", car.speed_mps);
    assert_eq!(car.heading_rad, 0.25);
    assert_eq!(world.frame().agent(3).unwrap().speed_mps, 0.0);
    assert_eq!(world.agent_size(3).unwrap().length_m, 9.0);
    let all = replay_scenario(
        &file,
        "apolloscape",
        (0.0, 2.5),
        "preset = \"apolloscape\"\nhistory_frames = 2\nfuture_frames = 2",
        "object_types = [1, 2, 3]\n\n[monitor]\ntarget = 2\n",
    );
    assert!(replay(&all).unwrap().frame().agent(2).is_some());
}

#[test]
fn malformed_rows_name_the_file_and_the_line() {
    let dir = folder("malformed");
    // The error of replaying `text` as `name` in `format`, with the file's path.
    let error = |name: &str, text: &str, format: &str| {
        let file = write(&dir, name, text);
        let s = replay_scenario(
            &file,
            format,
            (0.0, 1.0),
            "frame_step_s = 0.5\nhistory_frames = 1\nfuture_frames = 1",
            "\n[monitor]\ntarget = 1\n",
        );
        let err = replay(&s).err().unwrap().to_string();
        (err, file.display().to_string())
    };
    let good = ngsim_row(1, 1, 6.0, 50.0, 30.0, 1);
    let bad = ngsim_row(1, 2, 6.0, 53.0, 30.0, 1).replacen(",6,", ",six,", 1);
    let (err, file) = error(
        "bad.csv",
        &format!("{NGSIM_HEADER}\n{good}\n{bad}\n"),
        "ngsim",
    );
    assert!(err.starts_with(&format!("{file}:3: Local_X: ")), "{err}");

    let header = NGSIM_HEADER.replace("Local_Y", "Y");
    let (err, file) = error("headless.csv", &format!("{header}\n{good}\n"), "ngsim");
    assert!(
        err.starts_with(&format!("{file}:1: header: no column `Local_Y`")),
        "{err}"
    );

    let again = ngsim_row(1, 2, 6.0, 53.0, 30.0, 1);
    let text = format!("{NGSIM_HEADER}\n{good}\n{again}\n{good}\n");
    let (err, file) = error("twice.csv", &text, "ngsim");
    assert!(
        err.starts_with(&format!(
            "{file}:4: agent 1 appears a second time in frame 1 (first on line 2)"
        )),
        "{err}"
    );

    let text = "0 1 1 0.0 0.0 0.0 4.0 1.8 1.5 0.0\n1 1 1 1.0 0.0 0.0 4.0 1.8 0.0\n";
    let (err, file) = error("short.txt", text, "apolloscape");
    assert!(
        err.starts_with(&format!("{file}:2: row: expected 10 fields")),
        "{err}"
    );
}

#[test]
fn one_missing_frame_is_filled_and_a_longer_gap_splits_the_track() {
    let dir = folder("gaps");
    let mut rows = Vec::new();
    for f in 1..=30 {
        let y = 100.0 + 3.0 * f as f64;
        rows.push(ngsim_row(1, f, 6.0, y, 30.0, 1));
        // Vehicle 2 is missing at frame 6 (one frame) and at 12 and 13 (two).
        if ![6, 12, 13].contains(&f) {
            rows.push(ngsim_row(2, f, 18.0, y + 40.0, 30.0, 2));
        }
    }
    rows.sort_by_key(|r| r.split(',').next().unwrap().parse::<u32>().unwrap());
    let file = write(
        &dir,
        "gaps.csv",
        &format!("{NGSIM_HEADER}\n{}\n", rows.join("\n")),
    );
    let s = replay_scenario(
        &file,
        "ngsim",
        (0.1, 3.0),
        FINE,
        "\n[monitor]\ntarget = 2\n",
    );
    let frames = record_frames(&mut ReplayBackend::new(), &s).unwrap();
    let seen = |k: usize| frames[k].agent(2).map(|a| a.x_m);
    // Step k shows recorded frame k + 1.
    let (before, filled, after) = (seen(4).unwrap(), seen(5).unwrap(), seen(6).unwrap());
    assert!(
        (filled - (before + after) / 2.0).abs() < 1e-12,
        "filled at the midpoint"
    );
    assert_eq!(
        (seen(11), seen(12)),
        (None, None),
        "a two-frame gap stays a gap"
    );

    // The monitor never bridges the gap: no prediction made from frame 9 (whose
    // truth runs into the gap) to frame 12 (the first with a full history after it)
    // is scored, and scoring starts again once a history and a future are seen.
    let cv = ConstantVelocity::new(2, 2).unwrap();
    let mut monitor = Monitor::new(&cv, MonitorConfig::scoring(Watch::Agent(2), 0.0));
    let mut made = Vec::new();
    for f in &frames {
        made.extend(
            monitor
                .observe(f)
                .unwrap()
                .scores
                .iter()
                .map(|s| s.made_frame),
        );
    }
    assert!(made.iter().all(|m| !(9..=13).contains(m)), "{made:?}");
    assert!(made.contains(&8) && made.contains(&14), "{made:?}");
}

#[test]
fn steps_resample_by_whole_multiples_of_the_recorded_step_only() {
    let dir = folder("resample");
    let rows: Vec<String> = (0..=50)
        .map(|f| ngsim_row(3, f, 6.0, 10.0 * f as f64, 100.0, 1))
        .collect();
    let file = write(
        &dir,
        "steps.csv",
        &format!("{NGSIM_HEADER}\n{}\n", rows.join("\n")),
    );
    let coarse = "frame_step_s = 0.5\nhistory_frames = 2\nfuture_frames = 2";
    let s = replay_scenario(
        &file,
        "ngsim",
        (0.0, 5.0),
        coarse,
        "\n[monitor]\ntarget = 3\n",
    );
    assert_eq!(
        s.step_s(),
        0.5,
        "a replay steps from frame to frame by default"
    );
    let frames = record_frames(&mut ReplayBackend::new(), &s).unwrap();
    let times: Vec<f64> = frames.iter().map(|f| f.time_s).collect();
    assert_eq!(times, (0..=10).map(|k| k as f64 * 0.5).collect::<Vec<_>>());
    // Every fifth recorded frame: 50 ft further each time.
    for w in frames.windows(2) {
        let dx = w[1].agents[0].x_m - w[0].agents[0].x_m;
        assert!((dx - 50.0 * 0.3048).abs() < 1e-9, "{dx}");
    }
    let quarter = format!(
        r#"[scenario]
name = "fixture"
description = "A fixture"
seed = 1
step_s = 0.25

[sampling]
{coarse}

[replay]
file = "{}"
format = "ngsim"
end_s = 5.0

[monitor]
target = 3
"#,
        file.display()
    );
    let s = Scenario::from_toml_str(&quarter, "q.toml").unwrap();
    let err = replay(&s).err().unwrap().to_string();
    assert!(
        err.contains(
            "scenario.step_s: 0.25 s is not a whole multiple of the recording's frame step 0.1 s"
        ),
        "{err}"
    );
}

#[test]
fn the_recording_must_cover_the_span_and_hold_the_vehicles_named() {
    let dir = folder("cover");
    let rows: Vec<String> = (10..=40)
        .map(|f| ngsim_row(4, f, 6.0, 3.0 * f as f64, 30.0, 1))
        .chain((20..=40).map(|f| ngsim_row(5, f, 18.0, 3.0 * f as f64, 30.0, 2)))
        .collect();
    let file = write(
        &dir,
        "cover.csv",
        &format!("{NGSIM_HEADER}\n{}\n", rows.join("\n")),
    );
    let case = |span: (f64, f64), extra: &str| {
        replay(&replay_scenario(&file, "ngsim", span, FINE, extra))
            .err()
            .map(|e| e.to_string())
    };
    let late = case((1.0, 5.0), "\n[monitor]\ntarget = 4\n").unwrap();
    assert!(
        late.contains("replay.end_s: the recording runs from 1 s to 4 s"),
        "{late}"
    );
    let absent_ego = case((1.0, 3.0), "ego = 5\n\n[monitor]\ntarget = 4\n").unwrap();
    assert!(absent_ego.contains("replay.ego: vehicle 5 is not in the recording at replay.start_s = 1 s (it first appears at 2 s)"), "{absent_ego}");
    let absent = case((1.0, 3.0), "\n[monitor]\ntarget = 9\n").unwrap();
    assert!(
        absent.contains("monitor.target: vehicle 9 is not in the recording between 1 s and 3 s"),
        "{absent}"
    );
    let off_frame = case((1.05, 3.0), "\n[monitor]\ntarget = 4\n").unwrap();
    assert!(
        off_frame.contains("replay.start_s: 1.05 s is not the time of a frame"),
        "{off_frame}"
    );
    // The ego is renamed to oodwatch's ego id.
    let s = replay_scenario(
        &file,
        "ngsim",
        (2.0, 3.0),
        FINE,
        "ego = 5\n\n[monitor]\nradius_m = 50.0\n",
    );
    let world = replay(&s).unwrap();
    assert!(world.frame().agent(5).is_none() && world.frame().agent(EGO_ID).is_some());
    assert!(world.agent_size(EGO_ID).is_some());
}

#[test]
fn recorded_traffic_cannot_be_commanded_or_changed_and_simulators_refuse_it() {
    let dir = folder("refusals");
    let rows: Vec<String> = (0..=20)
        .map(|f| ngsim_row(1, f, 6.0, 3.0 * f as f64, 30.0, 1))
        .collect();
    let file = write(
        &dir,
        "r.csv",
        &format!("{NGSIM_HEADER}\n{}\n", rows.join("\n")),
    );
    let s = replay_scenario(
        &file,
        "ngsim",
        (0.0, 2.0),
        FINE,
        "\n[monitor]\ntarget = 1\n",
    );
    let mut world = replay(&s).unwrap();
    world.command_ego(EgoCommand::Auto).unwrap();
    let err = world
        .command_ego(EgoCommand::Acceleration { accel_mps2: 1.0 })
        .unwrap_err();
    assert!(
        matches!(
            err,
            BackendError::Unsupported {
                backend: "replay",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("cannot be commanded"), "{err}");
    let braking = scenarios::Deviation {
        time_s: 1.0,
        agent: Some(1),
        duration_s: 1.0,
        kind: scenarios::DeviationKind::Braking { decel_mps2: 1.0 },
    };
    let err = world.inject(&braking).unwrap_err().to_string();
    assert!(
        err.contains("cannot be injected into recorded traffic"),
        "{err}"
    );
    let err = NativeBackend::from_scenario(&s).err().unwrap().to_string();
    assert!(
        err.contains("replays recorded traffic") && err.contains("`replay` backend"),
        "{err}"
    );
    let simulated = scenarios::builtin("straight-id").unwrap().load().unwrap();
    let err = ReplayBackend::new()
        .reset(&simulated)
        .unwrap_err()
        .to_string();
    assert!(err.contains("is simulated"), "{err}");
}

/// Experiment settings shared by the native run and its replay.
fn experiment_config() -> ExperimentConfig {
    ExperimentConfig {
        handover: DetectorKind::Mix,
        loop_config: LoopConfig::default(),
        predict_radius_m: 80.0,
        perturbation_limits: KinematicLimits {
            speed_mps: 40.0,
            accel_mps2: 8.0,
            jerk_mps3: 30.0,
        },
        perturbation_search: Search::Gradient { steps: 4 },
        settle_s: 10.0,
        score_frames: None,
        fusion: stack::monitor::Fusion::Max,
    }
}

#[test]
fn a_native_run_replayed_from_its_csv_gives_the_same_error_streams() {
    let native = scenarios::builtin("straight-deceptive")
        .unwrap()
        .load()
        .unwrap();
    let cv = ConstantVelocity::new(6, 6).unwrap();
    let config = experiment_config();
    // Detectors calibrated once, used by both runs.
    let pool_config = MonitorConfig::scoring(Watch::from(native.monitor()), 10.0);
    let pools = collect_pools(&mut NativeBackend::new(), &native, [3], &cv, &pool_config).unwrap();
    let spec = CalibrationSpec {
        detectors: vec![
            DetectorKind::Mix,
            DetectorKind::Robust,
            DetectorKind::ZScore,
        ],
        metric: Metric::Ade,
        mtfa_frames: 300.0,
        mc: McOptions {
            trials: 100,
            seed: 1,
            max_len: 10_000,
        },
        options: DetectorOptions::default(),
        max_k: 2,
        block_frames: Some(30),
    };
    let calibration = calibrate_detectors(
        &Pools::streams(&pools.pre, Metric::Ade),
        &pools.values(Metric::Ade).1,
        &spec,
    )
    .unwrap();

    // The native closed-loop run, its monitor frames written as `oodwatch run` does.
    let mut make = || Ok::<Box<dyn TrafficBackend>, BackendError>(Box::new(NativeBackend::new()));
    let mut recorder = MemoryRecorder::default();
    let (ran, world) = run_experiment(
        &mut make,
        &native,
        &cv,
        &calibration,
        &config,
        &mut recorder,
    )
    .unwrap();
    let per_frame = native.steps_per_frame();
    let kept: Vec<&Frame> = recorder
        .frames
        .iter()
        .filter(|f| f.index % per_frame == 0)
        .collect();
    let dir = folder("round-trip");
    let csv = dir.join("trajectories.csv");
    {
        let out = BufWriter::new(std::fs::File::create(&csv).unwrap());
        let mut writer = TrajectoryWriter::new(out).unwrap();
        for (k, f) in kept.iter().enumerate() {
            writer
                .write_frame(k as u64, f, |l| world.lane_name(l))
                .unwrap();
        }
        writer.finish().unwrap();
    }

    // The same traffic, replayed open loop with the same detectors.
    let replayed = replay_scenario(
        &csv,
        "oodwatch",
        (0.0, native.duration_s()),
        "preset = \"apolloscape\"",
        // The built-in's tracker with the same seed: the same observations.
        "ego = 0\n\n[monitor]\ntarget = 1\n\n[ood]\nonset_s = 40.0\n\n[perception]\nposition_noise_m = { min = 0.05, max = 0.5 }\ncorrelation_s = 0.3\n",
    )
    .with_seed(native.seed());
    assert_eq!(replayed.perception(), native.perception());
    let mut make = || Ok::<Box<dyn TrafficBackend>, BackendError>(Box::new(ReplayBackend::new()));
    let (again, _) = run_experiment(
        &mut make,
        &replayed,
        &cv,
        &calibration,
        &config,
        &mut MemoryRecorder::default(),
    )
    .unwrap();
    assert!(again.open_loop && again.outcomes.is_empty());
    assert!(!ran.stream.is_empty());
    // Bit-identical: same frames (times and positions read back exactly), same
    // predictions, same errors, same detector statistics and alarms.
    assert_eq!(ran.stream, again.stream);
    assert_eq!(ran.detectors, again.detectors);
}

#[test]
fn a_history_perturbation_of_a_recorded_vehicle_is_executed_by_the_monitor() {
    let rows: Vec<String> = (0..=100)
        .map(|f| ngsim_row(6, f, 6.0, 4.0 * f as f64, 40.0, 1))
        .collect();
    let s = perturbation_replay("perturbation", &rows, "target = 6", "agent = 6\n");
    let perturbed_at = perturbed_predictions(&s);
    assert!(!perturbed_at.is_empty());
    assert!(
        perturbed_at
            .iter()
            .all(|(t, a)| (5.0..=8.0).contains(t) && *a == 6),
        "{perturbed_at:?}"
    );
}

/// A 10 s replay of the NGSIM `rows` (0.5 s frames, L_I = L_O = 4) watching
/// `monitor`, with a 0.5 m history perturbation from 5 s to 8 s of the agent
/// `agent` names (`agent = ID\n`, or nothing: every watched agent).
fn perturbation_replay(name: &str, rows: &[String], monitor: &str, agent: &str) -> Scenario {
    let file = write(
        &folder(name),
        "p.csv",
        &format!("{NGSIM_HEADER}\n{}\n", rows.join("\n")),
    );
    replay_scenario(
        &file,
        "ngsim",
        (0.0, 10.0),
        "frame_step_s = 0.5\nhistory_frames = 4\nfuture_frames = 4",
        &format!(
            "\n[monitor]\n{monitor}\n\n[[deviations]]\ntime_s = 5.0\n{agent}\
             kind = \"history-perturbation\"\nduration_s = 3.0\nmagnitude_m = 0.5\n"
        ),
    )
}

/// The (time, agent) of every prediction of `s`'s replay, predicted by constant
/// velocity (L_I = L_O = 4), that was made from a perturbed history; the runner
/// leaves observation-level deviations to the monitor.
fn perturbed_predictions(s: &Scenario) -> Vec<(f64, u32)> {
    let cv = ConstantVelocity::new(4, 4).unwrap();
    let config = MonitorConfig {
        perturbations: stack::experiment::perturbation_plans(s, &experiment_config(), Metric::Ade),
        ..MonitorConfig::scoring(Watch::from(s.monitor()), 0.0)
    };
    let mut monitor = Monitor::new(&cv, config);
    let mut perturbed = Vec::new();
    sim::run(
        &mut ReplayBackend::new(),
        s,
        |_, f: &Frame, _: &ReplayBackend| {
            let step = monitor.observe(f)?;
            perturbed.extend(
                step.predictions
                    .iter()
                    .filter(|p| p.perturbed_frame.is_some())
                    .map(|p| (step.time_s, p.agent)),
            );
            Ok::<(), predict::PredictError>(())
        },
    )
    .unwrap();
    perturbed
}

#[test]
fn a_recording_set_reads_each_files_span_and_longest_vehicle_and_replays_it() {
    let dir = folder("set");
    // File k: vehicle 10 + k from frame 1 to 14 + k, vehicle 2 from frame 0 to 9,
    // and a pedestrian (not kept) in every frame 0 to 30.
    for k in 0..3_i64 {
        let mut text = String::new();
        for f in 0..=30_i64 {
            text.push_str(&format!(
                "{f} 77 3 0.0 {} 0.0 0.5 0.5 1.7 0.0\r\n",
                f as f64
            ));
            if f <= 9 {
                text.push_str(&format!(
                    "{f} 2 1 {} 5.0 0.0 4.0 1.8 1.5 0.0\r\n",
                    4.0 * f as f64
                ));
            }
            if (1..=14 + k).contains(&f) {
                let x = 3.0 * f as f64;
                text.push_str(&format!("{f} {} 2 {x} 0.0 0.0 9.0 2.5 3.2 0.0\r\n", 10 + k));
            }
        }
        write(&dir, &format!("result_{k}_frame.txt"), &text);
    }
    let toml = dir.join("set.toml");
    std::fs::write(
        &toml,
        "[scenario]\nname = \"set\"\ndescription = \"A set\"\nseed = 1\n\n[sampling]\n\
         preset = \"apolloscape\"\nhistory_frames = 2\nfuture_frames = 2\n\n[replay]\n\
         files = [\"result_*_frame.txt\"]\nformat = \"apolloscape\"\nego = \"longest\"\n\n\
         [monitor]\nradius_m = 100.0\n",
    )
    .unwrap();
    let s = stack::sources::resolve(toml.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.recording_set().unwrap().recordings.len(), 3);
    assert_eq!(stack::sources::distinct_runs(&s, 100), 3);
    let third = s.clone().with_seed(3);
    let r = third.replay().unwrap();
    assert!(
        r.file.ends_with("result_2_frame.txt"),
        "{}",
        r.file.display()
    );
    // Vehicle 12 (14 + 2 frames) outlasts vehicle 2 (10); the pedestrian is not a
    // vehicle. Its span: frames 1 to 16.
    assert_eq!((r.ego, r.start_s, r.end_s), (Some(12), 0.5, 8.0));
    let mut world = replay(&third).unwrap();
    assert_eq!(world.frame().agent(EGO_ID).unwrap().x_m, 3.0);
    assert!(world.frame().agent(2).is_some());
    let mut last = world.frame().clone();
    while world.step().is_ok() {
        last = world.frame().clone();
    }
    assert_eq!(last.time_s, 7.5);
    assert_eq!(last.agent(EGO_ID).unwrap().x_m, 48.0);
    // Without the reader, the scenarios crate alone refuses the set.
    let err = scenarios::resolve(toml.to_str().unwrap()).expect_err("no reader");
    assert!(err.to_string().contains("through oodwatch"), "{err}");
    // As a reference it is watched as the scenario under test watches: a radius,
    // never a vehicle named by an id its recordings do not share.
    let target = stack::sources::resolve("straight-deceptive").unwrap();
    let err = stack::sources::watched_as(&s, &target).expect_err("ids differ per file");
    assert!(err.to_string().contains("recording set"), "{err}");
    let radius = s
        .clone()
        .with_monitor(scenarios::Monitor::Neighbours { radius_m: 30.0 });
    let watched = stack::sources::watched_as(&s, &radius).unwrap();
    assert_eq!(
        watched.monitor(),
        &scenarios::Monitor::Neighbours { radius_m: 30.0 }
    );
}

#[test]
fn a_history_perturbation_without_an_agent_perturbs_every_watched_agent() {
    let rows: Vec<String> = (0..=100)
        .flat_map(|f| {
            [
                ngsim_row(6, f, 6.0, 4.0 * f as f64, 40.0, 1),
                ngsim_row(8, f, 18.0, 50.0 + 3.0 * f as f64, 30.0, 2),
            ]
        })
        .collect();
    let s = perturbation_replay("perturb-all", &rows, "all = true", "");
    assert_eq!(s.deviations()[0].agent, None);
    let all = perturbed_predictions(&s);
    let outside: Vec<_> = all
        .iter()
        .filter(|(t, _)| !(5.0..=8.0).contains(t))
        .collect();
    let perturbed: std::collections::BTreeSet<u32> = all.iter().map(|(_, a)| *a).collect();
    assert_eq!(perturbed.into_iter().collect::<Vec<_>>(), [6, 8]);
    assert!(outside.is_empty(), "{outside:?}");
}
