//! Shards of a batch: disjoint parts run by separate processes into one folder,
//! sharing each group's calibration, whose union (summarised by a final
//! `--resume`) is byte for byte the batch one process writes.

mod common;

use std::process::{Command, Output};

use common::{BIN, error_report, fresh_dir, ok, oodwatch, tree};

/// Six runs of one group (one scenario and predictor), with fast calibration.
fn batch_file(dir: &std::path::Path, extra: &str) -> std::path::PathBuf {
    let path = dir.join("batch.toml");
    std::fs::write(
        &path,
        format!(
            "[batch]\nscenarios = [\"straight-perturbed\"]\nseeds = [1, 2, 3]\n\
             handover = [\"mix\", \"single\"]\ndetectors = [\"mix\", \"single\"]\n\
             mtfa_frames = 300\ntrials = 100\ncalibration_runs = 1\n\
             calibration_hours = 0.5\nvalidation_hours = 0.5\n{extra}"
        ),
    )
    .unwrap();
    path
}

fn shard(file: &std::path::Path, out: &std::path::Path, shard: &str) -> Command {
    let mut c = Command::new(BIN);
    c.args(["batch", file.to_str().unwrap(), "--out"])
        .arg(out)
        .args(["--jobs", "1", "--shard", shard, "-q"])
        .env("OODWATCH_CACHE_DIR", "");
    c
}

#[test]
fn three_shards_at_once_then_resume_equal_one_process_byte_for_byte() {
    let d = fresh_dir("batch_shards", "equal");
    let file = batch_file(&d, "");
    let whole = d.join("whole");
    ok(&oodwatch(&[
        "batch",
        file.to_str().unwrap(),
        "--out",
        whole.to_str().unwrap(),
        "-q",
    ]));
    let sharded = d.join("sharded");
    let children: Vec<_> = (1..=3)
        .map(|k| shard(&file, &sharded, &format!("{k}/3")).output())
        .collect();
    for (k, child) in children.into_iter().enumerate() {
        let out = ok(&child.unwrap());
        assert!(
            out.starts_with(&format!(
                "shard {}/3: 2 of 6 runs: 2 finished now, 0 already done, 0 failed",
                k + 1
            )),
            "{out}"
        );
    }
    assert!(
        !sharded.join("summary.csv").exists(),
        "shards leave the summary to the final step"
    );
    let last = ok(&oodwatch(&[
        "batch",
        file.to_str().unwrap(),
        "--out",
        sharded.to_str().unwrap(),
        "--resume",
        "-q",
    ]));
    assert!(
        last.starts_with("6 runs: 0 finished now, 6 already done, 0 failed"),
        "{last}"
    );
    let (a, b) = (tree(&whole), tree(&sharded));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    for (path, bytes) in &a {
        assert!(b[path] == *bytes, "{} differs", path.display());
    }
    assert!(
        a.keys()
            .any(|p| p.ends_with("calibrations/straight-perturbed/cv.json"))
    );
}

/// Runs a shard with `vars` in its environment.
fn with_env(
    file: &std::path::Path,
    out: &std::path::Path,
    spec: &str,
    vars: &[(&str, &str)],
) -> Output {
    let mut c = shard(file, out, spec);
    for (k, v) in vars {
        c.env(k, v);
    }
    c.output().unwrap()
}

#[test]
fn slurm_and_kubernetes_indices_come_from_their_variables() {
    let d = fresh_dir("batch_shards", "engines");
    let file = batch_file(&d, "");
    let out = d.join("out");
    let slurm = with_env(
        &file,
        &out,
        "slurm",
        &[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    assert!(ok(&slurm).starts_with("shard 1/3: 2 of 6 runs: 2 finished now"));
    let k8s = with_env(&file, &out, "k8s/3", &[("JOB_COMPLETION_INDEX", "1")]);
    assert!(ok(&k8s).starts_with("shard 2/3: 2 of 6 runs: 2 finished now"));
    let counted = with_env(
        &file,
        &out,
        "k8s",
        &[("JOB_COMPLETION_INDEX", "2"), ("OODWATCH_SHARD_COUNT", "3")],
    );
    assert!(ok(&counted).starts_with("shard 3/3: 2 of 6 runs: 2 finished now"));
    let again = with_env(&file, &out, "k8s/3", &[("JOB_COMPLETION_INDEX", "1")]);
    assert!(
        ok(&again).starts_with("shard 2/3: 2 of 6 runs: 0 finished now, 2 already done"),
        "a shard run twice repeats nothing"
    );

    let missing = with_env(&file, &out, "slurm", &[("SLURM_ARRAY_TASK_ID", "1")]);
    let e = error_report(&missing);
    assert!(e.contains("SLURM_ARRAY_TASK_MIN"), "{e}");
    let outside = with_env(&file, &out, "k8s/3", &[("JOB_COMPLETION_INDEX", "3")]);
    let e = error_report(&outside);
    assert!(e.contains("JOB_COMPLETION_INDEX=3 with 3 shards"), "{e}");
    for (bad, says) in [("3/2", "1 <= K <= N"), ("two", "expected K/N")] {
        let o = shard(&file, &out, bad).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let e = error_report(&o);
        assert!(e.contains(says), "{bad}: {e}");
    }
}

#[test]
fn a_shard_refuses_a_folder_of_other_settings_naming_them() {
    let d = fresh_dir("batch_shards", "identity");
    let out = d.join("out");
    ok(&shard(&batch_file(&d, ""), &out, "1/3").output().unwrap());
    let other = batch_file(&d, "takeover_s = 4.0\n");
    let o = shard(&other, &out, "2/3").output().unwrap();
    let e = error_report(&o);
    assert!(e.contains("takeover_s"), "{e}");
}

#[test]
fn a_lock_left_by_a_dead_process_is_taken_over() {
    let d = fresh_dir("batch_shards", "stale");
    let file = batch_file(&d, "");
    let out = d.join("out");
    let group = out.join("calibrations/straight-perturbed");
    std::fs::create_dir_all(&group).unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_owned())
        .unwrap_or_else(|_| "localhost".to_owned());
    // Process ids stay below 2^22 on Linux: this one runs nowhere.
    std::fs::write(group.join("cv.json.lock"), format!("{host} 4294967\n")).unwrap();
    let o = shard(&file, &out, "1/2").output().unwrap();
    assert!(ok(&o).starts_with("shard 1/2: 3 of 6 runs: 3 finished now"));
    assert!(group.join("cv.json").is_file());
    assert!(!group.join("cv.json.lock").exists());
}
