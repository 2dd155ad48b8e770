#!/usr/bin/env bash
# Batches at scale, timed with the release build:
#   1. planning and summarising RUNS finished runs (copies of one real result);
#   2. shards: N shards as N processes with --jobs 1 against one process with
#      --jobs 1, on the same batch (side by side, in one invocation);
#   3. a native sweep of SWEEP_RUNS runs with the default calibration.
#
#   scripts/bench-batch.sh [summary|shards|sweep|all]
#
# RUNS (default 100000), SHARDS (default: the cores), SHARD_SEEDS (default 60)
# and SWEEP_SEEDS (default 1000, times 10 takeover times) set the sizes. Outputs
# go to a temporary folder that is removed at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
BIN=${OODWATCH_BIN:-target/release/oodwatch}
[[ -x "$BIN" ]] || cargo build --release --quiet
BIN=$(realpath "$BIN")
WORK=$(mktemp -d /tmp/oodwatch-bench-batch.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
export OODWATCH_CACHE_DIR=""
seconds() { python3 -c 'import sys,time; print(f"{time.time()-float(sys.argv[1]):.1f}")' "$1"; }
now() { python3 -c 'import time; print(time.time())'; }

fast_batch() { # scenarios seeds-count extra-lines
    cat <<TOML
[batch]
scenarios = [$1]
seeds = { first = 1, count = $2 }
handover = ["mix"]
calibration_runs = 1
calibration_hours = 0.5
validation_hours = 0.5
trials = 200
$3
TOML
}

if [[ $what == summary || $what == all ]]; then
    RUNS=${RUNS:-100000}
    fast_batch '"straight-deceptive"' 1 "" >"$WORK/one.toml"
    "$BIN" batch "$WORK/one.toml" --out "$WORK/big" -q --jobs 1 >/dev/null
    python3 - "$WORK/big/runs/straight-deceptive/cv/mix" "$RUNS" <<'PY'
import os, sys
base, runs = sys.argv[1], int(sys.argv[2])
text = open(f"{base}/seed-1/result.json").read()
for s in range(2, runs + 1):
    os.makedirs(f"{base}/seed-{s}", exist_ok=True)
    with open(f"{base}/seed-{s}/result.json", "w") as f:
        f.write(text.replace('"seed": 1,', f'"seed": {s},', 1))
PY
    fast_batch '"straight-deceptive"' "$RUNS" "" >"$WORK/big.toml"
    sync
    t=$(now)
    "$BIN" batch "$WORK/big.toml" --out "$WORK/big" --resume -q >/dev/null
    echo "summary: planning and summarising $RUNS finished runs: $(seconds "$t") s ($(wc -l <"$WORK/big/runs.csv") lines of runs.csv)"
    rm -rf "$WORK/big"
fi

if [[ $what == shards || $what == all ]]; then
    SHARDS=${SHARDS:-$(nproc)}
    SHARD_SEEDS=${SHARD_SEEDS:-60}
    fast_batch '"straight-deceptive", "straight-perturbed"' "$SHARD_SEEDS" "" >"$WORK/shards.toml"
    runs=$((2 * SHARD_SEEDS))
    t=$(now)
    "$BIN" batch "$WORK/shards.toml" --out "$WORK/one" --jobs 1 -q >/dev/null
    one=$(seconds "$t")
    t=$(now)
    for k in $(seq "$SHARDS"); do
        "$BIN" batch "$WORK/shards.toml" --out "$WORK/sharded" --jobs 1 --shard "$k/$SHARDS" -q >/dev/null &
    done
    wait
    "$BIN" batch "$WORK/shards.toml" --out "$WORK/sharded" --resume -q >/dev/null
    sharded=$(seconds "$t")
    same=$(diff -rq "$WORK/one" "$WORK/sharded" >/dev/null && echo "identical" || echo "DIFFERENT")
    python3 - "$one" "$sharded" "$SHARDS" "$runs" "$same" <<'PY'
import sys
one, sharded, n, runs, same = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
print(f"shards: {runs} runs in 2 groups: one process (--jobs 1) {one:.1f} s; {n} shards "
      f"(--jobs 1 each) then --resume {sharded:.1f} s = {sharded / (one / n):.2f} x (one process / {n}); "
      f"results {same}")
PY
fi

if [[ $what == sweep || $what == all ]]; then
    SWEEP_SEEDS=${SWEEP_SEEDS:-1000}
    cat >"$WORK/sweep.toml" <<TOML
[batch]
scenarios = ["straight-deceptive"]
seeds = { first = 1, count = $SWEEP_SEEDS }
handover = ["mix"]

[sweep]
takeover_s = { from = 0.5, to = 5.0, step = 0.5 }
TOML
    t=$(now)
    "$BIN" batch "$WORK/sweep.toml" --out "$WORK/sweep" -q >/dev/null
    echo "sweep: $((10 * SWEEP_SEEDS)) native runs (10 takeover times, default calibration) on $(nproc) cores: $(seconds "$t") s"
fi
