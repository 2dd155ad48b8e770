#!/usr/bin/env python3
"""oodwatch's Python package against River, side by side in one process.

Times `oodwatch.Detector(kind).run(array)` for CUSUM Single and Mix against River's
`PageHinkley.update` sample by sample, on the same 200,000 N(0.5, 0.2²) samples.
The two are timed in turns, five rounds of one River pass and five passes of each
of ours, so that both see the machine in the same states; the fastest pass of
each counts. Prints one line per detector.

Usage: .venv/bin/python scripts/bench_python.py   (after scripts/setup-python-package.sh
and `pip install -r python/bench-requirements.txt`)
"""

import time

import numpy as np
from river import drift

import oodwatch

ROUNDS = 5
OURS_PER_ROUND = 5
N = 200_000


def seconds(run):
    started = time.perf_counter()
    run()
    return time.perf_counter() - started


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

    kinds = ("single", "mix")
    ours = {
        kind: (lambda kind=kind: oodwatch.Detector(kind, pre=f, post=g, threshold=1e300).run(x))
        for kind in kinds
    }
    river_best = float("inf")
    ours_best = dict.fromkeys(kinds, float("inf"))
    for _ in range(ROUNDS):
        river_best = min(river_best, seconds(page_hinkley))
        for kind in kinds:
            for _ in range(OURS_PER_ROUND):
                ours_best[kind] = min(ours_best[kind], seconds(ours[kind]))
    river_ns = river_best * 1e9 / N
    for kind in kinds:
        ns = ours_best[kind] * 1e9 / N
        print(
            f"{kind:<6} Detector.run {ns:6.2f} ns/sample, River PageHinkley.update "
            f"{river_ns:6.0f} ns/sample: {river_ns / ns:5.0f}x"
        )


if __name__ == "__main__":
    main()
