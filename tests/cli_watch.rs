//! End-to-end tests of `oodwatch watch`: alarms on a stream read as it arrives,
//! from a file or stdin, as text or JSON lines, and its errors.

mod common;

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};

use common::{error_report, fresh_dir, ok, oodwatch};

const MODELS: [&str; 6] = [
    "--pre",
    "normal:0.5,0.2",
    "--post",
    "normal:2,0.5",
    "--detector",
    "single",
];

fn args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["watch"];
    v.extend(MODELS);
    v.extend(extra);
    v
}

#[test]
fn alarms_come_as_json_lines_with_their_sample_index() {
    let dir = fresh_dir("watch", "jsonl");
    let file = dir.join("errors.csv");
    let mut text = String::from("# ADE of my model\nframe,ade\n");
    for i in 0..200 {
        let v = if i < 100 { 0.5 } else { 2.0 };
        text += &format!("{i},{v}\n");
    }
    std::fs::write(&file, text).unwrap();
    let path = file.to_str().unwrap();
    let o = oodwatch(&args(&[
        "--input",
        path,
        "--column",
        "ade",
        "--threshold",
        "5",
        "--format",
        "jsonl",
    ]));
    let out = ok(&o);
    let alarms: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect();
    // Every post-change sample pushes W far past 5, and the detector restarts
    // after each alarm: one alarm per sample from the change on.
    assert_eq!(alarms.len(), 100);
    assert_eq!(alarms[0]["index"], 100);
    assert_eq!(alarms[0]["line"], 103);
    assert_eq!(alarms[0]["value"], 2.0);
    assert_eq!(alarms[0]["detector"], "single");
    assert!(alarms[0]["statistic"].as_f64().unwrap() >= 5.0);
    assert!(common::stderr(&o).contains("watch: 200 samples, 100 alarms"));
}

#[test]
fn alarms_are_printed_as_lines_arrive_on_stdin() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_oodwatch"))
        .args(args(&["--input", "-", "--threshold", "5"]))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    writeln!(stdin, "0.5\n0.4\n0.6").unwrap();
    writeln!(stdin, "3.0").unwrap();
    stdin.flush().unwrap();
    // The alarm arrives while stdin is still open: nothing waits for the end.
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    assert!(
        line.starts_with("alarm at sample 3 (line 4): value 3"),
        "{line}"
    );
    drop(stdin);
    assert!(child.wait().unwrap().success());
}

#[test]
fn a_threshold_can_be_calibrated_to_an_mtfa() {
    let dir = fresh_dir("watch", "mtfa");
    let file = dir.join("errors.txt");
    std::fs::write(&file, "0.5\n0.6\n").unwrap();
    let o = oodwatch(&args(&[
        "--input",
        file.to_str().unwrap(),
        "--mtfa",
        "500",
        "--trials",
        "400",
    ]));
    ok(&o);
    let err = common::stderr(&o);
    assert!(
        err.contains("single threshold") && err.contains("for an MTFA of 500 samples"),
        "{err}"
    );
}

#[test]
fn a_malformed_line_is_an_error_naming_line_and_column_unless_skipped() {
    let dir = fresh_dir("watch", "bad");
    let file = dir.join("errors.csv");
    std::fs::write(&file, "ade,fde\n0.5,1\nnope,2\n0.4,1\n").unwrap();
    let path = file.to_str().unwrap();
    let base = ["--input", path, "--column", "ade", "--threshold", "5"];
    let o = oodwatch(&args(&base));
    let report = error_report(&o);
    assert!(
        report.contains(&format!("{path}:3: column 'ade': 'nope' is not a number")),
        "{report}"
    );
    let mut skipping = base.to_vec();
    skipping.push("--skip-bad");
    let o = oodwatch(&args(&skipping));
    ok(&o);
    assert!(
        common::stderr(&o).contains("1 lines without a number skipped (the first: line 3)"),
        "{}",
        common::stderr(&o)
    );
    let o = oodwatch(&args(&[
        "--input",
        path,
        "--column",
        "ttc",
        "--threshold",
        "5",
    ]));
    assert!(error_report(&o).contains("no column 'ttc' in the header (ade, fde)"));
}

#[test]
fn a_threshold_or_an_mtfa_is_required_and_not_both() {
    let o = oodwatch(&args(&["--input", "-"]));
    assert_eq!(o.status.code(), Some(2));
    let o = oodwatch(&args(&[
        "--input",
        "-",
        "--threshold",
        "1",
        "--mtfa",
        "100",
    ]));
    assert_eq!(o.status.code(), Some(2));
    let o = oodwatch(&args(&[
        "--input",
        "/nonexistent/errors.txt",
        "--threshold",
        "1",
    ]));
    assert!(error_report(&o).contains("cannot read /nonexistent/errors.txt"));
}
