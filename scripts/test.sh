#!/usr/bin/env bash
# The whole test suite: formatting, lints, docs, then every test of the workspace.
# Run from anywhere; needs only the Rust toolchain (plus what this script installs).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== Python environment of the sumo and highway-env backends (.venv)"
scripts/setup-python.sh
export OODWATCH_VENV="$PWD/.venv"

echo "== import circles between source files"
python3 scripts/module_cycles.py
python3 -m unittest -q scripts/test_module_cycles.py
echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy (warnings are errors)"
cargo clippy --workspace --all-targets -- -D warnings
echo "== cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
echo "== cargo test"
cargo test --workspace
