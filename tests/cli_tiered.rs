//! `oodwatch run --warning-mtfa-hours`: tiered alarms end to end — a warning
//! threshold calibrated at system level beside the handover's, the tiered policy
//! run beside the plain one, both in the printed tables and in `result.json`;
//! a warning no more frequent than the handover is refused.

mod common;
use common::{FAST, error_report, fresh_dir, ok, oodwatch, stderr};

/// FAST targets an MTFA of 300 frames of 0.5 s (150 s); the warning one of 36 s.
const WARNING_MTFA_HOURS: &str = "0.01";

#[test]
fn a_run_with_a_warning_calibrates_it_and_runs_the_tiered_policy_beside_the_plain_one() {
    let out = fresh_dir("cli_tiered", "run");
    let mut args = vec![
        "run",
        "intersection-ood",
        "--seed",
        "3",
        "--no-plots",
        "--out",
    ];
    args.push(out.to_str().unwrap());
    args.extend(FAST);
    args.extend(["--warning-mtfa-hours", WARNING_MTFA_HOURS]);
    let o = oodwatch(&args);
    let printed = ok(&o);
    assert!(
        stderr(&o).contains(
            "running intersection-ood: comparison with tiered alarms (cautious from the warning)"
        ),
        "{}",
        stderr(&o)
    );
    let warning = printed
        .lines()
        .find(|l| l.starts_with("warning (mix): "))
        .unwrap_or_else(|| panic!("no warning line:\n{printed}"));
    assert!(warning.contains("held-out false warnings/h"), "{warning}");
    let header = printed
        .lines()
        .find(|l| l.starts_with("handover "))
        .unwrap();
    assert!(
        header.ends_with("warned_at cautious_s distance_m"),
        "{header}"
    );
    let policies: Vec<&str> = printed
        .lines()
        .skip_while(|l| !l.starts_with("handover "))
        .skip(1)
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    assert_eq!(policies, ["monitor", "never", "oracle", "tiered"]);

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(json["schema_version"], 10);
    assert_eq!(json["settings"]["warning_mtfa_hours"], 0.01);
    let mix = json["calibration"]["detectors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["detector"] == "mix")
        .unwrap();
    let (alarm, warn) = (
        mix["threshold"].as_f64().unwrap(),
        mix["system"]["warning"]["threshold"].as_f64().unwrap(),
    );
    assert!(warn <= alarm, "warning {warn} above the alarm {alarm}");
    // Calibrated to at most 100 first warnings per hour of listening.
    let rate = mix["system"]["warning"]["calibration"]["per_hour"]
        .as_f64()
        .unwrap();
    assert!(rate <= 100.0, "{rate}");
    let outcomes = json["outcomes"].as_array().unwrap();
    let tiered = &outcomes[3];
    assert_eq!(tiered["handover"], "tiered");
    // A warning stands until the run ends or hands over: cautious from it until
    // the human drives (or the end).
    // (At 100 false warnings an hour the intersection warns in every run.)
    let w = tiered["warning_s"]
        .as_f64()
        .unwrap_or_else(|| panic!("no warning: {tiered}"));
    let until = tiered["human_from_s"]
        .as_f64()
        .unwrap_or(tiered["duration_s"].as_f64().unwrap());
    let cautious = tiered["cautious_s"].as_f64().unwrap();
    assert!(
        cautious > 0.0 && (cautious - (until - w)).abs() < 0.5,
        "{tiered}"
    );
    assert_eq!(
        outcomes[0]["cautious_s"], 0.0,
        "the plain monitor is never cautious"
    );
}

#[test]
fn a_warning_no_more_frequent_than_the_handover_is_refused_by_name() {
    let out = fresh_dir("cli_tiered", "refused");
    let mut args = vec!["run", "intersection-ood", "--out"];
    args.push(out.to_str().unwrap());
    args.extend(FAST);
    // 150 s is the handover's MTFA; a warning every 180 s would come less often.
    args.extend(["--warning-mtfa-hours", "0.05"]);
    let first = error_report(&oodwatch(&args));
    assert!(
        first.contains("--warning-mtfa-hours")
            && first.contains("shorter than the handover's 0.0417 h"),
        "{first}"
    );
    // In hours, refused before anything runs.
    let first = error_report(&oodwatch(&[
        "run",
        "intersection-ood",
        "--out",
        out.to_str().unwrap(),
        "--mtfa-hours",
        "0.5",
        "--warning-mtfa-hours",
        "0.5",
    ]));
    assert!(
        first.contains("warning_mtfa_hours (--warning-mtfa-hours)"),
        "{first}"
    );
}

#[test]
fn a_batch_with_a_warning_summarises_the_tiered_runs_beside_the_plain_ones() {
    let d = fresh_dir("cli_tiered", "batch");
    let file = d.join("batch.toml");
    std::fs::write(
        &file,
        format!(
            "[batch]\nscenarios = [\"intersection-ood\"]\nseeds = [1, 2, 3]\n\
             handover = [\"mix\"]\ndetectors = [\"mix\", \"single\"]\nmtfa_frames = 300\n\
             trials = 100\ncalibration_runs = 1\ncalibration_hours = 0.5\n\
             validation_hours = 0.5\nwarning_mtfa_hours = {WARNING_MTFA_HOURS}\n"
        ),
    )
    .unwrap();
    let out = d.join("out");
    ok(&oodwatch(&[
        "batch",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]));
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    let table = summary
        .split("\nTiered alarms")
        .nth(1)
        .unwrap_or_else(|| panic!("no tiered table:\n{summary}"));
    let row = table
        .lines()
        .find(|l| l.starts_with("| intersection-ood | cv | mix | 3 |"))
        .unwrap_or_else(|| panic!("no row of the group:\n{table}"));
    assert_eq!(row.matches('|').count(), 15, "{row}");
    // summary.csv and runs.csv carry the tiered runs, one per seed.
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = header
        .iter()
        .position(|&h| h == "collisions_tiered")
        .unwrap();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        assert!(cells[column].parse::<u64>().is_ok(), "{line}");
    }
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let header: Vec<&str> = runs.lines().next().unwrap().split(',').collect();
    let distance = header
        .iter()
        .position(|&h| h == "tiered_distance_m")
        .unwrap();
    for line in runs.lines().skip(1) {
        let d: f64 = line.split(',').nth(distance).unwrap().parse().unwrap();
        assert!(d > 0.0, "{line}");
    }
}
