#!/usr/bin/env bash
# oodwatch against what people would otherwise use, measured side by side in one
# run on the same inputs; prints one markdown table (also saved as OUT/table.md):
#   - detector updates per second on one 200,000-sample stream: CUSUM Single and
#     Mix, Z-score, Chi-square against River's PageHinkley and ADWIN and a
#     plain-Python CUSUM loop;
#   - delay at the same false-alarm rate, on the same streams, of CUSUM Mix and
#     Single against PageHinkley and ADWIN tuned by their own parameters;
#   - vehicle-steps per second on the same scenarios: native, SUMO (libsumo),
#     highway-env;
#   - monitor frames per second of the closed loops of `oodwatch run` per backend.
# See docs/comparison.md ("Compared with other tools"). Run by hand, not in CI: it
# installs python/bench-requirements.txt (River, pinned) into the .venv of
# scripts/setup-python.sh, and takes about half an hour (most of it the highway-env
# run's calibration).
#
# Usage: scripts/bench-compare.sh [OUT_DIR]   (default out/bench-compare)
set -euo pipefail
cd "$(dirname "$0")/.."

out="${1:-out/bench-compare}"
venv="${OODWATCH_VENV:-$PWD/.venv}"
scenario="intersection-ood"
step() { echo "bench-compare: $*" >&2; }

scripts/setup-python.sh >&2
scripts/setup-python-package.sh >&2
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-input \
    -r python/bench-requirements.txt
cargo build --quiet --release --bin oodwatch
cargo build --quiet --release -p stack --example compare_detectors
cargo build --quiet --release -p bridge --example backend_speed
mkdir -p "$out"

step "backends stepping (60 s of straight-id and intersection-ood each)"
target/release/examples/backend_speed 60 straight-id intersection-ood >"$out/backend_speed.txt"

for backend in native sumo highway-env; do
    step "oodwatch run $scenario --backend $backend"
    # A short system-level calibration: the row is the closed loops' speed, and 100 h
    # of SUMO or highway-env driving would take far longer than the rest together.
    if ! target/release/oodwatch run "$scenario" --backend "$backend" --calibration-runs 1 \
        --calibration-hours 1 --validation-hours 0.25 --no-plots --timings \
        --out "$out/run-$backend" >"$out/run-$backend.stdout" 2>"$out/run-$backend.txt"; then
        step "run on $backend failed (see $out/run-$backend.txt); its rows are left out"
    fi
done

# The detectors last, ours right before theirs, so that both are timed on a
# machine in the same state.
step "streams and oodwatch's detectors"
target/release/examples/compare_detectors "$out" >"$out/compare_detectors.txt"
step "River and plain Python, then the table"
"$venv/bin/python" scripts/bench_compare.py "$out" | tee "$out/table.md"
