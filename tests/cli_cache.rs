//! The cache of system-level calibrations: a second run with the same settings
//! reads the first's calibration back and gives the same result; a broken cache
//! file is recomputed.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{BIN, FAST, fresh_dir, ok};

fn run(out: &Path, cache: &Path) -> Output {
    Command::new(BIN)
        .args(["run", "straight-id", "--no-plots", "--out"])
        .arg(out)
        .args(FAST)
        .env("OODWATCH_CACHE_DIR", cache)
        .output()
        .expect("the binary runs")
}

fn cached(cache: &Path) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(cache)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    files.sort();
    files
}

#[test]
fn a_calibration_is_computed_once_and_a_broken_file_again() {
    let d = fresh_dir("cli_cache", "reuse");
    let cache = d.join("cache");
    let result = |name: &str| std::fs::read_to_string(d.join(name).join("result.json")).unwrap();
    ok(&run(&d.join("a"), &cache));
    let files = cached(&cache);
    assert_eq!(files.len(), 1, "{files:?}");
    let first = std::fs::read_to_string(&files[0]).unwrap();
    assert!(first.contains("\"validation\""), "{first}");
    ok(&run(&d.join("b"), &cache));
    assert_eq!(result("a"), result("b"));
    assert_eq!(cached(&cache), files, "no second file");
    // Half a file is not a calibration: it is recomputed and rewritten whole.
    std::fs::write(&files[0], "[{\"detector\": \"mix\"").unwrap();
    ok(&run(&d.join("c"), &cache));
    assert_eq!(result("a"), result("c"));
    assert_eq!(std::fs::read_to_string(&files[0]).unwrap(), first);
    // Other settings, another key.
    let other = Command::new(BIN)
        .args(["run", "straight-id", "--no-plots", "--out"])
        .arg(d.join("e"))
        .args(FAST)
        .args(["--metric", "fde"])
        .env("OODWATCH_CACHE_DIR", &cache)
        .output()
        .unwrap();
    ok(&other);
    assert_eq!(cached(&cache).len(), 2);
}
