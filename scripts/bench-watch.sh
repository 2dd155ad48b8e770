#!/usr/bin/env bash
# Lines per second of `oodwatch watch`, from a file and from stdin, for CUSUM
# Single and Mix: 10 million errors, one per line (90 MB, written once to OUT).
# Prints one line per case. Run by hand (release build, about a minute).
#
# Usage: scripts/bench-watch.sh [OUT_DIR]   (default out/bench-watch)
set -euo pipefail
cd "$(dirname "$0")/.."

out="${1:-out/bench-watch}"
lines=10000000
mkdir -p "$out"
cargo build --quiet --release --bin oodwatch
bin=target/release/oodwatch
input="$out/errors.txt"
if [ ! -f "$input" ]; then
    python3 -c "
import random, sys
r = random.Random(2)
with open(sys.argv[1], 'w') as f:
    for _ in range($lines // 100000):
        f.write(''.join(f'{abs(r.gauss(0.5, 0.2)):.6f}\n' for _ in range(100000)))
" "$input"
fi
models=(--pre "gmm:0.8,0.4,0.15;0.2,1.2,0.4" --post normal:2,0.5 --threshold 1e9)
for detector in single mix; do
    for source in file stdin; do
        start=$(date +%s.%N)
        if [ "$source" = file ]; then
            "$bin" -q watch --input "$input" --detector "$detector" "${models[@]}" >/dev/null
        else
            "$bin" -q watch --input - --detector "$detector" "${models[@]}" <"$input" >/dev/null
        fi
        end=$(date +%s.%N)
        python3 -c "import sys; s = float(sys.argv[2]) - float(sys.argv[1]); print(f'watch {sys.argv[3]:<6} from {sys.argv[4]:<5}: {$lines / s / 1e6:.2f} M lines/s ({s:.2f} s for $lines lines)')" \
            "$start" "$end" "$detector" "$source"
    done
done
