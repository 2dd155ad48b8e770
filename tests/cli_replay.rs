//! End-to-end tests of replays: `run`, `batch` and `train` on recorded trajectories
//! (files in the NGSIM layout written here, and a native run's own CSV).

use std::path::Path;
use std::process::Output;

mod common;
use common::{FAST, ok, oodwatch};

fn dir(name: &str) -> std::path::PathBuf {
    common::fresh_dir("cli_replay", name)
}

/// One `error:` line on stderr, status 1.
fn fails(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with("error: ") && err.lines().count() == 1,
        "{err}"
    );
    err
}

/// Nine vehicles on three lanes in the public NGSIM CSV layout (feet, 0.1 s
/// frames from Frame_ID 1), `seconds` long; vehicle 5 weaves from `weave_s` on.
fn ngsim_fixture(path: &Path, seconds: f64, weave_s: f64) {
    let mut out = String::from(
        "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway\n",
    );
    let frames = (seconds * 10.0).round() as i64 + 1;
    for id in 1..=9_i64 {
        let lane = id % 3 + 1;
        let (y0, v) = (50.0 + 45.0 * id as f64, 40.0 + 1.5 * id as f64);
        for k in 0..frames {
            let t = k as f64 * 0.1;
            let mut x = 6.0 + 12.0 * (lane - 1) as f64 + 0.3 * (0.7 * t + id as f64).sin();
            let mut y = y0 + v * t;
            if id == 5 && t >= weave_s {
                x += 3.0 * (1.5 * (t - weave_s)).sin();
                y += 4.0 * (0.9 * (t - weave_s)).sin();
            }
            out.push_str(&format!(
                "{id},{},{frames},{},{x:.3},{y:.3},0,0,15.0,6.0,2,{v:.2},0.00,{lane},0,0,0.00,0.00\n",
                k + 1,
                1_118_846_980_200 + 100 * k
            ));
        }
    }
    std::fs::write(path, out).unwrap();
}

/// A replay scenario over `file` (relative to the scenario), with `tail` appended.
fn scenario(path: &Path, file: &str, format: &str, span: (f64, f64), tail: &str) {
    std::fs::write(
        path,
        format!(
            "[scenario]\nname = \"{}\"\ndescription = \"A replay\"\nseed = 1\n\n\
             [sampling]\npreset = \"apolloscape\"\n\n\
             [replay]\nfile = \"{file}\"\nformat = \"{format}\"\nstart_s = {}\nend_s = {}\n{tail}",
            path.file_stem().unwrap().to_str().unwrap(),
            span.0,
            span.1
        ),
    )
    .unwrap();
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn run_replays_an_ngsim_file_open_loop_and_refuses_a_simulator() {
    let d = dir("ngsim");
    ngsim_fixture(&d.join("us101.csv"), 62.0, 30.0);
    let toml = d.join("weave.toml");
    scenario(
        &toml,
        "us101.csv",
        "ngsim",
        (1.0, 61.0),
        "ego = 2\n\n[monitor]\nradius_m = 60.0\n\n[ood]\nonset_s = 30.0\n",
    );
    let out_dir = d.join("run");
    let mut args = vec![
        "run",
        toml.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ];
    args.extend(FAST);
    let out = ok(&oodwatch(&args));
    assert!(out.contains("weave (replay backend, cv predictor"), "{out}");
    assert!(
        out.contains("handover   not applicable: open loop"),
        "{out}"
    );
    for f in [
        "trajectories.csv",
        "stream.csv",
        "result.json",
        "summary.json",
        "stream.png",
    ] {
        assert!(out_dir.join(f).is_file(), "{f}");
    }
    let results = json(&out_dir.join("result.json"));
    assert_eq!(results["backend"], "replay");
    assert_eq!(results["open_loop"], true);
    assert_eq!(results["outcomes"].as_array().unwrap().len(), 0);
    assert_eq!(results["detectors"].as_array().unwrap().len(), 6);
    // The recording before the onset is the in-distribution reference.
    assert_eq!(results["calibration"]["pre_source"], "weave");
    let summary = json(&out_dir.join("summary.json"));
    assert_eq!(summary["replay"]["format"], "ngsim");
    assert_eq!(summary["replay"]["ego"], 2);
    assert_eq!(summary["frames"], 121);
    // The replayed frames: the ego (vehicle 2) under id 0, metres, the lane names.
    let csv = std::fs::read_to_string(out_dir.join("trajectories.csv")).unwrap();
    let ego = csv.lines().nth(1).unwrap();
    assert!(
        ego.starts_with("0,0,0,") && ego.ends_with(",13.1064,lane-3"),
        "{ego}"
    );

    let mut args = vec![
        "run",
        toml.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ];
    args.extend(["--backend", "native"]);
    let err = fails(&oodwatch(&args));
    assert!(
        err.contains("replays recorded traffic ([replay] table): it runs on the replay backend, not on `native`"),
        "{err}"
    );
}

#[test]
fn a_native_run_replayed_from_its_csv_has_the_same_error_stream() {
    let d = dir("round-trip");
    let native = d.join("native");
    let mut args = vec![
        "run",
        "straight-deceptive",
        "--out",
        native.to_str().unwrap(),
        "--no-plots",
    ];
    args.extend(FAST);
    ok(&oodwatch(&args));
    let toml = d.join("again.toml");
    scenario(
        &toml,
        "native/trajectories.csv",
        "oodwatch",
        (0.0, 90.0),
        // The built-in's tracker with the same seed: the same observations.
        "ego = 0\n\n[monitor]\ntarget = 1\n\n[ood]\nonset_s = 40.0\n\n[perception]\nposition_noise_m = { min = 0.05, max = 0.5 }\ncorrelation_s = 0.3\n",
    );
    let replayed = d.join("replayed");
    // The seed of `straight-deceptive`, which seeds its tracker.
    let mut args = vec![
        "run",
        toml.to_str().unwrap(),
        "--out",
        replayed.to_str().unwrap(),
        "--no-plots",
        "--seed",
        "2",
    ];
    args.extend(FAST);
    ok(&oodwatch(&args));
    // frame, time, agent, made frame and the three errors of every scored
    // prediction, as written (shortest round-trip form): bit-identical. The detector
    // columns differ, because the calibrations do.
    let errors = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p.join("stream.csv"))
            .unwrap()
            .lines()
            .map(|l| l.split(',').take(7).collect::<Vec<_>>().join(","))
            .collect()
    };
    let (a, b) = (errors(&native), errors(&replayed));
    assert!(a.len() > 100, "{} rows", a.len());
    assert_eq!(a, b);
}

#[test]
fn a_false_alarm_study_needs_an_in_distribution_reference() {
    let d = dir("no-onset");
    ngsim_fixture(&d.join("calm.csv"), 122.0, 1e9);
    let study = d.join("study.toml");
    scenario(
        &study,
        "calm.csv",
        "ngsim",
        (61.0, 121.0),
        "ego = 2\n\n[monitor]\nradius_m = 60.0\n",
    );
    let reference = d.join("reference.toml");
    scenario(
        &reference,
        "calm.csv",
        "ngsim",
        (1.0, 61.0),
        "ego = 2\n\n[monitor]\nradius_m = 60.0\n",
    );
    let out_dir = d.join("run");
    let mut args = vec![
        "run",
        study.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ];
    args.extend(FAST);
    let err = fails(&oodwatch(&args));
    assert!(err.contains("--id-scenario"), "{err}");
    args.extend(["--id-scenario", reference.to_str().unwrap(), "--no-plots"]);
    let out = ok(&oodwatch(&args));
    let results = json(&out_dir.join("result.json"));
    assert_eq!(results["onset_s"], serde_json::Value::Null);
    assert_eq!(results["calibration"]["pre_source"], "reference");
    // No onset: every alarm is a false one.
    for d in results["detectors"].as_array().unwrap() {
        assert_eq!(d["false_alarm"], d["alarm_s"].is_number(), "{d}\n{out}");
    }
}

#[test]
fn batch_runs_a_replay_once_and_train_learns_from_one() {
    let d = dir("batch-train");
    ngsim_fixture(&d.join("us101.csv"), 62.0, 30.0);
    scenario(
        &d.join("weave.toml"),
        "us101.csv",
        "ngsim",
        (1.0, 61.0),
        "ego = 2\n\n[monitor]\nradius_m = 60.0\n\n[ood]\nonset_s = 30.0\n",
    );
    let batch = d.join("batch.toml");
    std::fs::write(
        &batch,
        "[batch]\nscenarios = [\"weave.toml\"]\nseeds = [1, 2, 3]\ndetectors = [\"mix\", \"robust\"]\n\
         trials = 200\ncalibration_runs = 1\ncalibration_hours = 0.5\nvalidation_hours = 0.5\n",
    )
    .unwrap();
    let out_dir = d.join("out");
    let out = ok(&oodwatch(&[
        "batch",
        batch.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--jobs",
        "1",
    ]));
    assert!(out.starts_with("1 runs: 1 finished now"), "{out}");
    let md = std::fs::read_to_string(out_dir.join("summary.md")).unwrap();
    let row = md.lines().find(|l| l.starts_with("| weave ")).unwrap();
    assert!(row.ends_with("| n/a | n/a |"), "{row}");
    // A recording has no handover policies to pair.
    assert_eq!(
        md.lines().filter(|l| l.starts_with("| weave ")).count(),
        1,
        "{md}"
    );
    let csv = std::fs::read_to_string(out_dir.join("summary.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().ends_with(",,,,,"), "{csv}");

    scenario(
        &d.join("calm.toml"),
        "us101.csv",
        "ngsim",
        (1.0, 29.0),
        "\n[monitor]\ntarget = 4\n",
    );
    let model = d.join("ridge.json");
    let calm = d.join("calm.toml");
    let out = ok(&oodwatch(&[
        "train",
        "--scenario",
        calm.to_str().unwrap(),
        "--predictor",
        "ridge",
        "--out",
        model.to_str().unwrap(),
    ]));
    assert!(
        out.contains("trained ridge on the recording of `calm`"),
        "{out}"
    );
    assert!(model.is_file());
}
