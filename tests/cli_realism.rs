//! `oodwatch realism`: a scenario beside recordings, on small fixtures and on the
//! real ApolloScape recordings when this checkout has them.

mod common;

use std::path::{Path, PathBuf};

use common::{apolloscape_fixture, error_report, fresh_dir, ok, oodwatch, realdata};

fn dir(name: &str) -> PathBuf {
    fresh_dir("cli_realism", name)
}

fn report(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("realism.json")).unwrap()).unwrap()
}

fn row<'a>(r: &'a serde_json::Value, quantity: &str) -> &'a serde_json::Value {
    r["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["quantity"] == quantity)
        .unwrap_or_else(|| panic!("no row {quantity}: {r}"))
}

#[test]
fn a_scenario_beside_recording_files_gives_every_quantity_and_a_figure() {
    let d = dir("fixture");
    let (a, b) = (d.join("a.txt"), d.join("b.txt"));
    apolloscape_fixture(&a, 6, 60);
    apolloscape_fixture(&b, 4, 40);
    let out = d.join("out");
    let printed = ok(&oodwatch(&[
        "realism",
        "straight-id",
        "--against",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--seeds",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(printed.contains("beside 2 recording(s)"), "{printed}");
    let r = report(&out);
    for q in [
        "cv ade_m",
        "cv fde_m",
        "cv rmse_m",
        "cv lateral_m",
        "speed_mps",
        "accel_mps2",
        "jerk_mps3",
        "gap_m",
    ] {
        let x = row(&r, q);
        assert_eq!(x["scenario"].as_array().unwrap().len(), 3, "{x}");
        let ks = x["distance"]["ks"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&ks), "{x}");
        assert!(printed.contains(q), "{printed}");
    }
    // The fixture's cars all drive at about 8 m/s.
    let speeds = &row(&r, "speed_mps")["recordings"];
    assert!((speeds[1].as_f64().unwrap() - 8.0).abs() < 0.5, "{speeds}");
    // 6 cars × (60 − 12 + 1) windows and 4 × (40 − 12 + 1).
    assert_eq!(row(&r, "cv ade_m")["n"][1], 6 * 49 + 4 * 29);
    for f in ["realism.svg", "realism.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn bad_recordings_are_named() {
    let d = dir("bad");
    let missing = d.join("missing.txt");
    let o = oodwatch(&[
        "realism",
        "straight-id",
        "--against",
        missing.to_str().unwrap(),
    ]);
    let first = error_report(&o);
    assert!(first.contains("missing.txt"), "{first}");
    let garbled = d.join("garbled.txt");
    std::fs::write(&garbled, "0 1 1 not-a-number 2 3 4 5 6 7\n").unwrap();
    let o = oodwatch(&[
        "realism",
        "straight-id",
        "--against",
        garbled.to_str().unwrap(),
    ]);
    let first = error_report(&o);
    assert!(first.contains("garbled.txt:1"), "{first}");
    // A simulated scenario is not recorded traffic.
    let sim = d.join("sim.toml");
    std::fs::write(&sim, scenarios::builtin("straight-id").unwrap().toml).unwrap();
    let o = oodwatch(&["realism", "straight-id", "--against", sim.to_str().unwrap()]);
    let first = error_report(&o);
    assert!(first.contains("is simulated"), "{first}");
    let o = oodwatch(&[
        "realism",
        "straight-id",
        "--against",
        "x.txt",
        "--format",
        "csv",
    ]);
    let first = error_report(&o);
    assert!(first.contains("unknown format `csv`"), "{first}");
}

/// The target, kept: constant-velocity ADE and FDE median and 90 %
/// quantile on `straight-id` within ×1.5 of the pooled ApolloScape recordings'.
#[test]
fn straight_id_is_as_hard_for_constant_velocity_as_the_apolloscape_recordings() {
    let Some(real) = realdata() else { return };
    let folder = real.join("apolloscape/prediction_train");
    let mut files: Vec<String> = std::fs::read_dir(&folder)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "txt"))
        .map(|p| p.display().to_string())
        .collect();
    files.sort();
    assert_eq!(files.len(), 53, "the whole training set");
    let out = dir("apolloscape").join("out");
    let mut args = vec!["realism", "straight-id", "--seeds", "10", "--out"];
    args.push(out.to_str().unwrap());
    args.push("--against");
    args.extend(files.iter().map(String::as_str));
    ok(&oodwatch(&args));
    let r = report(&out);
    for q in ["cv ade_m", "cv fde_m"] {
        let x = row(&r, q);
        for ratio in ["median_ratio", "p90_ratio"] {
            let v = x[ratio].as_f64().unwrap();
            assert!((1.0 / 1.5..=1.5).contains(&v), "{q} {ratio} {v}: {x}");
        }
    }
}
