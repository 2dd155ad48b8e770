//! Parameter sweeps of a batch: every combination of run settings and scenario
//! fields run as its own group, its values in the result, the summaries, the tidy
//! `runs.csv` and one figure per parameter; misuse refused with what is wrong.

mod common;

use common::{error_report, fresh_dir, ok, oodwatch};

fn batch_file(dir: &std::path::Path, sweep: &str) -> std::path::PathBuf {
    let path = dir.join("batch.toml");
    std::fs::write(
        &path,
        format!(
            "[batch]\nscenarios = [\"straight-deceptive\"]\nseeds = [1]\nhandover = [\"mix\"]\n\
             detectors = [\"mix\", \"single\"]\nmtfa_frames = 300\ntrials = 100\n\
             calibration_runs = 1\ncalibration_hours = 0.5\nvalidation_hours = 0.5\n\n{sweep}"
        ),
    )
    .unwrap();
    path
}

const SWEEP: &str = "[sweep]\ntakeover_s = [1.0, 4.0]\n\n[sweep.scenario]\n\
                     \"deviations.0.offset_m\" = { from = -0.3, to = -0.7, step = -0.4 }\n";

fn batch(file: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "batch",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ];
    args.extend_from_slice(extra);
    oodwatch(&args)
}

#[test]
fn every_point_runs_with_its_values_and_the_tables_carry_them() {
    let d = fresh_dir("batch_sweep", "points");
    let file = batch_file(&d, SWEEP);
    let out = d.join("out");
    let printed = ok(&batch(&file, &out, &[]));
    assert!(printed.starts_with("4 runs: 4 finished now"), "{printed}");
    for f in [
        "sweep-takeover_s.png",
        "sweep-deviations.0.offset_m.svg",
        "runs.csv",
    ] {
        assert!(out.join(f).is_file(), "{f} missing: {printed}");
    }
    let point = "deviations.0.offset_m=-0.7,takeover_s=4.0";
    let result: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            out.join("runs")
                .join(point)
                .join("straight-deceptive/cv/mix/seed-1/result.json"),
        )
        .unwrap(),
    )
    .unwrap();
    assert_eq!(result["settings"]["takeover_s"], 4.0);
    assert_eq!(result["parameters"]["takeover_s"], 4.0);
    assert_eq!(result["parameters"]["deviations.0.offset_m"], -0.7);
    // The run names its group's calibration instead of repeating it.
    let calibration = result["calibration_file"].as_str().unwrap();
    assert_eq!(
        calibration,
        "calibrations/deviations.0.offset_m=-0.7/straight-deceptive/cv.json"
    );
    assert!(out.join(calibration).is_file());
    assert!(result.get("calibration").is_none());

    // The scenario's field reached the world: the post-change pools differ.
    let post = |offset: &str| -> serde_json::Value {
        let f = out
            .join("calibrations")
            .join(format!("deviations.0.offset_m={offset}"))
            .join("straight-deceptive/cv.json");
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(f).unwrap()).unwrap()
            ["post_values"]
            .clone()
    };
    assert_ne!(post("-0.3"), post("-0.7"));
    // No calibration depends on the takeover time: its points share one.
    let calibrations = std::fs::read_dir(out.join("calibrations")).unwrap().count();
    assert_eq!(calibrations, 2, "one calibration per drift");

    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let header = summary.lines().next().unwrap();
    assert!(
        header.starts_with(
            "scenario,predictor,handover_detector,seed,deviations.0.offset_m,takeover_s,onset_s,"
        ),
        "{header}"
    );
    assert_eq!(summary.lines().count(), 5);
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    // It opens with what the batch file set apart from the defaults; the swept
    // takeover time is the groups' own.
    let opening = md.lines().next().unwrap();
    assert!(
        opening.starts_with(
            "Run settings apart from the defaults: `calibration_hours = 0.5`, \
             `calibration_runs = 1`, `detectors = [\"mix\", \"single\"]`, `mtfa_frames = 300"
        ) && opening.contains("`trials = 100`")
            && !opening.contains("takeover_s"),
        "{opening}"
    );
    assert!(
        md.contains("| deviations.0.offset_m=-0.3, takeover_s=1.0 | straight-deceptive |"),
        "{md}"
    );

    let mut runs = csv::Reader::from_path(out.join("runs.csv")).unwrap();
    let columns = runs.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = runs.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 4 * 2, "one row per run and detector");
    let at = |name: &str| columns.iter().position(|c| c == name).unwrap();
    let takeovers: std::collections::BTreeSet<&str> =
        rows.iter().map(|r| &r[at("takeover_s")]).collect();
    assert_eq!(takeovers.into_iter().collect::<Vec<_>>(), ["1.0", "4.0"]);
    assert!(
        rows.iter()
            .all(|r| ["mix", "single"].contains(&&r[at("detector")]))
    );
    assert!(
        rows.iter()
            .all(|r| !r[at("threshold")].is_empty() && !r[at("monitor_collisions")].is_empty())
    );

    // Resuming with other swept parameters would mix layouts: refused.
    let other = batch_file(&d, "[sweep]\ntakeover_s = [1.0, 4.0]\n");
    let e = error_report(&batch(&other, &out, &["--resume"]));
    assert!(e.contains("the swept parameters"), "{e}");
    // More values of the same parameters extend the batch.
    let more = batch_file(
        &d,
        "[sweep]\ntakeover_s = [1.0, 4.0, 6.0]\n\n[sweep.scenario]\n\"deviations.0.offset_m\" = [-0.3, -0.7]\n",
    );
    let printed = ok(&batch(&more, &out, &["--resume"]));
    assert!(
        printed.starts_with("6 runs: 2 finished now, 4 already done"),
        "{printed}"
    );
}

#[test]
fn misuse_of_a_sweep_is_refused_naming_it() {
    let d = fresh_dir("batch_sweep", "misuse");
    for (sweep, says) in [
        (
            "[sweep]\ntakover_s = [1.0]\n",
            "`takover_s` is not a run setting",
        ),
        ("[sweep]\nseeds = [1, 2]\n", "`seeds` is not swept here"),
        ("[sweep]\ntakeover_s = []\n", "`takeover_s` lists no values"),
        (
            "[sweep]\ntakeover_s = { from = 1, to = 2, step = -1 }\n",
            "does not lead from 1 to 2",
        ),
        (
            "[sweep]\ntakeover_s = [1.0, -1.0]\n",
            "takeover_s: must be >= 0, got -1 (at the sweep point takeover_s=-1.0)",
        ),
        (
            "[sweep.scenario]\n\"deviations.0.offset_m\" = [-0.3, -2.0]\n",
            "batch scenario `straight-deceptive` at the sweep point deviations.0.offset_m=-2.0",
        ),
        (
            "[sweep.scenario]\n\"deviations.4.offset_m\" = [-0.3]\n",
            "`deviations` has 1 entries, so there is no position 4",
        ),
    ] {
        let file = batch_file(&d, sweep);
        let out = d.join("out");
        let e = error_report(&batch(&file, &out, &[]));
        assert!(e.contains(says), "{sweep}: {e}");
        assert!(
            e.contains("batch.toml") || e.contains("batch scenario"),
            "{e}"
        );
        assert!(
            !out.join("runs").exists(),
            "nothing runs for a refused sweep"
        );
    }
}
