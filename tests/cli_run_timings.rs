//! `oodwatch run --timings`: one `timings:` line on stderr whose frame count is the
//! three closed loops' monitor frames, and nothing of it without the flag.

use std::collections::BTreeMap;
use std::process::{Command, Output};

mod common;
use common::{BIN, fresh_dir};

fn run(name: &str, extra: &[&str]) -> Output {
    let out = fresh_dir("cli_run_timings", name);
    let o = Command::new(BIN)
        .args(["run", "intersection-ood", "--no-plots", "--out"])
        .arg(&out)
        .args([
            "--mtfa-frames",
            "300",
            "--trials",
            "200",
            "--calibration-runs",
            "1",
            "--calibration-hours",
            "0.5",
            "--validation-hours",
            "0.5",
        ])
        .args(extra)
        .output()
        .expect("the binary runs");
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

#[test]
fn timings_report_the_three_closed_loops_frames() {
    let o = run("with", &["--timings"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    // "intersection-ood (native backend, …): 121 frames -> DIR"
    let frames: usize = stdout
        .lines()
        .next()
        .and_then(|l| l.split("): ").nth(1))
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("a frame count on the first line");
    let stderr = String::from_utf8_lossy(&o.stderr);
    let line = stderr
        .lines()
        .find(|l| l.starts_with("timings: "))
        .expect("a timings line");
    let fields: BTreeMap<&str, f64> = line["timings: ".len()..]
        .split(' ')
        .map(|kv| {
            let (k, v) = kv.split_once('=').expect("key=value");
            (k, v.parse().expect("a number"))
        })
        .collect();
    let keys: Vec<&str> = fields.keys().copied().collect();
    assert_eq!(
        keys,
        ["loop_fps", "loop_frames", "loops_s", "prepare_s", "total_s"]
    );
    assert_eq!(fields["loop_frames"], (3 * frames) as f64);
    assert!(fields["prepare_s"] > 0.0 && fields["loop_fps"] > 0.0);
    // Each printed to the millisecond.
    assert!(fields["total_s"] + 0.002 >= fields["prepare_s"] + fields["loops_s"]);
}

#[test]
fn without_the_flag_there_is_no_timings_line() {
    let o = run("without", &[]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("timings:"));
}
