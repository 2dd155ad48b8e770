//! End-to-end tests of the Rerun recordings of `run` and `batch`, read back with the
//! `rerun` command of the pinned Python environment (made by
//! `scripts/setup-python.sh`, which the test script runs first).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{FAST, ok, oodwatch};

fn dir(name: &str) -> std::path::PathBuf {
    common::fresh_dir("cli_record", name)
}

/// Two detectors are enough for a recording.
const DETECTORS: [&str; 2] = ["--detectors", "mix,zscore"];
/// Scores before this time do not reach the detectors (`testbed::SETTLE_S`).
const SETTLE_S: f64 = 10.0;

/// The `rerun` command of the pinned environment.
fn rerun() -> PathBuf {
    let venv = std::env::var_os("OODWATCH_VENV").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv"),
        PathBuf::from,
    );
    let exe = venv.join("bin").join("rerun");
    assert!(
        exe.is_file(),
        "{} is missing: run scripts/setup-python.sh",
        exe.display()
    );
    exe
}

fn rrd(args: &[&str], file: &Path) -> String {
    ok(&Command::new(rerun())
        .arg("rrd")
        .args(args)
        .arg(file)
        .output()
        .unwrap())
}

/// Rows per entity path and archetype, from `rerun rrd print`.
fn rows(file: &Path) -> BTreeMap<(String, String), usize> {
    let mut rows = BTreeMap::new();
    for line in rrd(&["print"], file).lines() {
        // Chunk(…) with 61 rows (2.5 KiB) - /detectors/mix/agent_1 - data columns: [Scalars:scalars]
        let Some(rest) = line.strip_prefix("Chunk(") else {
            continue;
        };
        let n: usize = rest
            .split(" with ")
            .nth(1)
            .and_then(|r| r.split(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{line}"));
        let mut parts = rest.split(" - ");
        let entity = parts.nth(1).unwrap().to_owned();
        let archetype = parts
            .next()
            .and_then(|c| c.strip_prefix("data columns: ["))
            .and_then(|c| c.split(':').next())
            .unwrap_or_else(|| panic!("{line}"))
            .to_owned();
        *rows.entry((entity, archetype)).or_default() += n;
    }
    rows
}

/// `straight-perturbed`, cut to 40 s with the attack from 25 s, and an attack of
/// 2 m rather than 0.5 m, so that it stands out from the tracker's noise and the
/// handover it starts is recorded too.
fn short_scenario(d: &Path) -> PathBuf {
    let library = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/src/library");
    let text = std::fs::read_to_string(library.join("straight-perturbed.toml")).unwrap();
    let short = text
        .replace(
            "name = \"straight-perturbed\"",
            "name = \"short-perturbed\"",
        )
        .replace("duration_s = 90.0", "duration_s = 40.0")
        .replace("time_s = 40.0", "time_s = 25.0")
        .replace("duration_s = 50.0", "duration_s = 15.0")
        .replace("onset_s = 40.0", "onset_s = 25.0")
        .replace("magnitude_m = 0.5", "magnitude_m = 2.0");
    assert_ne!(text, short);
    let path = d.join("short.toml");
    std::fs::write(&path, short).unwrap();
    path
}

#[test]
fn run_records_the_documented_entities_on_one_timeline() {
    let d = dir("run");
    let scenario = short_scenario(&d);
    let out = d.join("out");
    let file = d.join("run.rrd");
    let mut args = vec![
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--record",
        file.to_str().unwrap(),
        // The quicker of the two detectors hands over, after a fixed takeover
        // time, so that the human drives before the run ends.
        "--handover",
        "zscore",
        "--takeover-log-sd",
        "0",
    ];
    args.extend(FAST);
    args.extend(DETECTORS);
    let printed = ok(&oodwatch(&args));
    assert!(printed.contains("run.rrd"), "{printed}");
    assert!(file.is_file() && !d.join("run.rrd.partial").exists());
    rrd(&["verify"], &file);

    let rows = rows(&file);
    let count = |entity: &str, archetype: &str| {
        rows.get(&(entity.to_owned(), archetype.to_owned()))
            .copied()
            .unwrap_or(0)
    };
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let steps = summary["steps"].as_u64().unwrap() as usize + 1;
    let frames = summary["frames"].as_u64().unwrap() as usize;
    // The scene: static road and view, a box set each step, the predictions each
    // monitor frame.
    for (entity, archetype) in [
        ("/world", "ViewCoordinates"),
        ("/world/road", "LineStrips3D"),
        ("/info", "TextDocument"),
    ] {
        assert_eq!(count(entity, archetype), 1, "{entity}: {rows:?}");
    }
    assert_eq!(count("/world/agents", "Boxes3D"), steps);
    for entity in ["history", "forecast", "scored", "truth"] {
        let path = format!("/world/predictions/{entity}");
        assert_eq!(count(&path, "LineStrips3D"), frames, "{path}");
    }
    assert_eq!(count("/world/predictions/perturbed", "Points3D"), frames);
    for entity in ["control", "ood", "accel_mps2", "speed_mps"] {
        assert_eq!(count(&format!("/drive/{entity}"), "Scalars"), steps);
    }

    // The error streams and W_t: one sample per score of the target (agent 1), the
    // detectors only from the end of the settling time on; with the default fusion
    // (`sum`) W_t is the scene's detector's.
    let stream = std::fs::read_to_string(out.join("stream.csv")).unwrap();
    let times: Vec<f64> = stream
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    let settled = times.iter().filter(|&&t| t >= SETTLE_S - 1e-9).count();
    assert!(settled > 20 && settled < times.len(), "{settled}");
    for metric in ["ade", "fde", "rmse", "lateral"] {
        assert_eq!(
            count(&format!("/errors/{metric}/agent_1"), "Scalars"),
            times.len()
        );
    }
    for detector in ["mix", "zscore"] {
        let w = format!("/detectors/{detector}/scene");
        assert_eq!(count(&w, "Scalars"), settled, "{w}");
        assert_eq!(count(&w, "SeriesLines"), 1, "{w}");
        let b = format!("/detectors/{detector}/threshold");
        assert_eq!(count(&b, "Scalars"), settled, "{b}");
    }

    // The events: onset and attack at 25 s, and the handover if the monitor alarmed.
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    let alarmed = !results["outcomes"][0]["alarm_s"].is_null();
    assert!(alarmed, "the attack is large enough to alarm: {results}");
    for marker in ["ood_onset", "deviation", "alarm", "human_in_control"] {
        let path = format!("/world/markers/{marker}");
        assert_eq!(count(&path, "Points3D"), 1, "{path}");
    }
    assert!(count("/events", "TextLog") >= 4);
}

#[test]
fn batch_records_each_run_on_request() {
    let d = dir("batch");
    let scenario = short_scenario(&d);
    let spec = d.join("batch.toml");
    std::fs::write(
        &spec,
        format!(
            "[batch]\nscenarios = [\"{}\"]\nseeds = {{ first = 1, count = 2 }}\n\
             detectors = [\"mix\"]\nhandover = [\"mix\"]\ntrials = 200\ncalibration_runs = 1\ncalibration_hours = 0.5\nvalidation_hours = 0.5\nmtfa_hours = 0.05\n\
             fusion = \"max\"\n",
            scenario.display()
        ),
    )
    .unwrap();
    let out = d.join("out");
    ok(&oodwatch(&[
        "batch",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--record",
        "--jobs",
        "2",
    ]));
    let runs = out.join("runs/short-perturbed/cv/mix");
    for seed in ["seed-1", "seed-2"] {
        let file = runs.join(seed).join("recording.rrd");
        rrd(&["verify"], &file);
        let rows = rows(&file);
        // With `fusion = "max"` each agent has its own detectors, and entities.
        assert!(
            rows.contains_key(&("/detectors/mix/agent_1".into(), "Scalars".into())),
            "{rows:?}"
        );
    }
    let plain = d.join("plain");
    ok(&oodwatch(&[
        "batch",
        spec.to_str().unwrap(),
        "--out",
        plain.to_str().unwrap(),
    ]));
    assert!(
        !plain
            .join("runs/short-perturbed/cv/mix/seed-1/recording.rrd")
            .exists()
    );
}
