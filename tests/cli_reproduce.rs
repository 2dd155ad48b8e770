//! End-to-end test of `oodwatch reproduce --quick`: the report's structure, every
//! figure and model file, and the claims that theory guarantees.

use std::path::Path;

use serde_json::Value;

mod common;
use common::{error_report, oodwatch, stack_labels};

fn dir(name: &str) -> std::path::PathBuf {
    common::fresh_dir("cli_reproduce", name)
}

fn figure(dir: &Path, stem: &str) {
    for ext in ["png", "svg"] {
        let f = dir.join(format!("{stem}.{ext}"));
        let len = std::fs::metadata(&f)
            .unwrap_or_else(|_| panic!("{} is missing", f.display()))
            .len();
        assert!(len > 1000, "{} is nearly empty", f.display());
    }
}

#[test]
fn quick_reproduction_writes_every_table_figure_and_claim() {
    let out = dir("quick");
    let o = oodwatch(&["reproduce", "--quick", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("report ->"), "{stdout}");

    let report: Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["quick"], true);
    let stacks = report["stacks"].as_array().unwrap();
    let labels = stack_labels(&report);
    assert_eq!(labels, ["native-cv", "native-ridge"]);
    assert!(out.join("models/native-ridge.json").is_file());
    let figures = out.join("figures");
    let mtfa = report["mtfa"].as_f64().unwrap();
    for (s, label) in stacks.iter().zip(&labels) {
        figure(&figures, &format!("fig9-{label}"));
        let table6 = s["table6"]["rows"].as_array().unwrap();
        assert_eq!(table6.len(), 3, "Table 6 has one row per metric");
        let metrics = s["metrics"].as_array().unwrap();
        assert_eq!(
            metrics
                .iter()
                .map(|m| m["metric"].as_str().unwrap())
                .collect::<Vec<_>>(),
            ["ade", "fde", "rmse"]
        );
        for m in metrics {
            let metric = m["metric"].as_str().unwrap();
            for fig in ["fig5", "fig6", "fig8-ood", "fig8-id", "fig10"] {
                figure(&figures, &format!("{fig}-{label}-{metric}"));
            }
            // Tables 8–9 for the three CUSUM variants; Fig. 9/10 for all six detectors,
            // each with Fig. 9's MTFA among its points, and every point calibrated.
            assert_eq!(m["llr"].as_array().unwrap().len(), 3);
            let curves = m["curves"].as_array().unwrap();
            assert_eq!(curves.len(), 6);
            for c in curves {
                let points = c["points"].as_array().unwrap();
                assert!(points.iter().any(|p| p["target"].as_f64() == Some(mtfa)));
                for p in points {
                    assert!(p["mtfa"]["mean"].as_f64().unwrap() >= p["target"].as_f64().unwrap());
                }
            }
            assert_eq!(
                m["robust"].as_array().unwrap().len(),
                12,
                "6 κ (the paper's in metres and in sd) × 2 laws"
            );
            assert_eq!(m["recorded"].as_array().unwrap().len(), 6);
            let l = &m["closed_loop"];
            assert_eq!(l["runs"], 2);
            assert_eq!(l["detectors"].as_array().unwrap().len(), 6);
            assert_eq!(l["outcomes"].as_array().unwrap().len(), 3);
        }
    }

    // Every claim is checked in every case; those theory guarantees hold.
    let claims = report["claims"].as_array().unwrap();
    assert!(claims.len() >= 15);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for c in claims {
        let id = c["id"].as_str().unwrap();
        // Every case is checked; those with too few events to refute the claim
        // (the handover claims on two closed-loop runs) count neither way.
        let checked = c["cases"].as_u64().unwrap() + c["untestable"].as_u64().unwrap();
        assert!(checked >= 2, "{id} checked nowhere");
        if id.starts_with("handover-") {
            assert_eq!(
                c["verdict"], "not testable",
                "{id}: 2 runs cannot refute it"
            );
        }
        assert!(
            md.contains(c["statement"].as_str().unwrap()),
            "{id} not in report.md"
        );
        if c["guaranteed"] == true {
            assert_eq!(c["verdict"], "supported", "{id}: {:#}", c["details"]);
        }
    }
    for heading in [
        "Table 6",
        "Fig. 5",
        "Tables 2–3",
        "Tables 8–9",
        "Fig. 9",
        "Fig. 6",
        "Fig. 8",
    ] {
        assert!(md.contains(heading), "report.md lacks {heading}");
    }
    let guaranteed = claims.iter().filter(|c| c["guaranteed"] == true).count();
    assert!(guaranteed >= 4);
}

#[test]
fn reproduce_refuses_bad_settings_with_one_line() {
    let out = dir("bad");
    let o_str = out.to_str().unwrap();
    for (args, needle) in [
        (vec!["--ood", "straight-id"], "has no OOD onset"),
        (vec!["--predictors", "lstm"], "invalid value 'lstm'"),
        (vec!["--backends", "carla"], "carla"),
        (vec!["--mtfa", "3"], "--mtfa must be at least 10"),
        (
            vec!["--backends", "replay"],
            "give --ood a scenario with a [replay] table",
        ),
        (
            vec!["--id-scenario", "straight-perturbed"],
            "must have none",
        ),
    ] {
        let mut all = vec!["reproduce", "--quick", "--out", o_str];
        all.extend(args);
        let o = oodwatch(&all);
        let stderr = String::from_utf8_lossy(&o.stderr);
        // A value clap refuses is a usage error (2); the others fail the command (1).
        let usage = stderr.contains("invalid value");
        assert_eq!(
            o.status.code(),
            Some(if usage { 2 } else { 1 }),
            "{all:?}: {stderr}"
        );
        let first = error_report(&o);
        assert!(first.contains(needle), "{all:?}: {stderr}");
    }
}

/// The sample recording (ApolloScape layout): its first 29 s as the in-distribution
/// reference, the whole of it (onset at 30 s) as the OOD scenario, open loop.
#[test]
fn quick_reproduction_runs_on_recorded_traffic_open_loop() {
    let out = dir("replay");
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/replay/sample.toml");
    let text = std::fs::read_to_string(&sample).unwrap();
    let data = sample.with_file_name("apolloscape-sample.txt");
    let id_text = text
        .replace(
            "name = \"apolloscape-sample\"",
            "name = \"apolloscape-sample-id\"",
        )
        .replace(
            "file = \"apolloscape-sample.txt\"",
            &format!("file = {:?}", data.to_str().unwrap()),
        )
        .replace("end_s = 60.0", "end_s = 29.0");
    let id_text = id_text.split("[ood]").next().unwrap().to_owned();
    let id = out.join("sample-id.toml");
    std::fs::write(&id, id_text).unwrap();
    let o = oodwatch(&[
        "reproduce",
        "--quick",
        "--backends",
        "replay",
        "--predictors",
        "cv",
        "--components",
        "bic",
        "--id-scenario",
        id.to_str().unwrap(),
        "--ood",
        sample.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report: Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["components"], "bic");
    let stack = &report["stacks"][0];
    assert_eq!(stack["backend"], "replay");
    for m in stack["metrics"].as_array().unwrap() {
        let l = &m["closed_loop"];
        assert_eq!(l["open_loop"], true);
        assert_eq!(l["runs"], 1, "a recording runs once");
        assert!(l["outcomes"].as_array().unwrap().is_empty());
    }
    for c in report["claims"].as_array().unwrap() {
        if c["guaranteed"] == true {
            assert_eq!(c["verdict"], "supported", "{}: {:#}", c["id"], c["details"]);
        }
        if c["id"].as_str().unwrap().starts_with("handover-") {
            assert_eq!(c["cases"], 0, "no handover in open loop");
            assert_eq!(c["verdict"], "not applicable");
        }
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("not applicable: the runs are open loop"));
}

/// A part that fails (here: a recording with a malformed row) is listed in the
/// report, which is still written, and the command ends with one error line.
#[test]
fn a_failing_part_is_listed_and_the_report_still_written() {
    let out = dir("failing");
    let sample = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/replay/sample.toml");
    let data = std::fs::read_to_string(sample.with_file_name("apolloscape-sample.txt")).unwrap();
    let mut lines: Vec<&str> = data.lines().collect();
    lines[3] = "3 7 1 not-a-number 2.0 0 4.5 1.8 1.5 0.0";
    std::fs::write(out.join("broken.txt"), lines.join("\n")).unwrap();
    let toml = std::fs::read_to_string(&sample)
        .unwrap()
        .replace("apolloscape-sample.txt", "broken.txt");
    let scenario = out.join("broken.toml");
    std::fs::write(&scenario, toml).unwrap();
    let o = oodwatch(&[
        "reproduce",
        "--quick",
        "--predictors",
        "cv",
        "--ood",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    let last = err.trim_end().lines().last().unwrap_or_default();
    assert!(
        last.starts_with("error: the reproduction is incomplete"),
        "{err}"
    );
    let report: Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let failures = report["failures"].as_array().unwrap();
    assert_eq!(failures.len(), 1, "{failures:?}");
    let f = failures[0].as_str().unwrap();
    assert!(f.contains("broken.txt:4"), "{f}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Incomplete: these parts failed"));
}

/// The paper's ApolloScape experiment on the real recordings: learned predictors
/// trained on the training part, pre-change errors from the validation part,
/// post-change errors from the perturbed test part, each part used whole; the
/// report puts the recorded stacks beside the paper's ApolloScape numbers.
#[test]
fn quick_reproduction_on_the_apolloscape_parts_sits_beside_the_papers_numbers() {
    if common::realdata().is_none() {
        return;
    }
    let out = dir("apolloscape");
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/replay");
    let part = |name: &str| docs.join(format!("apolloscape-{name}.toml"));
    let o = oodwatch(&[
        "reproduce",
        "--quick",
        "--backends",
        "replay",
        "--predictors",
        "cv,ridge",
        "--train-scenario",
        part("train").to_str().unwrap(),
        "--id-scenario",
        part("validation").to_str().unwrap(),
        "--ood",
        part("perturbed").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let report: Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["train_scenario"], "apolloscape-train");
    assert_eq!(
        report["pool_runs"],
        serde_json::json!([11, 11]),
        "each part whole"
    );
    assert_eq!(report["loop_runs"], 11);
    assert_eq!(report["components"], "2", "the paper's by default");
    let robust = report["stacks"][0]["metrics"][0]["robust"]
        .as_array()
        .unwrap();
    let kappas: Vec<&str> = robust
        .iter()
        .map(|r| r["kappa_label"].as_str().unwrap())
        .collect();
    assert_eq!(
        kappas,
        [
            "1", "1", "5", "5", "10", "10", "1 sd", "1 sd", "5 sd", "5 sd", "10 sd", "10 sd"
        ]
    );
    assert!(robust.iter().any(|r| r["truth"] == "f shifted by 2.5 sd"));
    for st in report["stacks"].as_array().unwrap() {
        let rows = st["table6"]["rows"].as_array().unwrap();
        let (clean, attacked) = (rows[0][1].as_f64().unwrap(), rows[0][2].as_f64().unwrap());
        assert!(attacked > clean, "the attack raises ADE: {rows:?}");
    }
    for c in report["claims"].as_array().unwrap() {
        if c["guaranteed"] == true {
            assert_eq!(c["verdict"], "supported", "{}: {:#}", c["id"], c["details"]);
        }
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Recorded traffic beside the paper's ApolloScape numbers"));
    assert!(
        md.contains("| the paper (GRIP++) | 1.68 | 4.15 | +147 % |"),
        "{md}"
    );
}
