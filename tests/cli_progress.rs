//! The progress of `run` on stderr without a terminal: one timed line per stage,
//! in order, and nothing with `--quiet`; stdout is the same either way.

use std::process::Output;

mod common;
use common::{FAST, fresh_dir, ok, oodwatch, stderr};

fn run(name: &str, quiet: bool) -> Output {
    let out = fresh_dir("cli_progress", name);
    let mut args = vec![];
    if quiet {
        args.push("--quiet");
    }
    args.extend(["run", "intersection-ood", "--no-plots", "--out"]);
    args.push(out.to_str().unwrap());
    args.extend(FAST);
    oodwatch(&args)
}

/// `[   3.2 s] what` → (3.2, what).
fn stage(line: &str) -> (f64, &str) {
    let rest = line
        .strip_prefix('[')
        .unwrap_or_else(|| panic!("not a stage line: {line:?}"));
    let (seconds, what) = rest
        .split_once(" s] ")
        .unwrap_or_else(|| panic!("not a stage line: {line:?}"));
    assert_eq!(seconds.len(), 6, "{line:?}");
    (seconds.trim().parse().unwrap(), what)
}

#[test]
fn run_shows_each_stage_as_a_timed_line_and_nothing_when_quiet() {
    let loud = run("loud", false);
    let printed = ok(&loud);
    let err = stderr(&loud);
    let stages: Vec<(f64, &str)> = err.lines().map(stage).collect();
    let expected = [
        "measuring plausible kinematics on intersection-ood",
        "collecting the error pools on intersection-ood (1 run)",
        "calibrating 6 detectors for intersection-ood",
        "calibrating the handover at system level on 0.5 h of intersection-ood driving",
        "running intersection-ood: the monitored closed loop",
        "running intersection-ood: comparison without handover",
        "running intersection-ood: comparison with the oracle's handover",
        "writing the outputs to ",
    ];
    assert_eq!(stages.len(), expected.len(), "{err}");
    for ((_, got), want) in stages.iter().zip(expected) {
        assert!(got.starts_with(want), "{got:?} is not {want:?}:\n{err}");
    }
    assert!(
        stages.windows(2).all(|w| w[0].0 <= w[1].0),
        "times go back:\n{err}"
    );

    let quiet = run("quiet", true);
    let printed_quietly = ok(&quiet);
    assert_eq!(stderr(&quiet), "");
    // The same results either way, up to the folder named on the first line.
    let body = |s: &str| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&printed), body(&printed_quietly));
}
