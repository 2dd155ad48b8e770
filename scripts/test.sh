#!/usr/bin/env bash
# The whole test suite: formatting, lints, docs, then every test of the workspace.
# Run from anywhere; needs only the Rust toolchain (plus what this script installs).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each phase's heading says when it began, in seconds since the start.
phase() { echo "== $* (at ${SECONDS} s)"; }

phase "Python environment of the sumo and highway-env backends (.venv)"
scripts/setup-python.sh
export OODWATCH_VENV="$PWD/.venv"
# No cache of system-level calibrations: every test computes its own (the test
# of the cache names its own folder).
export OODWATCH_CACHE_DIR=""

phase "import circles between source files"
python3 scripts/module_cycles.py
python3 -m unittest -q scripts/test_module_cycles.py
phase "feature unification: the lean build reuses the default build's dependencies"
python3 scripts/feature_unification.py
python3 -m unittest -q scripts/test_feature_unification.py
phase "cargo fmt --check"
cargo fmt --all -- --check
phase "cargo clippy (warnings are errors)"
cargo clippy --workspace --all-targets -- -D warnings
cargo clippy -p oodwatch --all-targets --no-default-features -- -D warnings
phase "cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --quiet
phase "lean build (no default features)"
# Without the python and rerun features: no libpython, and a demo without its
# recording. Built before `cargo test`, whose build of the full binary comes last.
# In the test profile (optimised, as every test build): its demo then takes
# seconds instead of minutes, and the end-to-end tests below reuse its crates.
target_dir="${CARGO_TARGET_DIR:-target}"
cargo build --profile test --no-default-features --bin oodwatch
lean="$target_dir/oodwatch-lean"
cp "$target_dir/debug/oodwatch" "$lean"
if ldd "$lean" | grep -i python; then
    echo "$lean links libpython" >&2
    exit 1
fi
lean_out="$(mktemp -d)"
if ! "$lean" demo --out "$lean_out" --calibration-hours 0.5 --validation-hours 0.5 \
    >"$lean_out/demo.log" 2>&1; then
    cat "$lean_out/demo.log" >&2
    echo "$lean demo failed (outputs in $lean_out)" >&2
    exit 1
fi
for scenario in highway-to-intersection straight-deceptive straight-perturbed; do
    if [ ! -f "$lean_out/$scenario/result.json" ]; then
        echo "$lean demo wrote no $scenario/result.json (outputs in $lean_out)" >&2
        exit 1
    fi
done
if [ -n "$(find "$lean_out" -name '*.rrd*')" ]; then
    echo "$lean demo wrote a recording (outputs in $lean_out)" >&2
    exit 1
fi
if doctor="$("$lean" doctor 2>&1)" || ! grep -q 'without the `python` feature' <<<"$doctor"; then
    echo "$lean doctor should fail naming the python feature, got: $doctor" >&2
    exit 1
fi
rm -rf "$lean_out"
# The end-to-end tests of a build without the default features (compiled out of
# the default build).
cargo test -p oodwatch --no-default-features --test cli_features
phase "cargo test"
cargo test --workspace
phase "Python package (python/oodwatch): build, lints, pytest"
scripts/setup-python-package.sh
cargo fmt --manifest-path python/oodwatch/Cargo.toml -- --check
PYO3_PYTHON="$OODWATCH_VENV/bin/python" \
    cargo clippy --manifest-path python/oodwatch/Cargo.toml --all-targets -- -D warnings
# The comparisons with the command line run the binary `cargo test` just built.
OODWATCH_BIN="$PWD/$target_dir/debug/oodwatch" \
    "$OODWATCH_VENV/bin/python" -m pytest -q -rs python/oodwatch/tests
phase "a sharded batch on a one-node Slurm cluster (scripts/slurm-local.sh)"
if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
    echo "notice: not root on a Debian-like system: the Slurm test is skipped"
else
    status=0
    OODWATCH_BIN="$PWD/$target_dir/debug/oodwatch" scripts/slurm-local.sh || status=$?
    if [ "$status" -eq 3 ]; then
        echo "notice: Slurm cannot be installed here: the Slurm test is skipped"
    elif [ "$status" -ne 0 ]; then
        exit "$status"
    fi
fi
phase "all passed"
