//! The built-ins as the docs show them: `docs/formats.md` prints one in full,
//! and it and `docs/cli.md` list them all as `oodwatch scenarios list` does;
//! they must stay the files the binary ships.

use std::path::Path;

use scenarios::{BUILTINS, builtin};

/// The text of `docs/<name>`.
fn doc(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../docs")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn the_built_in_shown_in_full_is_the_shipped_file() {
    let md = doc("formats.md");
    let start = md
        .find("```toml\n# A subtle behavioural")
        .expect("formats.md shows straight-deceptive in a toml block")
        + "```toml\n".len();
    let end = start + md[start..].find("```").expect("the block ends");
    assert_eq!(&md[start..end], builtin("straight-deceptive").unwrap().toml);
}

#[test]
fn the_listings_name_every_built_in_with_its_description() {
    for name in ["formats.md", "cli.md"] {
        let md = doc(name);
        for b in BUILTINS {
            let s = b.load().unwrap();
            let line = format!("{:<24} {}", s.name(), s.description());
            assert!(md.lines().any(|l| l == line), "{name} lacks `{line}`");
        }
    }
}
