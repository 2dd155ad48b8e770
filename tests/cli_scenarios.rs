//! End-to-end tests of `oodwatch scenarios` and `oodwatch run`.

use std::path::PathBuf;
use std::process::{Command, Output};

fn oodwatch(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oodwatch"))
        .args(args)
        .output()
        .expect("run oodwatch")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oodwatch-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn list_prints_one_line_per_builtin() {
    let o = oodwatch(&["scenarios", "list"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for name in [
        "straight-id",
        "intersection-ood",
        "highway-to-intersection",
        "straight-deceptive",
        "straight-perturbed",
    ] {
        let line = out
            .lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("{name} missing"));
        assert!(line.len() > name.len() + 10, "no description: {line}");
    }
    assert_eq!(out.lines().count(), scenarios::BUILTINS.len());
}

#[test]
fn show_prints_toml_that_validates() {
    let o = oodwatch(&["scenarios", "show", "straight-deceptive"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let dir = temp_dir("show");
    let file = dir.join("copy.toml");
    std::fs::write(&file, stdout(&o)).unwrap();
    let v = oodwatch(&["scenarios", "validate", file.to_str().unwrap()]);
    assert!(v.status.success(), "{}", stderr(&v));
    let out = stdout(&v);
    assert_eq!(out.lines().count(), 1);
    assert!(out.starts_with("ok: straight-deceptive:"), "{out}");
}

#[test]
fn show_of_an_unknown_name_fails() {
    let o = oodwatch(&["scenarios", "show", "nowhere"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).starts_with("error: no built-in scenario named `nowhere`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn validate_reports_file_line_and_field() {
    let dir = temp_dir("invalid");
    let file = dir.join("bad.toml");
    let text = scenarios::builtin("straight-id")
        .unwrap()
        .toml
        .replace("lanes = 3", "lanes = 0");
    std::fs::write(&file, &text).unwrap();
    let o = oodwatch(&["scenarios", "validate", file.to_str().unwrap()]);
    assert!(!o.status.success());
    let line = text.lines().position(|l| l == "lanes = 0").unwrap() + 1;
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!("error: {}:{line}: road.lanes: ", file.display())),
        "{err}"
    );
}

#[test]
fn run_writes_trajectories_and_a_summary_that_agree() {
    let dir = temp_dir("run");
    let o = oodwatch(&[
        "run",
        "straight-perturbed",
        "--out",
        dir.to_str().unwrap(),
        "--mtfa-frames",
        "200",
        "--trials",
        "200",
        "--calibration-runs",
        "1",
        "--calibration-hours",
        "0.5",
        "--validation-hours",
        "0.5",
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.join("trajectories.csv")).unwrap();
    assert!(csv.starts_with("frame,time_s,agent_id,x_m,y_m,heading_rad,speed_mps,lane\n"));
    let traj = sim::trajectories::Trajectories::read_file(&dir.join("trajectories.csv")).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"], "straight-perturbed");
    assert_eq!(
        summary["frames"].as_u64().unwrap(),
        traj.frames.len() as u64
    );
    assert_eq!(
        traj.frames.len(),
        181,
        "90 s at 0.5 s frames, both ends included"
    );
    assert!((traj.frames[180].time_s - 90.0).abs() < 1e-9);
    assert_eq!(summary["ood_onset_s"], 40.0);
    assert_eq!(summary["deviations"][0]["executed_by"], "monitor");
    // The ego is in every frame.
    assert!(traj.frames.iter().all(|f| f.agent(0).is_some()));
}

#[test]
fn run_is_reproducible_and_the_seed_can_be_overridden() {
    let (a, b, c) = (temp_dir("rep-a"), temp_dir("rep-b"), temp_dir("rep-c"));
    for (dir, seed) in [(&a, None), (&b, None), (&c, Some("99"))] {
        let mut args = vec![
            "run",
            "intersection-ood",
            "--out",
            dir.to_str().unwrap(),
            "--mtfa-frames",
            "200",
            "--trials",
            "200",
            "--calibration-runs",
            "1",
            "--calibration-hours",
            "0.5",
            "--validation-hours",
            "0.5",
            "--no-plots",
        ];
        if let Some(s) = seed {
            args.extend(["--seed", s]);
        }
        let o = oodwatch(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let read = |d: &PathBuf| std::fs::read(d.join("trajectories.csv")).unwrap();
    assert_eq!(read(&a), read(&b));
    assert_ne!(read(&a), read(&c));
}

#[test]
fn run_of_an_invalid_file_fails_with_one_line() {
    let dir = temp_dir("run-bad");
    let file = dir.join("bad.toml");
    std::fs::write(&file, "[scenario]\nname = 3\n").unwrap();
    let o = oodwatch(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!(
            "error: {}:2: scenario.name: invalid type",
            file.display()
        )),
        "{err}"
    );
}
