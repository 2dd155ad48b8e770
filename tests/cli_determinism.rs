//! Determinism: the same inputs give bit-identical outputs, run after run and
//! whatever the number of parallel jobs. Every file of a batch is compared byte for
//! byte, the summaries included (they hold no wall-clock time).

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{BIN, tree};

fn dir(name: &str) -> std::path::PathBuf {
    common::fresh_dir("cli_determinism", name)
}

fn ok(args: &[&str]) -> String {
    let o = Command::new(BIN).args(args).output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn assert_same_trees(a: &Path, b: &Path, what: &str) {
    let (ta, tb) = (tree(a), tree(b));
    assert_eq!(
        ta.keys().collect::<Vec<_>>(),
        tb.keys().collect::<Vec<_>>(),
        "{what}: different files"
    );
    for (p, bytes) in &ta {
        assert!(tb[p] == *bytes, "{what}: {} differs", p.display());
    }
}

#[test]
fn trained_models_are_bit_identical_across_runs() {
    let d = dir("train");
    for predictor in ["ridge", "gru"] {
        let files: Vec<PathBuf> = (0..2)
            .map(|i| d.join(format!("{predictor}-{i}.json")))
            .collect();
        for f in &files {
            ok(&[
                "train",
                "--predictor",
                predictor,
                "--runs",
                "1",
                "--epochs",
                "2",
                "--hidden",
                "8",
                "--out",
                f.to_str().unwrap(),
            ]);
        }
        assert!(
            std::fs::read(&files[0]).unwrap() == std::fs::read(&files[1]).unwrap(),
            "{predictor}: two trainings differ"
        );
    }
}

#[test]
fn a_batch_is_bit_identical_across_runs_and_between_one_and_two_jobs() {
    let d = dir("batch");
    ok(&[
        "train",
        "--predictor",
        "ridge",
        "--runs",
        "1",
        "--out",
        d.join("ridge.json").to_str().unwrap(),
    ]);
    let file = d.join("batch.toml");
    std::fs::write(
        &file,
        "[batch]\nscenarios = [\"straight-perturbed\", \"intersection-ood\"]\n\
         seeds = { first = 1, count = 3 }\npredictors = [\"cv\", \"ridge:ridge.json\"]\n\
         detectors = [\"mix\", \"sinmix\", \"robust\", \"zscore\"]\nhandover = [\"mix\", \"robust\"]\n\
         trials = 200\ncalibration_runs = 1\ncalibration_hours = 0.5\nvalidation_hours = 0.5\nmtfa_hours = 0.05\n",
    )
    .unwrap();
    let run = |name: &str, jobs: &str| {
        let out = d.join(name);
        let printed = ok(&[
            "batch",
            file.to_str().unwrap(),
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(printed.starts_with("24 runs: 24 finished now"), "{printed}");
        out
    };
    let first = run("first", "2");
    let second = run("second", "2");
    let one_job = run("one-job", "1");
    assert_eq!(
        tree(&first).len(),
        24 * 2 + 6 + 4,
        "result.json and stream.csv per run, summary.csv, summary.md, runs.csv, batch.json \
         and the outcomes figure (PNG and SVG), and a calibration per scenario and predictor"
    );
    assert_same_trees(&first, &second, "two runs with --jobs 2");
    assert_same_trees(&first, &one_job, "--jobs 2 against --jobs 1");
}
