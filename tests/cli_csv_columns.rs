//! `oodwatch fit --column` reads its CSV with the `csv` crate: a quoted column name
//! or field holding a comma, and quoted numbers, are read correctly, and errors name
//! the line a row starts on.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn oodwatch(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oodwatch"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn temp_file(name: &str, contents: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_csv_columns");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

fn fit_points(file: &Path, column: &str) -> Result<u64, String> {
    let o = oodwatch(&[
        "fit",
        "--input",
        file.to_str().unwrap(),
        "--column",
        column,
        "--max-k",
        "1",
        "--format",
        "json",
    ]);
    if !o.status.success() {
        return Err(String::from_utf8_lossy(&o.stderr).into_owned());
    }
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    Ok(v["points"].as_u64().unwrap())
}

#[test]
fn quoted_columns_and_fields_are_read_correctly() {
    // The scenario names hold commas; the column is named with one and quoted.
    let mut text = String::from("# errors of one run\nscenario,\"ade, m\",fde_m\n");
    for i in 0..40 {
        let name = if i % 2 == 0 {
            "\"merge, wet\""
        } else {
            "straight"
        };
        text.push_str(&format!("{name},\"{}\",9\n", 1.0 + 0.01 * f64::from(i)));
    }
    text.push('\n');
    let file = temp_file("quoted.csv", &text);
    assert_eq!(fit_points(&file, "ade, m"), Ok(40));
    let err = fit_points(&file, "fde_m").unwrap_err();
    assert!(err.contains("all 40 values are equal"), "{err}");

    // A quoted line break: the bad row after it is named by its own line.
    let file = temp_file(
        "multiline.csv",
        "note,ade_m\n\"two\nlines\",1.0\nok,2.0\nbad,three\n",
    );
    let err = fit_points(&file, "ade_m").unwrap_err();
    assert!(
        err.contains("multiline.csv:5: 'three' is not a number"),
        "{err}"
    );
}
