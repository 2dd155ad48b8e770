#!/usr/bin/env python3
"""oodwatch's Python package against River, side by side in one process.

Times `oodwatch.Detector(kind).run(array)` for CUSUM Single and Mix against River's
`PageHinkley.update` sample by sample, on the same 200,000 N(0.5, 0.2²) samples;
the fastest of five passes counts. Prints one line per detector.

Usage: .venv/bin/python scripts/bench_python.py   (after scripts/setup-python-package.sh
and `pip install -r python/bench-requirements.txt`)
"""

import time

import numpy as np
from river import drift

import oodwatch

PASSES = 5
N = 200_000


def best_ns_per_sample(run):
    best = float("inf")
    for _ in range(PASSES):
        started = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - started)
    return best * 1e9 / N


def main():
    x = np.random.default_rng(0).normal(0.5, 0.2, N)
    xs = x.tolist()
    f = oodwatch.Mixture([(0.7, 0.5, 0.2), (0.3, 1.0, 0.4)])
    g = oodwatch.Gaussian(2.0, 0.5)

    def page_hinkley():
        d = drift.PageHinkley(mode="up")
        for v in xs:
            d.update(v)
            _ = d.drift_detected

    river_ns = best_ns_per_sample(page_hinkley)
    for kind in ("single", "mix"):
        ours = best_ns_per_sample(
            lambda: oodwatch.Detector(kind, pre=f, post=g, threshold=1e300).run(x)
        )
        print(
            f"{kind:<6} Detector.run {ours:6.2f} ns/sample, River PageHinkley.update "
            f"{river_ns:6.0f} ns/sample: {river_ns / ours:5.0f}x"
        )


if __name__ == "__main__":
    main()
