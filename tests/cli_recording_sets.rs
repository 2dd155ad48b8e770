//! Recording sets on the command line: `train`, `perturb` and `batch` on the
//! parts of a seeded split of many files, on fixtures written here and on the real
//! ApolloScape training set when this checkout has it.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use common::{apolloscape_fixture, fresh_dir, ok, oodwatch, realdata};

/// A replay scenario of the `part` of a split of the files `pattern` matches.
fn set_scenario(dir: &Path, part: &str, pattern: &str, extra: &str) -> PathBuf {
    let path = dir.join(format!("{part}.toml"));
    std::fs::write(
        &path,
        format!(
            r#"[scenario]
name = "set-{part}"
description = "The {part} part of a recording set"
seed = 1

[sampling]
preset = "apolloscape"

[replay]
files = ["{pattern}"]
format = "apolloscape"
ego = "longest"
split = {{ part = "{part}", validation = 0.2, test = 0.2, seed = 5 }}
{extra}

[monitor]
radius_m = 1000.0
"#
        ),
    )
    .unwrap();
    path
}

/// The `recording` column of a batch's `runs.csv`, one entry per run.
fn recordings_run(out: &Path) -> Vec<String> {
    let mut reader = csv::Reader::from_path(out.join("runs.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (recording, is_handover) = (col("recording"), col("is_handover_detector"));
    reader
        .records()
        .map(|r| r.unwrap())
        .filter(|r| &r[is_handover] == "true")
        .map(|r| r[recording].to_owned())
        .collect()
}

/// Trains ridge on the train part, perturbs the test part, and runs a batch of
/// the test part calibrated on the validation part; returns the file each run of
/// the batch replayed.
fn train_perturb_batch(dir: &Path, train: &Path, validation: &Path, test: &Path) -> Vec<String> {
    let model = dir.join("ridge.json");
    let trained = ok(&oodwatch(&[
        "train",
        "--scenario",
        train.to_str().unwrap(),
        "--predictor",
        "ridge",
        "--out",
        model.to_str().unwrap(),
    ]));
    assert!(trained.contains("recording(s) of `set-train`"), "{trained}");
    let model_arg = format!("ridge:{}", model.display());
    let perturbed = ok(&oodwatch(&[
        "perturb",
        "--scenario",
        test.to_str().unwrap(),
        "--predictor",
        &model_arg,
        "--samples",
        "50",
    ]));
    assert!(perturbed.contains("windows of `set-test`"), "{perturbed}");
    let batch = dir.join("batch.toml");
    std::fs::write(
        &batch,
        format!(
            "[batch]\nscenarios = [\"{}\"]\nseeds = {{ first = 1, count = 1000 }}\n\
             id_scenario = \"{}\"\nmtfa_frames = 300\ntrials = 200\n",
            test.display(),
            validation.display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let printed = ok(&oodwatch(&[
        "batch",
        batch.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(printed.contains("finished now"), "{printed}");
    assert!(
        !out.join("outcomes.png").exists(),
        "open loop: no paired outcomes to draw"
    );
    recordings_run(&out)
}

/// The files of a part, as `scenarios validate` counts them.
fn count_of(scenario: &Path) -> usize {
    let shown = ok(&oodwatch(&[
        "scenarios",
        "validate",
        scenario.to_str().unwrap(),
    ]));
    let after = shown.split("replay of ").nth(1).expect("a recording set");
    after.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn the_parts_of_a_split_train_perturb_and_batch_each_recording_once() {
    let dir = fresh_dir("cli_recording_sets", "fixture");
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    for k in 0..10_u32 {
        apolloscape_fixture(
            &data.join(format!("result_{k}_frame.txt")),
            4 + k % 3,
            40 + k,
        );
    }
    let pattern = data.join("result_*_frame.txt").display().to_string();
    let train = set_scenario(&dir, "train", &pattern, "");
    let validation = set_scenario(&dir, "validation", &pattern, "");
    let test = set_scenario(&dir, "test", &pattern, "");
    assert_eq!(
        (count_of(&train), count_of(&validation), count_of(&test)),
        (6, 2, 2)
    );
    let ran = train_perturb_batch(&dir, &train, &validation, &test);
    let distinct: BTreeSet<&String> = ran.iter().collect();
    assert_eq!(
        (ran.len(), distinct.len()),
        (2, 2),
        "a thousand seeds replay each of the two test recordings once: {ran:?}"
    );
}

#[test]
fn the_parts_of_the_apolloscape_training_set_train_perturb_and_batch() {
    let Some(real) = realdata() else { return };
    let dir = fresh_dir("cli_recording_sets", "apolloscape");
    let pattern = real
        .join("apolloscape/prediction_train/*.txt")
        .display()
        .to_string();
    // The longest-recorded vehicle of some files is there for a few seconds only.
    let short = "min_duration_s = 10.0";
    let train = set_scenario(&dir, "train", &pattern, short);
    let validation = set_scenario(&dir, "validation", &pattern, short);
    let test = set_scenario(&dir, "test", &pattern, short);
    let (n_train, n_validation, n_test) =
        (count_of(&train), count_of(&validation), count_of(&test));
    // 53 files: 11 test, 11 validation, 31 train, less the short ones.
    assert!(
        n_train >= 25 && n_validation >= 8 && n_test >= 8,
        "{n_train} {n_validation} {n_test}"
    );
    let ran = train_perturb_batch(&dir, &train, &validation, &test);
    let distinct: BTreeSet<&String> = ran.iter().collect();
    assert_eq!((ran.len(), distinct.len()), (n_test, n_test), "{ran:?}");
    assert!(
        ran.iter().all(|f| f.contains("prediction_train/result_")),
        "{ran:?}"
    );
}
