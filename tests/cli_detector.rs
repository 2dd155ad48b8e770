//! End-to-end tests of the detector subcommands: evaluate, calibrate, curve,
//! moments, fit, and their error reporting.

use std::path::PathBuf;
use std::process::{Command, Output};

fn oodwatch(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oodwatch"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(
        o.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("valid JSON on stdout")
}

/// Asserts a failure with exactly one line on stderr containing `needle`.
fn fails_with(args: &[&str], needle: &str) {
    let o = oodwatch(args);
    assert!(!o.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&o.stderr);
    let first = err.lines().next().unwrap_or_default();
    assert!(first.starts_with("error: "), "{args:?}: {err}");
    assert!(
        first.contains(needle),
        "{args:?}: '{needle}' not in {first}"
    );
    // A failed command says it in one line; a usage error adds clap's tips and
    // ends with the pointer to --help.
    if o.status.code() == Some(2) {
        assert!(err.trim_end().ends_with("try '--help'."), "{args:?}: {err}");
    } else {
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
}

const PRE: &str = "gmm:0.6,1.0,0.3;0.4,2.0,0.5";
const POST: &str = "gmm:0.6,2.0,0.3;0.4,3.0,0.5";

fn temp_file(name: &str, contents: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_detector");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

#[test]
fn every_subcommand_has_help() {
    for sub in ["evaluate", "calibrate", "curve", "moments", "fit"] {
        let o = oodwatch(&[sub, "--help"]);
        assert!(o.status.success(), "{sub} --help");
        assert!(stdout(&o).contains("Usage: oodwatch"), "{sub}");
    }
    let o = oodwatch(&["--help"]);
    for sub in ["evaluate", "calibrate", "curve", "moments", "fit"] {
        assert!(stdout(&o).contains(sub));
    }
}

#[test]
fn evaluate_prints_the_documented_json_and_is_reproducible() {
    let args = [
        "evaluate",
        "--pre",
        PRE,
        "--post",
        POST,
        "--detector",
        "mix",
        "--threshold",
        "4",
        "--trials",
        "2000",
        "--format",
        "json",
    ];
    let v = json(&oodwatch(&args));
    assert_eq!(v["detector"], "mix");
    assert_eq!(v["threshold"], 4.0);
    assert_eq!(v["trials"], 2000);
    for side in ["mtfa", "wadd"] {
        for key in ["mean", "stderr", "censored"] {
            assert!(v[side][key].is_number(), "{side}.{key}");
        }
    }
    assert!(v["mtfa"]["mean"].as_f64().unwrap() > v["wadd"]["mean"].as_f64().unwrap());
    assert_eq!(v, json(&oodwatch(&args)));
}

#[test]
fn calibrate_then_evaluate_gives_the_same_mtfa() {
    let cal = json(&oodwatch(&[
        "calibrate",
        "--pre",
        PRE,
        "--post",
        POST,
        "--detector",
        "sinmix",
        "--mtfa",
        "300",
        "--trials",
        "1000",
        "--format",
        "json",
    ]));
    assert_eq!(cal["target_mtfa"], 300.0);
    let b = cal["threshold"].as_f64().unwrap();
    assert!(cal["mtfa"]["mean"].as_f64().unwrap() >= 300.0);
    let eval = json(&oodwatch(&[
        "evaluate",
        "--pre",
        PRE,
        "--post",
        POST,
        "--detector",
        "sinmix",
        "--threshold",
        &b.to_string(),
        "--trials",
        "1000",
        "--format",
        "json",
    ]));
    assert_eq!(eval["mtfa"], cal["mtfa"]);
}

#[test]
fn baselines_and_robust_need_no_post_model_to_calibrate() {
    for (det, extra) in [
        ("robust", ["--kappa", "0.5sd"]),
        ("zscore", ["--window", "20"]),
        ("chisquare", ["--window", "40"]),
    ] {
        let mut args = vec![
            "calibrate",
            "--pre",
            PRE,
            "--detector",
            det,
            "--mtfa",
            "200",
            "--trials",
            "500",
            "--format",
            "json",
        ];
        args.extend(extra);
        let v = json(&oodwatch(&args));
        assert_eq!(v["detector"], det);
    }
}

#[test]
fn actual_post_law_can_be_an_empirical_pool() {
    let pool = temp_file("pool.txt", "# recorded errors\n3.0\n3.2\n2.8\n\n3.1\n");
    let spec = format!("empirical:{}", pool.display());
    let v = json(&oodwatch(&[
        "evaluate",
        "--pre",
        PRE,
        "--post",
        POST,
        "--actual-post",
        &spec,
        "--detector",
        "single",
        "--threshold",
        "5",
        "--trials",
        "500",
        "--format",
        "json",
    ]));
    assert!(v["wadd"]["mean"].as_f64().unwrap() < 10.0);
}

#[test]
fn curve_lists_one_point_per_threshold() {
    let v = json(&oodwatch(&[
        "curve",
        "--pre",
        PRE,
        "--post",
        POST,
        "--detector",
        "mix",
        "--thresholds",
        "1,3,5",
        "--trials",
        "500",
        "--format",
        "json",
    ]));
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    assert!(points[2]["mtfa"]["mean"].as_f64() > points[0]["mtfa"]["mean"].as_f64());
}

#[test]
fn moments_reports_definition_one_for_each_cusum() {
    let v = json(&oodwatch(&[
        "moments", "--pre", PRE, "--post", POST, "--format", "json",
    ]));
    let rows = v["detectors"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["detector"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["mix", "sinmix", "single", "robust"]);
    assert!(rows.iter().all(|r| r["correct"] == true));
    assert!(v["kl"]["g_f"]["value"].as_f64().unwrap() > 0.0);
    let text = stdout(&oodwatch(&[
        "moments", "--pre", PRE, "--post", POST, "--kappa", "20",
    ]));
    assert!(
        text.contains("NOT correct"),
        "a 20 m shift is far beyond the actual one:\n{text}"
    );
}

#[test]
fn fit_recovers_a_mixture_from_a_file_and_a_csv_column() {
    // Two well-separated clusters, generated deterministically.
    let mut values = String::new();
    let mut csv = String::from("frame,ade_m\n");
    for i in 0..600 {
        let jitter = ((i * 7919) % 101) as f64 / 100.0 - 0.5;
        let v = if i % 3 == 0 {
            5.0 + jitter
        } else {
            1.0 + 0.5 * jitter
        };
        values.push_str(&format!("{v}\n"));
        csv.push_str(&format!("{i},{v}\n"));
    }
    let plain = temp_file("errors.txt", &values);
    let v = json(&oodwatch(&[
        "fit",
        "--input",
        plain.to_str().unwrap(),
        "--max-k",
        "3",
        "--format",
        "json",
    ]));
    assert_eq!(v["points"], 600);
    assert!(v["k"].as_u64().unwrap() >= 2);
    assert!(v["model"].as_str().unwrap().starts_with("gmm:"));
    assert_eq!(v["candidates"].as_array().unwrap().len(), 3);
    let table = temp_file("errors.csv", &csv);
    let c = json(&oodwatch(&[
        "fit",
        "--input",
        table.to_str().unwrap(),
        "--column",
        "ade_m",
        "--max-k",
        "3",
        "--format",
        "json",
    ]));
    assert_eq!(c["model"], v["model"]);
    // The fitted model is accepted back as a MODEL argument.
    let model = v["model"].as_str().unwrap();
    let o = oodwatch(&[
        "evaluate",
        "--pre",
        model,
        "--post",
        POST,
        "--detector",
        "mix",
        "--threshold",
        "3",
        "--trials",
        "100",
    ]);
    assert!(o.status.success());
}

#[test]
fn bad_input_gives_one_clear_line_and_a_non_zero_exit() {
    let base = [
        "evaluate",
        "--post",
        POST,
        "--threshold",
        "3",
        "--detector",
        "mix",
    ];
    fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        base.iter().chain(extra).copied().collect()
    }
    fails_with(&with(&base, &["--pre", "normal:0"]), "normal takes MEAN,SD");
    fails_with(
        &with(&base, &["--pre", "normal:0,-1"]),
        "standard deviation",
    );
    fails_with(&with(&base, &["--pre", "gmm:0.5,1,1;0.4,2,1"]), "sum to 1");
    fails_with(
        &with(&base, &["--pre", "gamma:1,2"]),
        "unknown model kind 'gamma'",
    );
    fails_with(
        &with(&base, &["--pre", "gmm:a,1,1"]),
        "weight 'a' is not a number",
    );
    fails_with(
        &[
            "evaluate",
            "--pre",
            PRE,
            "--post",
            POST,
            "--threshold",
            "3",
            "--detector",
            "cusum",
        ],
        "invalid value 'cusum' for '--detector",
    );
    fails_with(
        &[
            "evaluate",
            "--pre",
            PRE,
            "--post",
            POST,
            "--threshold",
            "-2",
            "--detector",
            "mix",
        ],
        "threshold must be finite and >= 0",
    );
    fails_with(
        &[
            "evaluate",
            "--pre",
            PRE,
            "--threshold",
            "2",
            "--detector",
            "mix",
        ],
        "--post is required",
    );
    fails_with(
        &[
            "calibrate",
            "--pre",
            PRE,
            "--post",
            POST,
            "--detector",
            "mix",
            "--mtfa",
            "0.5",
        ],
        "target MTFA",
    );
    fails_with(
        &["fit", "--input", "/nonexistent/errors.txt"],
        "cannot read /nonexistent/errors.txt",
    );
    let bad = temp_file("bad.txt", "1.0\n2.0\nthree\n");
    fails_with(
        &["fit", "--input", bad.to_str().unwrap()],
        "bad.txt:3: 'three' is not a number",
    );
    let same = temp_file("same.txt", &"2.5\n".repeat(20));
    fails_with(
        &["fit", "--input", same.to_str().unwrap()],
        "all 20 values are equal",
    );
    let csv = temp_file("table.csv", "a,b\n1,2\n");
    fails_with(
        &["fit", "--input", csv.to_str().unwrap(), "--column", "c"],
        "no column 'c'",
    );
    fails_with(&["evaluate", "--bogus"], "unexpected argument");
    fails_with(
        &[
            "evaluate",
            "--pre",
            PRE,
            "--post",
            POST,
            "--threshold",
            "3",
            "--detector",
            "zscore",
            "--window",
            "1",
        ],
        "window",
    );
    fails_with(
        &[
            "evaluate",
            "--pre",
            PRE,
            "--post",
            POST,
            "--actual-post",
            "empirical:/nonexistent/pool",
            "--threshold",
            "3",
            "--detector",
            "mix",
        ],
        "cannot read",
    );
}

#[test]
fn a_fitted_model_is_accepted_back_at_any_scale() {
    // Errors around 1e-6 m: six decimals would print them as zeros.
    let values: String = (0..400)
        .map(|i| {
            format!(
                "{}\n",
                1e-6 * (1.0 + f64::from(i % 7) * 0.3 + f64::from(i % 3) * 0.05)
            )
        })
        .collect();
    let file = temp_file("tiny.txt", &values);
    let o = oodwatch(&["fit", "--input", file.to_str().unwrap(), "--max-k", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = stdout(&o);
    let model = text
        .lines()
        .find_map(|l| l.strip_prefix("model   "))
        .unwrap()
        .to_owned();
    assert!(model.contains("e-"), "{model}");
    let parsed = detector::spec::parse_model(&model).unwrap();
    assert_eq!(detector::spec::format_model(&parsed), model);
    let o = oodwatch(&[
        "evaluate",
        "--pre",
        &model,
        "--post",
        "normal:5e-6,1e-6",
        "--detector",
        "single",
        "--threshold",
        "5",
        "--trials",
        "50",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn completions_are_printed_for_each_shell() {
    for shell in ["bash", "zsh", "fish"] {
        let o = oodwatch(&["completions", shell]);
        assert!(o.status.success(), "{shell}");
        let script = stdout(&o);
        assert!(
            script.contains("oodwatch") && script.contains("reproduce"),
            "{shell}"
        );
    }
    let o = oodwatch(&["completions", "tcsh"]);
    assert_eq!(o.status.code(), Some(2));
}
