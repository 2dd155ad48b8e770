//! Run identity of batches: labels that would share a folder are refused, every
//! result records its settings, and `--resume` refuses a folder made with other
//! settings, naming them.

mod common;

use common::{error_report, fresh_dir, ok, oodwatch};

/// A one-scenario batch with fast calibration; `extra` adds lines to `[batch]`.
fn batch_file(dir: &std::path::Path, seeds: &str, extra: &str) -> std::path::PathBuf {
    let path = dir.join("batch.toml");
    std::fs::write(
        &path,
        format!(
            "[batch]\nscenarios = [\"straight-perturbed\"]\nseeds = {seeds}\n\
             detectors = [\"mix\", \"single\"]\nmtfa_frames = 300\ncalibration_runs = 1\ncalibration_hours = 0.5\nvalidation_hours = 0.5\n{extra}"
        ),
    )
    .unwrap();
    path
}

#[test]
fn predictors_whose_labels_collide_are_refused_naming_both() {
    let d = fresh_dir("batch_identity", "collide");
    for m in ["m1", "m2"] {
        std::fs::create_dir_all(d.join(m)).unwrap();
    }
    let file = batch_file(
        &d,
        "[1]",
        "trials = 100\npredictors = [\"ridge:m1/ridge.json\", \"ridge:m2/ridge.json\"]\n",
    );
    let o = oodwatch(&[
        "batch",
        file.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let first = error_report(&o);
    assert!(first.contains("batch.predictors"), "{first}");
    assert!(
        first.contains("m1/ridge.json") && first.contains("m2/ridge.json"),
        "{first}"
    );
    assert!(first.contains("`ridge-ridge`"), "{first}");
    assert!(
        !d.join("out").exists(),
        "nothing is written for a refused batch"
    );
}

#[test]
fn resume_refuses_other_settings_and_accepts_more_seeds() {
    let d = fresh_dir("batch_identity", "resume");
    let out = d.join("out");
    let out_s = out.to_str().unwrap();
    let file = batch_file(&d, "[1]", "trials = 100\n");
    ok(&oodwatch(&[
        "batch",
        file.to_str().unwrap(),
        "--out",
        out_s,
    ]));
    let result: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("runs/straight-perturbed/cv/mix/seed-1/result.json"))
            .unwrap(),
    )
    .unwrap();
    assert_eq!(result["settings"]["trials"], 100);
    assert_eq!(result["settings"]["mtfa_frames"], 300.0);
    assert_eq!(result["settings"]["handover"], "mix");

    // Other thresholds would be mixed into one summary: refused, naming the key.
    let edited = batch_file(&d, "[1]", "trials = 150\n");
    let o = oodwatch(&[
        "batch",
        edited.to_str().unwrap(),
        "--out",
        out_s,
        "--resume",
    ]);
    let first = error_report(&o);
    assert!(first.contains("(trials differ"), "{first}");

    // More seeds with the same settings extend the batch.
    let more = batch_file(&d, "[1, 2]", "trials = 100\n");
    let text = ok(&oodwatch(&[
        "batch",
        more.to_str().unwrap(),
        "--out",
        out_s,
        "--resume",
    ]));
    assert!(
        text.starts_with("2 runs: 1 finished now, 1 already done"),
        "{text}"
    );
}
