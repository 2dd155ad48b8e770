//! End-to-end tests of `train`, `run`, `batch` and `demo`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{BIN, FAST, error_report, ok, oodwatch};

fn dir(name: &str) -> std::path::PathBuf {
    common::fresh_dir("cli_testbed", name)
}

#[test]
fn train_then_run_with_the_learned_model_writes_every_output() {
    let d = dir("train-run");
    let model = d.join("ridge.json");
    let out = ok(&oodwatch(&[
        "train",
        "--predictor",
        "ridge",
        "--runs",
        "1",
        "--out",
        model.to_str().unwrap(),
    ]));
    assert!(out.contains("validation") && model.is_file(), "{out}");
    let run = d.join("run");
    let mut args = vec![
        "run",
        "straight-perturbed",
        "--predictor",
        "ridge",
        "--model",
        model.to_str().unwrap(),
    ];
    args.extend([
        "--out",
        run.to_str().unwrap(),
        "--detectors",
        "mix,robust,chisquare",
        "--metric",
        "fde",
        "--fusion",
        "max",
    ]);
    args.extend(FAST);
    let out = ok(&oodwatch(&args));
    assert!(out.contains("robust") && out.contains("never"), "{out}");
    for f in [
        "trajectories.csv",
        "stream.csv",
        "result.json",
        "summary.json",
    ] {
        assert!(run.join(f).is_file(), "{f}");
    }
    for f in ["trajectories", "stream", "histograms"] {
        for ext in ["png", "svg"] {
            let p = run.join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{}",
                p.display()
            );
        }
    }
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("result.json")).unwrap()).unwrap();
    assert_eq!(results["schema_version"], 10);
    assert_eq!(results["settings"]["metric"], "fde");
    assert_eq!(results["settings"]["fusion"], "max");
    assert_eq!(results["metric"], "fde");
    assert_eq!(results["predictor"], "ridge");
    assert_eq!(results["outcomes"].as_array().unwrap().len(), 3);
    assert_eq!(results["detectors"].as_array().unwrap().len(), 3);
    let header = std::fs::read_to_string(run.join("stream.csv")).unwrap();
    assert!(header.starts_with("frame,time_s,agent_id,made_frame,ade_m,fde_m,rmse_m,lateral_m,mix_statistic,robust_statistic,chisquare_statistic\n"));
}

#[test]
fn run_refuses_bad_stacks_with_one_line() {
    let d = dir("bad");
    let out = d.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["run", "straight-id", "--out", out, "--predictor", "ridge"],
            "needs --model",
        ),
        (
            vec!["run", "straight-id", "--out", out, "--predictor", "lstm"],
            "invalid value 'lstm' for '--predictor",
        ),
        (
            vec![
                "run",
                "straight-id",
                "--out",
                out,
                "--detectors",
                "mix",
                "--handover",
                "sinmix",
            ],
            "not among --detectors",
        ),
        (
            vec!["run", "straight-id", "--out", out, "--metric", "mse"],
            "invalid value 'mse' for '--metric",
        ),
        (
            vec!["run", "straight-id", "--out", out, "--fusion", "mean"],
            "invalid value 'mean' for '--fusion",
        ),
        (
            vec!["run", "straight-id", "--out", out, "--score-frames", "0"],
            "score_frames (--score-frames): must be at least 1",
        ),
        (
            vec!["run", "straight-id", "--out", out, "--score-frames", "7"],
            "at most 6 can be scored, got 7",
        ),
        (
            vec![
                "run",
                "straight-id",
                "--out",
                out,
                "--predictor",
                "ridge",
                "--model",
                "/nonexistent.json",
            ],
            "cannot read",
        ),
        (
            vec![
                "train",
                "--scenario",
                "intersection-ood",
                "--predictor",
                "ridge",
                "--out",
                out,
            ],
            "in-distribution",
        ),
    ] {
        let o = oodwatch(&args);
        assert!(!o.status.success(), "{args:?}");
        let first = error_report(&o);
        assert!(first.contains(needle), "{args:?}: {first}");
    }
}

fn batch_file(d: &Path) -> PathBuf {
    let f = d.join("batch.toml");
    std::fs::write(
        &f,
        "[batch]\nscenarios = [\"straight-perturbed\", \"intersection-ood\"]\nseeds = { first = 1, count = 8 }\n\
         detectors = [\"mix\", \"sinmix\"]\nhandover = [\"mix\"]\ntrials = 200\ncalibration_runs = 1\ncalibration_hours = 0.5\nvalidation_hours = 0.5\nmtfa_hours = 0.05\n",
    )
    .unwrap();
    f
}

fn results(out: &Path) -> Vec<(PathBuf, String)> {
    let mut found = Vec::new();
    let mut stack = vec![out.join("runs")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n == "result.json") {
                found.push((
                    p.strip_prefix(out).unwrap().to_path_buf(),
                    std::fs::read_to_string(&p).unwrap(),
                ));
            }
        }
    }
    found.sort();
    found
}

#[test]
fn a_killed_batch_resumes_without_losing_or_repeating_runs_and_jobs_do_not_change_results() {
    let d = dir("batch");
    let file = batch_file(&d);
    // Reference: uninterrupted, two jobs.
    let reference = d.join("reference");
    let out = ok(&oodwatch(&[
        "batch",
        file.to_str().unwrap(),
        "--jobs",
        "2",
        "--out",
        reference.to_str().unwrap(),
    ]));
    assert!(out.contains("16 runs: 16 finished now"), "{out}");
    let want = results(&reference);
    assert_eq!(want.len(), 16);
    for f in ["summary.csv", "summary.md", "outcomes.png", "outcomes.svg"] {
        assert!(reference.join(f).is_file(), "{f} missing: {out}");
    }
    // The figure shows every closed-loop group.
    let svg = std::fs::read_to_string(reference.join("outcomes.svg")).unwrap();
    assert!(svg.contains("runs with a collision, per handover policy"));
    assert!(svg.contains("runs with a follower&apos;s time-to-collision below 1.5 s"));
    assert_eq!(
        std::fs::read_to_string(reference.join("summary.csv"))
            .unwrap()
            .lines()
            .count(),
        17
    );
    // The paired table: one row per closed-loop group, its counts those of the runs.
    let md = std::fs::read_to_string(reference.join("summary.md")).unwrap();
    let (_, paired) = md.split_once("Paired outcomes").expect("a paired table");
    let (paired, conflicts) = paired.split_once("Conflicts").expect("a conflict table");
    let (conflicts, rear) = conflicts
        .split_once("Paired rear-end conflicts")
        .expect("a paired rear-end table");
    let (rear, timing) = rear
        .split_once("Hazard timing")
        .expect("a hazard-timing table");
    let (timing, braking) = timing
        .split_once("Hard braking before and after the onset")
        .expect("a hard-braking table");
    fn group_rows(table: &str) -> Vec<&str> {
        table
            .lines()
            .filter(|l| {
                l.starts_with("| straight-perturbed") || l.starts_with("| intersection-ood")
            })
            .collect()
    }
    let rows: Vec<&str> = group_rows(paired);
    assert_eq!(rows.len(), 2, "{md}");
    for r in rows {
        assert!(r.contains("| 8 |") && r.contains(", p = "), "{r}");
    }
    // Conflicts: a post-encroachment time only where there is an intersection.
    let rows = group_rows(conflicts);
    assert_eq!(rows.len(), 2, "{md}");
    assert!(
        rows.iter()
            .any(|r| r.starts_with("| straight-perturbed") && r.ends_with("| – |")),
        "{md}"
    );
    assert!(
        rows.iter()
            .any(|r| r.starts_with("| intersection-ood") && !r.ends_with("| – |")),
        "{md}"
    );
    // Rear-end conflicts, paired as the collisions are.
    let rows = group_rows(rear);
    assert_eq!(rows.len(), 2, "{md}");
    for r in rows {
        assert!(r.contains("| 8 |") && r.contains(", p = "), "{r}");
    }
    // Hazard timing: the ego's entry into the box after the onset, at the
    // intersection only.
    let rows = group_rows(timing);
    assert_eq!(rows.len(), 2, "{md}");
    assert!(
        rows.iter()
            .any(|r| r.starts_with("| straight-perturbed") && r.ends_with("| 8 | 0 | – | – | – |")),
        "{md}"
    );
    assert!(
        rows.iter()
            .any(|r| r.starts_with("| intersection-ood") && !r.contains("| 8 | 0 |")),
        "{md}"
    );
    // Hard braking: four rates per group (before the onset, and after it under
    // each policy), each with its count and hours.
    let rows = group_rows(braking);
    assert_eq!(rows.len(), 2, "{md}");
    for r in rows {
        assert!(
            r.contains("| 8 |") && r.matches(" h) |").count() == 4,
            "{r}"
        );
    }

    // Killed after a few runs, one job.
    let killed = d.join("killed");
    let mut child = Command::new(BIN)
        .args([
            "batch",
            file.to_str().unwrap(),
            "--jobs",
            "1",
            "--out",
            killed.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while results(&killed).len() < 3 && start.elapsed() < Duration::from_secs(300) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = results(&killed);
    assert!(
        before.len() >= 3 && before.len() < 16,
        "killed after {} runs",
        before.len()
    );
    let mtimes: Vec<_> = before
        .iter()
        .map(|(p, _)| {
            std::fs::metadata(killed.join(p))
                .unwrap()
                .modified()
                .unwrap()
        })
        .collect();

    // Without --resume the folder is refused; with it, only the rest runs.
    let refused = oodwatch(&[
        "batch",
        file.to_str().unwrap(),
        "--out",
        killed.to_str().unwrap(),
    ]);
    assert!(!refused.status.success());
    let out = ok(&oodwatch(&[
        "batch",
        file.to_str().unwrap(),
        "--jobs",
        "1",
        "--resume",
        "--out",
        killed.to_str().unwrap(),
    ]));
    assert!(
        out.contains(&format!(
            "{} finished now, {} already done",
            16 - before.len(),
            before.len()
        )),
        "{out}"
    );
    for ((p, _), t) in before.iter().zip(&mtimes) {
        assert_eq!(
            std::fs::metadata(killed.join(p))
                .unwrap()
                .modified()
                .unwrap(),
            *t,
            "{} was run again",
            p.display()
        );
    }
    assert_eq!(
        results(&killed),
        want,
        "one job, killed and resumed, gives what two jobs gave"
    );
    assert_eq!(
        std::fs::read_to_string(killed.join("summary.csv")).unwrap(),
        std::fs::read_to_string(reference.join("summary.csv")).unwrap()
    );
}

#[test]
fn bad_batch_files_name_the_file_and_the_field() {
    let d = dir("batch-bad");
    for (text, needle) in [
        ("[batch]\nscenarios = []\nseeds = [1]\n", "batch.scenarios"),
        (
            "[batch]\nscenarios = [\"straight-id\"]\nseeds = [1, 1]\n",
            "batch.seeds",
        ),
        (
            "[batch]\nscenarios = [\"straight-id\"]\nseeds = [1]\nhandover = [\"cusum\"]\n",
            "batch.handover",
        ),
        (
            "[batch]\nscenarios = [\"straight-id\"]\nseeds = [1]\ncolour = 3\n",
            "unknown field",
        ),
        (
            "[batch]\nscenarios = [\"straight-id\"]\nseeds = [1]\nfusion = \"mean\"\n",
            "unknown variant `mean`, expected `max` or `sum`",
        ),
        (
            "[batch]\nscenarios = [\"nowhere\"]\nseeds = [1]\n",
            "nowhere",
        ),
        // A setting that does not fit a scenario, refused before anything runs.
        (
            "[batch]\nscenarios = [\"straight-id\"]\nseeds = [1]\nscore_frames = 9\n",
            "score_frames (--score-frames): scenario `straight-id` predicts 6 frames",
        ),
    ] {
        let f = d.join("b.toml");
        std::fs::write(&f, text).unwrap();
        let o = oodwatch(&[
            "batch",
            f.to_str().unwrap(),
            "--out",
            d.join("out").to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "{text}");
        let err = String::from_utf8_lossy(&o.stderr);
        // Errors found once the scenarios are read name the scenario, not the file.
        let names_the_file = !(needle == "nowhere" || needle.starts_with("score_frames"));
        assert!(
            err.contains(needle) && (err.contains("b.toml") || !names_the_file),
            "{text}: {err}"
        );
        assert!(!d.join("out").join("runs").exists(), "{text}: nothing ran");
    }
}

#[test]
fn demo_trains_runs_three_situations_and_prints_its_table() {
    let d = dir("demo");
    let out = ok(&oodwatch(&[
        "demo",
        "--out",
        d.to_str().unwrap(),
        "--calibration-hours",
        "0.5",
        "--validation-hours",
        "0.5",
    ]));
    for name in [
        "highway-to-intersection",
        "straight-deceptive",
        "straight-perturbed",
    ] {
        assert!(out.contains(name), "{out}");
        assert!(d.join(name).join("result.json").is_file());
        assert!(d.join(name).join("stream.png").is_file());
    }
    assert!(d.join("ridge.json").is_file());
    assert!(out.contains("with handover (mix)"), "{out}");
    assert!(out.contains("(one seed per scenario:"), "{out}");
    // One recording of the three runs, each under its scenario's name.
    let rrd = d.join("demo.rrd");
    assert!(out.contains("demo.rrd"), "{out}");
    let venv = std::env::var_os("OODWATCH_VENV").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv"),
        PathBuf::from,
    );
    let print = ok(&Command::new(venv.join("bin/rerun"))
        .args(["rrd", "print"])
        .arg(&rrd)
        .output()
        .expect("the rerun command of scripts/setup-python.sh runs"));
    for name in [
        "highway-to-intersection",
        "straight-deceptive",
        "straight-perturbed",
    ] {
        for entity in ["world/agents", "detectors/mix/threshold", "events"] {
            assert!(
                print.contains(&format!(" - /{name}/{entity} - ")),
                "{name}/{entity}"
            );
        }
    }
}

#[test]
fn perturb_reports_the_error_increase_per_metric() {
    let out = ok(&oodwatch(&["perturb", "--samples", "40"]));
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip(2)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(
        rows.iter().map(|r| r[0]).collect::<Vec<_>>(),
        ["ade", "fde", "rmse"],
        "{out}"
    );
    for r in &rows {
        let (clean, attacked): (f64, f64) = (r[1].parse().unwrap(), r[2].parse().unwrap());
        assert!(attacked > clean, "{out}");
    }
    let zero = ok(&oodwatch(&[
        "perturb",
        "--samples",
        "40",
        "--bound-m",
        "0",
        "--black-box",
    ]));
    assert!(
        zero.lines()
            .skip(2)
            .all(|l| l.trim_end().ends_with(" 0.0%")),
        "no bound, no damage:\n{zero}"
    );
}

#[test]
fn perturb_on_the_lateral_error_adds_its_row_and_moves_predictions_across() {
    let rows = |out: &str| -> Vec<(String, f64)> {
        out.lines()
            .skip(2)
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                (f[0].to_owned(), f[3].trim_end_matches('%').parse().unwrap())
            })
            .collect()
    };
    let out = ok(&oodwatch(&[
        "perturb",
        "--samples",
        "40",
        "--metric",
        "lateral",
    ]));
    let lateral = rows(&out);
    assert_eq!(
        lateral.iter().map(|r| r.0.as_str()).collect::<Vec<_>>(),
        ["ade", "fde", "rmse", "lateral"],
        "{out}"
    );
    // Attacked across the path, the lateral error rises by more than the ADE does
    // under the attack on the ADE.
    let ade = rows(&ok(&oodwatch(&["perturb", "--samples", "40"])));
    assert!(lateral[3].1 > ade[0].1, "{out}");
}
