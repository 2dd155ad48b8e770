//! End-to-end tests of ONNX predictors: `oodwatch export` writes the built-in
//! learned models as ONNX, `--predictor onnx:FILE` runs them with the same errors,
//! and bad files are refused by name.

mod common;

use common::{FAST, error_report, fresh_dir, ok, oodwatch, stack_labels};

/// Trains ridge on one run into `dir/ridge.json` and exports it to
/// `dir/ridge.onnx`; returns both files and what `export` printed.
fn ridge_as_onnx(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf, String) {
    let (model, onnx) = (dir.join("ridge.json"), dir.join("ridge.onnx"));
    let (model_s, onnx_s) = (model.to_str().unwrap(), onnx.to_str().unwrap());
    ok(&oodwatch(&[
        "train",
        "--predictor",
        "ridge",
        "--runs",
        "1",
        "--out",
        model_s,
    ]));
    let said = ok(&oodwatch(&[
        "export",
        "--predictor",
        "ridge",
        "--model",
        model_s,
        "--out",
        onnx_s,
    ]));
    (model, onnx, said)
}

/// The `clean` and `attacked` columns of `perturb`'s table, per metric.
fn perturb_table(out: &str) -> Vec<(String, f64, f64)> {
    out.lines()
        .skip(2)
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (
                f[0].to_owned(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn an_exported_ridge_model_gives_the_same_errors_through_onnx() {
    let dir = fresh_dir("onnx", "export");
    let (model, onnx, said) = ridge_as_onnx(&dir);
    let (model_s, onnx_s) = (model.to_str().unwrap(), onnx.to_str().unwrap());
    assert!(said.contains("use it as --predictor onnx:"), "{said}");
    let perturb = |predictor: &str| {
        let out = ok(&oodwatch(&[
            "perturb",
            "--predictor",
            predictor,
            "--samples",
            "60",
            "--black-box",
        ]));
        perturb_table(&out)
    };
    let native = perturb(&format!("ridge:{model_s}"));
    let through_onnx = perturb(&format!("onnx:{onnx_s}"));
    assert_eq!(native.len(), 3);
    for ((m, clean, attacked), (m2, clean2, attacked2)) in native.iter().zip(&through_onnx) {
        assert_eq!(m, m2);
        assert!(
            (clean - clean2).abs() <= 0.002,
            "{m}: clean {clean} vs {clean2}"
        );
        assert!(
            (attacked - attacked2).abs() <= 0.02 * attacked,
            "{m}: attacked {attacked} vs {attacked2}"
        );
    }
    // The closed loop with the ONNX model: the monitor predicts every agent of a
    // frame in one batch.
    let out_dir = dir.join("run");
    let mut args = vec![
        "run",
        "straight-deceptive",
        "--no-plots",
        "--out",
        out_dir.to_str().unwrap(),
    ];
    let predictor = format!("onnx:{onnx_s}");
    args.extend(["--predictor", predictor.as_str()]);
    args.extend(FAST);
    ok(&oodwatch(&args));
    let result: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("result.json")).unwrap()).unwrap();
    assert_eq!(result["settings"]["predictor"], predictor.as_str());
}

#[test]
fn bad_onnx_predictors_are_refused_by_name() {
    let dir = fresh_dir("onnx", "bad");
    let junk = dir.join("junk.onnx");
    std::fs::write(&junk, b"not a model").unwrap();
    let spec = format!("onnx:{}", junk.display());
    let o = oodwatch(&["perturb", "--predictor", &spec, "--samples", "5"]);
    let report = error_report(&o);
    assert!(report.contains("not a readable ONNX model"), "{report}");
    let o = oodwatch(&["perturb", "--predictor", "onnx", "--samples", "5"]);
    assert!(error_report(&o).contains("onnx:FILE"));
    let o = oodwatch(&[
        "export",
        "--predictor",
        "cv",
        "--model",
        "m.json",
        "--out",
        "m.onnx",
    ]);
    assert!(error_report(&o).contains("only the learned models"));
}

#[test]
fn the_quick_reproduction_runs_an_onnx_model_beside_constant_velocity() {
    let dir = fresh_dir("onnx", "reproduce");
    let (_, onnx, _) = ridge_as_onnx(&dir);
    let onnx_s = onnx.to_str().unwrap();
    let out = dir.join("report");
    let predictors = format!("cv,onnx:{onnx_s}");
    ok(&oodwatch(&[
        "reproduce",
        "--quick",
        "--predictors",
        &predictors,
        "--out",
        out.to_str().unwrap(),
    ]));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let stacks = report["stacks"].as_array().unwrap();
    let labels = stack_labels(&report);
    assert_eq!(labels, ["native-cv", "native-onnx"]);
    let onnx_stack = &stacks[1];
    assert_eq!(onnx_stack["table6"]["rows"].as_array().unwrap().len(), 3);
    for m in onnx_stack["metrics"].as_array().unwrap() {
        assert!(m["closed_loop"]["runs"].as_u64().unwrap() > 0, "{m:#}");
    }
    assert!(out.join("figures/fig9-native-onnx.png").is_file());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("Predictors: cv, onnx (learned ones trained on `straight-id`)."),
        "{md}"
    );
    assert!(md.contains("\n## native/onnx"), "{md}");
}
