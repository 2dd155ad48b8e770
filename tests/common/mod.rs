//! Helpers shared by the end-to-end tests of the binary.
#![allow(dead_code)] // each test file uses its own subset

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_oodwatch");

/// Fast calibration settings of `run` and `batch`: a short calibration is enough to
/// exercise the pipeline.
pub const FAST: [&str; 12] = [
    "--mtfa-frames",
    "300",
    "--trials",
    "200",
    "--calibration-runs",
    "1",
    "--window",
    "20",
    "--calibration-hours",
    "0.5",
    "--validation-hours",
    "0.5",
];

/// Runs `oodwatch ARGS` to completion, without the cache of system-level
/// calibrations.
pub fn oodwatch(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .env("OODWATCH_CACHE_DIR", "")
        .output()
        .expect("the binary runs")
}

/// A fresh, empty folder `group/name` under cargo's test temporary folder.
pub fn fresh_dir(group: &str, name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The standard output of a run that must have succeeded.
pub fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Checks the error report of a failed command: one line `error: …` for a failed
/// command (exit 1); for a usage error (exit 2) the `error: …` line first, then
/// clap's values and tips, ending with the pointer to `--help`. Returns the first
/// line.
pub fn error_report(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let first = err.lines().next().unwrap_or_default().to_owned();
    assert!(first.starts_with("error: "), "{err}");
    match o.status.code() {
        Some(2) => assert!(
            err.trim_end()
                .ends_with("For more information, try '--help'."),
            "{err}"
        ),
        Some(1) => assert_eq!(err.trim_end().lines().count(), 1, "{err}"),
        other => panic!("exit status {other:?}: {err}"),
    }
    first
}

/// The standard error of a run.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file under `out`, by relative path, with its bytes.
pub fn tree(out: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut found = BTreeMap::new();
    let mut stack = vec![out.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if let Ok(bytes) = std::fs::read(&p) {
                // A file may be renamed away between the listing and the read
                // while a batch is still writing: it is simply not there yet.
                found.insert(p.strip_prefix(out).unwrap().to_path_buf(), bytes);
            }
        }
    }
    found
}

/// An ApolloScape-layout file: `vehicles` cars driving east at 8 m/s, 10 m apart
/// in two rows, each weaving gently, for `frames` frames at 2 fps.
pub fn apolloscape_fixture(path: &Path, vehicles: u32, frames: u32) {
    let mut text = String::new();
    for f in 0..frames {
        let t = f64::from(f) * 0.5;
        for v in 1..=vehicles {
            let x = 100.0 + 10.0 * f64::from(v) + 8.0 * t;
            let y = 50.0 + 3.5 * f64::from(v % 2) + 0.4 * (0.7 * t + f64::from(v)).sin();
            text.push_str(&format!("{f} {v} 1 {x:.3} {y:.3} 40.0 4.5 1.8 1.5 0.0\r\n"));
        }
    }
    std::fs::write(path, text).unwrap();
}

/// The folder of real recordings shared with the project (`../shared/realdata`),
/// if this checkout has it. Tests that need it print a notice and skip without it.
pub fn realdata() -> Option<PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/realdata");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!(
            "notice: {} is absent; the test of real recordings is skipped",
            d.display()
        );
        None
    }
}

/// The stacks of a reproduction's `report.json`, as `backend-predictor`.
pub fn stack_labels(report: &serde_json::Value) -> Vec<String> {
    report["stacks"]
        .as_array()
        .expect("a report has stacks")
        .iter()
        .map(|s| {
            format!(
                "{}-{}",
                s["backend"].as_str().unwrap(),
                s["predictor"].as_str().unwrap()
            )
        })
        .collect()
}
