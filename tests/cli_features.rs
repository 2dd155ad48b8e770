//! A build without a default feature says which feature a command needs, in one
//! line, before doing any work: `python` for the SUMO and highway-env backends and
//! `doctor`, `rerun` for recordings. (With the default features there is nothing
//! to test here: `cargo test --no-default-features --test cli_features` runs these.)

#![cfg_attr(all(feature = "python", feature = "rerun"), allow(unused))]

mod common;

/// The one `error:` line of a command that must fail.
fn one_error_line(args: &[&str]) -> String {
    let o = common::oodwatch(args);
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
    assert!(
        err.starts_with("error: ") && err.lines().count() == 1,
        "{args:?}: {err}"
    );
    err
}

#[cfg(not(feature = "python"))]
#[test]
fn without_python_doctor_and_the_python_backends_name_the_feature() {
    let out = common::fresh_dir("cli_features", "python");
    let out = out.to_str().unwrap();
    let err = one_error_line(&["doctor"]);
    assert!(err.contains("without the `python` feature"), "{err}");
    assert!(err.contains("`doctor`"), "{err}");
    for backend in ["sumo", "highway-env"] {
        for command in ["run", "demo"] {
            let mut args = vec![command];
            if command == "run" {
                args.push("straight-id");
            }
            args.extend(["--backend", backend, "--out", out]);
            let err = one_error_line(&args);
            assert!(
                err.contains("built without the `python` feature")
                    && err.contains(&format!("to use the {backend} backend")),
                "{args:?}: {err}"
            );
        }
    }
    // Nothing was run, so nothing was written.
    assert!(common::tree(std::path::Path::new(out)).is_empty());
}

#[cfg(not(feature = "rerun"))]
#[test]
fn without_rerun_the_recording_options_name_the_feature() {
    let out = common::fresh_dir("cli_features", "rerun");
    let out = out.to_str().unwrap();
    for viewer in [
        &["--record", "x.rrd"][..],
        &["--spawn"],
        &["--connect", "127.0.0.1:9876"],
    ] {
        for command in ["run", "demo"] {
            let mut args = vec![command];
            if command == "run" {
                args.push("straight-id");
            }
            args.extend(["--out", out]);
            args.extend(viewer);
            let err = one_error_line(&args);
            assert!(
                err.contains("built without the `rerun` feature"),
                "{args:?}: {err}"
            );
        }
    }
}
