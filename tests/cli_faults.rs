//! Faults during `oodwatch batch`: SIGKILL at random moments, a missing or corrupt
//! model file, an unwritable output folder, a full disk. Each ends with one clear
//! error line and every finished result kept intact.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{BIN, oodwatch, stderr, tree};

fn dir(name: &str) -> std::path::PathBuf {
    common::fresh_dir("cli_faults", name)
}

/// A batch of one calibration group and `seeds` short runs.
fn batch_file(d: &Path, seeds: u64, predictors: &str) -> PathBuf {
    let f = d.join(format!("batch-{seeds}.toml"));
    std::fs::write(
        &f,
        format!(
            "[batch]\nscenarios = [\"intersection-ood\"]\nseeds = {{ first = 1, count = {seeds} }}\n\
             predictors = [{predictors}]\ndetectors = [\"mix\", \"sinmix\"]\nhandover = [\"mix\"]\n\
             trials = 200\ncalibration_runs = 1\ncalibration_hours = 0.5\nvalidation_hours = 0.5\nmtfa_hours = 0.05\n"
        ),
    )
    .unwrap();
    f
}

fn results(out: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    tree(out)
        .into_iter()
        .filter(|(p, _)| p.ends_with("result.json"))
        .collect()
}

fn batch(file: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "batch",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    oodwatch(&args)
}

/// A small seeded generator (SplitMix64): the kill moments are random but the same
/// on every run of the test.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

#[test]
fn twenty_sigkills_at_random_moments_then_a_resume_give_exactly_the_full_set_of_results() {
    const SEEDS: u64 = 60;
    let d = dir("sigkill");
    let file = batch_file(&d, SEEDS, "\"cv\"");
    let reference = d.join("reference");
    let o = batch(&file, &reference, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let want = tree(&reference);
    assert_eq!(results(&reference).len(), SEEDS as usize);

    let killed = d.join("killed");
    let mut rng = SplitMix(20_241_212);
    let mut mid_batch = 0;
    for kill in 0..20 {
        let jobs = if rng.below(2) == 0 { "1" } else { "2" };
        let before = results(&killed).len();
        let mut child = Command::new(BIN)
            .args(["batch", file.to_str().unwrap(), "--jobs", jobs, "--resume"])
            .args(["--out", killed.to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // A quarter of the kills come after a random delay of up to 0.1 s (start-up,
        // calibration); the others just after the batch has written one or two more
        // results, to land amid the writing of the next ones.
        if rng.below(4) == 0 {
            std::thread::sleep(Duration::from_micros(rng.below(100_000)));
        } else {
            let target = (before + 1 + rng.below(2) as usize).min(SEEDS as usize);
            let start = Instant::now();
            while results(&killed).len() < target
                && start.elapsed() < Duration::from_secs(60)
                && child.try_wait().unwrap().is_none()
            {
                std::thread::sleep(Duration::from_millis(1));
            }
            std::thread::sleep(Duration::from_micros(rng.below(5_000)));
        }
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        // Whatever was finished is complete and exactly what the reference holds.
        let now = results(&killed);
        for (p, bytes) in &now {
            assert_eq!(
                Some(bytes),
                want.get(p),
                "kill {kill}: {} is corrupt",
                p.display()
            );
        }
        eprintln!(
            "kill {kill} (jobs {jobs}): {} of {SEEDS} results",
            now.len()
        );
        if (1..SEEDS as usize).contains(&now.len()) {
            mid_batch += 1;
        }
    }
    assert!(
        mid_batch >= 5,
        "only {mid_batch} kills landed between the first and the last run"
    );

    let o = batch(&file, &killed, &["--jobs", "2", "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = tree(&killed);
    let leftovers: Vec<_> = got.keys().filter(|p| !want.contains_key(*p)).collect();
    assert!(leftovers.is_empty(), "files left behind: {leftovers:?}");
    assert_eq!(got.len(), want.len());
    for (p, bytes) in &want {
        assert_eq!(got.get(p), Some(bytes), "{} differs", p.display());
    }
}

#[test]
fn missing_and_corrupt_model_files_are_one_error_line_naming_the_file() {
    let d = dir("model");
    let corrupt = d.join("corrupt.json");
    std::fs::write(
        &corrupt,
        "{ \"format\": \"oodwatch-predictor\", \"version\": 1, ",
    )
    .unwrap();
    let garbage = d.join("garbage.json");
    std::fs::write(&garbage, [0xff, 0xfe, 0x00, 0x13]).unwrap();
    let future = d.join("future.json");
    std::fs::write(
        &future,
        "{\"format\":\"oodwatch-predictor\",\"version\":99}",
    )
    .unwrap();
    let missing = d.join("missing.json");
    for (model, says) in [
        (&missing, "cannot read"),
        (&corrupt, "not JSON"),
        (&garbage, ""),
        (&future, "version 99 is not supported"),
    ] {
        let o = oodwatch(&[
            "run",
            "intersection-ood",
            "--predictor",
            "ridge",
            "--model",
            model.to_str().unwrap(),
            "--out",
            d.join("out").to_str().unwrap(),
            "--no-plots",
        ]);
        assert!(!o.status.success());
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with("error: "), "{err}");
        assert!(
            err.contains(model.to_str().unwrap()) && err.contains(says),
            "{err}"
        );
    }
}

#[test]
fn a_batch_with_a_missing_model_keeps_the_runs_of_the_other_predictors() {
    let d = dir("batch-model");
    let file = batch_file(&d, 2, "\"cv\", \"ridge:missing.json\"");
    let out = d.join("out");
    let o = batch(&file, &out, &["--jobs", "2"]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.lines()
            .last()
            .unwrap()
            .starts_with("error: 2 of 4 runs failed"),
        "{err}"
    );
    assert_eq!(err.matches("missing.json: cannot read").count(), 2, "{err}");
    let kept = results(&out);
    assert_eq!(kept.len(), 2, "{:?}", kept.keys());
    assert!(
        kept.keys()
            .all(|p| p.starts_with("runs/intersection-ood/cv"))
    );
    assert!(out.join("summary.csv").is_file());
}

#[test]
fn an_unwritable_output_folder_is_one_error_line() {
    let d = dir("unwritable");
    let file = batch_file(&d, 1, "\"cv\"");
    // A folder under a regular file cannot be created, whoever runs the test.
    let blocker = d.join("a-file");
    std::fs::write(&blocker, "").unwrap();
    let out = blocker.join("out");
    for o in [
        batch(&file, &out, &[]),
        oodwatch(&[
            "run",
            "intersection-ood",
            "--no-plots",
            "--out",
            out.to_str().unwrap(),
        ]),
    ] {
        assert!(!o.status.success());
        let err = stderr(&o);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!("error: creating {}", out.display())),
            "{err}"
        );
    }
}

/// Runs a batch with a file-size limit (RLIMIT_FSIZE, through the shell's
/// `ulimit -f`, in 512-byte blocks) and SIGXFSZ ignored: every write past the limit
/// fails with "File too large", as on a full disk.
fn batch_with_file_limit(file: &Path, out: &Path, blocks: u32) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!(
            "trap '' XFSZ; ulimit -f {blocks}; exec \"$0\" \"$@\""
        ))
        .arg(BIN)
        .args(["batch", file.to_str().unwrap(), "--jobs", "2", "--resume"])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap()
}

#[test]
fn a_full_disk_fails_the_runs_it_cannot_write_and_keeps_the_finished_ones() {
    let d = dir("full");
    let small = batch_file(&d, 2, "\"cv\"");
    let full = batch_file(&d, 5, "\"cv\"");
    let reference = d.join("reference");
    let o = batch(&full, &reference, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));

    // Two runs finish; the other three cannot write their 20 kB stream files.
    let out = d.join("out");
    let o = batch(&small, &out, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let finished = results(&out);
    assert_eq!(finished.len(), 2);
    let o = batch_with_file_limit(&full, &out, 8);
    assert!(!o.status.success());
    let err = stderr(&o);
    // The three runs, and the batch figure written after the summary's tables.
    assert_eq!(
        err.lines()
            .filter(|l| l.starts_with("failed runs/") && l.contains("File too large"))
            .count(),
        3,
        "{err}"
    );
    assert!(
        err.lines()
            .last()
            .unwrap()
            .starts_with("error: 3 of 5 runs failed"),
        "{err}"
    );
    assert_eq!(results(&out), finished, "finished results changed");
    assert!(
        tree(&out)
            .keys()
            .all(|p| p.extension().is_none_or(|e| e != "partial")),
        "a partial file was left behind"
    );

    // Once there is room again, --resume completes the batch as if nothing happened.
    let o = batch(&full, &out, &["--jobs", "2", "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(tree(&out), tree(&reference));
}

/// A scenario whose deviation targets an agent that has left the road by then: the
/// backend refuses the deviation 40 s into the run.
fn vanishing_target(d: &Path) -> PathBuf {
    let text = std::process::Command::new(BIN)
        .args(["scenarios", "show", "straight-deceptive"])
        .output()
        .unwrap()
        .stdout;
    let text = String::from_utf8(text)
        .unwrap()
        .replace(
            "name = \"straight-deceptive\"",
            "name = \"vanishing-target\"",
        )
        .replace("length_m = 3000.0", "length_m = 1500.0")
        .replace(
            "position_m = 225.0\nspeed_mps = 24.0\ndesired_speed_mps = 24.0",
            "position_m = 1300.0\nspeed_mps = 30.0\ndesired_speed_mps = 30.0",
        );
    assert!(text.contains("position_m = 1300.0"), "{text}");
    let f = d.join("vanishing-target.toml");
    std::fs::write(&f, text).unwrap();
    f
}

#[test]
fn a_backend_error_mid_run_fails_that_scenario_and_keeps_the_others() {
    let d = dir("mid-run");
    vanishing_target(&d);
    for backend in ["native", "sumo"] {
        let file = d.join(format!("{backend}.toml"));
        std::fs::write(
            &file,
            format!(
                "[batch]\nscenarios = [\"vanishing-target.toml\", \"intersection-ood\"]\n\
                 seeds = {{ first = 1, count = 2 }}\nbackend = \"{backend}\"\ndetectors = [\"mix\"]\n\
                 handover = [\"mix\"]\ntrials = 200\ncalibration_runs = 1\ncalibration_hours = 0.5\nvalidation_hours = 0.5\nmtfa_hours = 0.05\n"
            ),
        )
        .unwrap();
        let out = d.join(backend);
        let o = batch(&file, &out, &["--jobs", "2"]);
        assert!(!o.status.success());
        let err = stderr(&o);
        assert_eq!(
            err.matches("vanishing-target`: agent 1 is not in the world")
                .count(),
            2,
            "{backend}: {err}"
        );
        assert!(
            err.lines()
                .last()
                .unwrap()
                .starts_with("error: 2 of 4 runs failed"),
            "{backend}: {err}"
        );
        let kept = results(&out);
        assert_eq!(kept.len(), 2, "{backend}: {:?}", kept.keys());
        assert!(kept.keys().all(|p| p.starts_with("runs/intersection-ood")));
    }
}
