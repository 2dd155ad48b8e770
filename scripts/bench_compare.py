#!/usr/bin/env python3
"""The third-party half of `scripts/bench-compare.sh`, and its table.

Usage: bench_compare.py DIR

DIR holds what the Rust side wrote: `models.tsv`, `ours.tsv`, `speed.f64`,
`pre.f64`, `change-NAME.f64` (from `stack/examples/compare_detectors.rs`),
`backend_speed.txt` (from `bridge/examples/backend_speed.rs`) and `run-BACKEND.txt`
(the `--timings` line of `oodwatch run` on each backend). This script measures
River's PageHinkley and ADWIN and a plain-Python CUSUM loop on the same streams and
prints one markdown table comparing them with oodwatch.

Quality: River's detectors are calibrated on `pre.f64`, the same pre-change
streams oodwatch's MTFA is measured on, by their own parameters: for each point of
a small grid of the other parameters, the alarm parameter (PageHinkley's
threshold, ADWIN's delta) is bisected to its most sensitive value whose MTFA on
these streams is at least oodwatch's target; then the grid point with the smallest
mean delay on each change is kept.
"""

import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from river import drift

import oodwatch

# PageHinkley grid: delta in pre-change standard deviations, and the forgetting
# factor alpha (River's default 1 - 1e-4, and none). Mode "up": errors grow at an OOD.
PH_DELTAS_SD = (0.0, 0.1, 0.25, 0.5, 1.0)
PH_ALPHAS = (1 - 1e-4, 1.0)
# ADWIN grid: how often it checks for a cut (River's default 32, and every sample).
ADWIN_CLOCKS = (1, 32)
# Bisection steps on the alarm parameter once it is bracketed.
BISECTION_STEPS = 14
# Decades tried to bracket the alarm parameter.
BRACKET_STEPS = 40
# Timed passes over the speed stream; the fastest counts.
PASSES = 3


def read_tsv(path):
    return [line.rstrip("\n").split("\t") for line in path.read_text().splitlines() if line]


def read_streams(path, length):
    values = np.fromfile(path, dtype="<f8")
    return [values[i : i + length].tolist() for i in range(0, len(values), length)]


def mean_se(values):
    n = len(values)
    mean = statistics.fmean(values)
    sd = statistics.stdev(values) if n > 1 else 0.0
    return mean, sd / math.sqrt(n)


def first_alarm(detector, stream):
    """Index (from 1) of the first alarm, or None."""
    for i, x in enumerate(stream):
        detector.update(x)
        if detector.drift_detected:
            return i + 1
    return None


def mtfa_at_least(make, streams, target):
    """Whether the MTFA on `streams` is at least `target`; stops as soon as it knows."""
    need = target * len(streams)
    total = 0
    for s in streams:
        t = first_alarm(make(), s)
        total += len(s) if t is None else t
        if total >= need:
            return True
    return False


def mtfa(make, streams):
    times, censored = [], 0
    for s in streams:
        t = first_alarm(make(), s)
        if t is None:
            censored += 1
            t = len(s)
        times.append(t)
    mean, se = mean_se(times)
    return mean, se, censored


def delays(make, streams, change_at):
    """Delays of the streams without an alarm before the change; false alarms; misses."""
    out, false_alarms, censored = [], 0, 0
    for s in streams:
        t = first_alarm(make(), s)
        if t is None:
            censored += 1
            out.append(len(s) + 1 - change_at)
        elif t < change_at:
            false_alarms += 1
        else:
            out.append(t + 1 - change_at)
    mean, se = mean_se(out)
    return mean, se, false_alarms, censored


def calibrate(make_at, streams, target, start, grow):
    """Smallest parameter p on the `grow` side of `start` with MTFA(p) >= target.

    `make_at(p)` builds a detector; MTFA is non-decreasing as `grow` moves p.
    The search is in log space: `grow(p)` multiplies or divides by ten.
    """
    ok = lambda p: mtfa_at_least(lambda: make_at(p), streams, target)
    lo, hi = start, start
    if ok(start):
        lo = grow(start, -1)
        for _ in range(BRACKET_STEPS):
            if not ok(lo):
                break
            hi, lo = lo, grow(lo, -1)
        else:
            raise RuntimeError(f"every parameter down to {lo:g} keeps the MTFA above {target}")
    else:
        hi = grow(start, 1)
        for _ in range(BRACKET_STEPS):
            if ok(hi):
                break
            lo, hi = hi, grow(hi, 1)
        else:
            raise RuntimeError(f"no parameter up to {hi:g} reaches an MTFA of {target}")
    # MTFA(lo) < target <= MTFA(hi); bisect geometrically.
    for _ in range(BISECTION_STEPS):
        mid = math.sqrt(lo * hi) if lo > 0 else hi / 2
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return hi


def tune(name, configs, pre, changes, change_at, target):
    """Calibrates every config; keeps, per change, the one with the smallest delay."""
    best = {}
    for label, make_at, start, grow in configs:
        started = time.perf_counter()
        p = calibrate(make_at, pre, target, start, grow)
        make = lambda p=p, make_at=make_at: make_at(p)
        fa = mtfa(make, pre)
        for change, streams in changes.items():
            d = delays(make, streams, change_at)
            if change not in best or d[0] < best[change][2][0]:
                best[change] = (label.format(p=p), fa, d)
        print(
            f"  {name} {label.format(p=p)}: MTFA {fa[0]:.0f} "
            f"({time.perf_counter() - started:.0f} s)",
            file=sys.stderr,
        )
    return best


def ns_per_update(make, xs):
    best = math.inf
    for _ in range(PASSES):
        d = make()
        alarms = 0
        started = time.perf_counter()
        for x in xs:
            d.update(x)
            if d.drift_detected:
                alarms += 1
        best = min(best, time.perf_counter() - started)
    return best * 1e9 / len(xs)


def ns_per_python_cusum(xs, a, b, c, h):
    """The Gaussian log-likelihood-ratio CUSUM as a plain Python loop."""
    best = math.inf
    for _ in range(PASSES):
        w, alarms = 0.0, 0
        started = time.perf_counter()
        for x in xs:
            w = max(0.0, w + (a * x + b) * x + c)
            if w >= h:
                alarms += 1
        best = min(best, time.perf_counter() - started)
    return best * 1e9 / len(xs)


def ns_per_run(make, xs):
    """oodwatch's Python package: one `Detector.run` over the whole array."""
    best = math.inf
    for _ in range(PASSES):
        d = make()
        started = time.perf_counter()
        d.run(xs)
        best = min(best, time.perf_counter() - started)
    return best * 1e9 / len(xs)


def mixture(parts):
    return oodwatch.Mixture([tuple(float(v) for v in c.split(",")) for c in parts.split(";")])


def backend_speeds(path):
    """{(scenario, backend): (vehicles per frame, vehicle-steps/s)}"""
    out = {}
    for line in path.read_text().splitlines()[1:]:
        f = line.split()
        if len(f) == 7:
            out[(f[0], f[1])] = (float(f[3]), float(f[6]))
    return out


def run_fps(path):
    """(frames per second of the closed loops, their frames, whole command s) of a run."""
    for line in path.read_text().splitlines():
        if line.startswith("timings:"):
            f = dict(kv.split("=") for kv in line.split()[1:])
            return float(f["loop_fps"]), int(f["loop_frames"]), float(f["total_s"])
    return None


def fmt_rate(per_s):
    for unit, scale in (("G", 1e9), ("M", 1e6), ("k", 1e3)):
        if per_s >= scale:
            return f"{per_s / scale:.3g}{unit}"
    return f"{per_s:.3g}"


def main():
    out = Path(sys.argv[1])
    rows = read_tsv(out / "models.tsv")
    models = {r[0]: r[1:] for r in rows}
    target = float(models["mtfa_target"][0])
    change_at = int(models["change_at"][0])
    pre_len = int(models["pre_streams"][1])
    pre_sd = float(models["pre"][3])
    changes = [r[1] for r in rows if r[0] == "change_streams"]
    change_len = {r[1]: int(r[3]) for r in rows if r[0] == "change_streams"}
    single_llr = {r[1]: [float(v) for v in r[2:]] for r in rows if r[0] == "single_llr"}
    ours = {(r[0], r[1]): [float(v) for v in r[2:]] for r in read_tsv(out / "ours.tsv")}

    # Speed first, right after the Rust side timed oodwatch's detectors.
    first = changes[0]
    speed = np.fromfile(out / "speed.f64", dtype="<f8").tolist()
    # River's detectors with their default parameters, the fastest: ADWIN checks for
    # a cut every 32 samples, PageHinkley's threshold of 50 alarms (and resets) rarely.
    their_ns = {
        "River PageHinkley": ns_per_update(lambda: drift.PageHinkley(mode="up"), speed),
        "River ADWIN": ns_per_update(drift.ADWIN, speed),
    }
    a, b, c, h = single_llr[first]
    their_ns["plain-Python CUSUM loop"] = ns_per_python_cusum(speed, a, b, c, h)

    # oodwatch's Python package on the same stream, as a NumPy array, against River's
    # per-sample updates (the same PageHinkley time as above).
    f = mixture(models["pre"][4])
    g = mixture(next(r[5] for r in rows if r[0] == "post" and r[1] == first))
    speed_array = np.asarray(speed)
    python_ns = {
        kind: ns_per_run(
            lambda kind=kind: oodwatch.Detector(kind, pre=f, post=g, threshold=1e300), speed_array
        )
        for kind in ("single", "mix")
    }

    pre = read_streams(out / "pre.f64", pre_len)
    change_streams = {c: read_streams(out / f"change-{c}.f64", change_len[c]) for c in changes}
    print(
        f"quality: {len(pre)} pre-change streams of {pre_len} samples; per change "
        f"{len(next(iter(change_streams.values())))} streams, change at sample {change_at}",
        file=sys.stderr,
    )

    ph_configs = [
        (
            f"threshold {{p:.4g}}, delta {d:g} sd, alpha {al:g}",
            lambda p, d=d, al=al: drift.PageHinkley(delta=d * pre_sd, threshold=p, alpha=al, mode="up"),
            1.0,
            lambda p, s: p * 10.0**s,
        )
        for d in PH_DELTAS_SD
        for al in PH_ALPHAS
    ]
    adwin_configs = [
        (
            f"delta {{p:.4g}}, clock {c}",
            lambda p, c=c: drift.ADWIN(delta=p, clock=c),
            0.002,
            lambda p, s: p / 10.0**s,
        )
        for c in ADWIN_CLOCKS
    ]
    theirs = {
        "River PageHinkley": tune("PageHinkley", ph_configs, pre, change_streams, change_at, target),
        "River ADWIN": tune("ADWIN", adwin_configs, pre, change_streams, change_at, target),
    }

    table = [
        "| part | measure | oodwatch | other | oodwatch's advantage | target | met |",
        "|---|---|---|---|---|---|---|",
    ]
    names = {"single": "CUSUM Single", "mix": "CUSUM Mix", "zscore": "Z-score (w = 30)", "chisquare": "Chi-square (w = 30)"}
    for kind, label in names.items():
        ns = ours[(first, kind)][-1]
        for other, ons in their_ns.items():
            ratio = ons / ns
            want = other == "River PageHinkley"
            table.append(
                f"| detector updates/s | {label} vs {other} | {fmt_rate(1e9 / ns)} | "
                f"{fmt_rate(1e9 / ons)} | {ratio:.0f}× | {'≥ 200×' if want else '–'} | "
                f"{('yes' if ratio >= 200 else 'no') if want else '–'} |"
            )
    ph = their_ns["River PageHinkley"]
    for kind, want in (("single", 500), ("mix", 50)):
        ns = python_ns[kind]
        ratio = ph / ns
        table.append(
            f"| detector updates/s, from Python | oodwatch.Detector('{kind}').run(array) vs River "
            f"PageHinkley.update | {fmt_rate(1e9 / ns)} | {fmt_rate(1e9 / ph)} | {ratio:.0f}× | "
            f"≥ {want}× | {'yes' if ratio >= want else 'no'} |"
        )
    for change in changes:
        for kind in ("mix", "single"):
            o = ours[(change, kind)]
            for other, best in theirs.items():
                params, fa, d = best[change]
                table.append(
                    f"| delay at MTFA ≈ {target:.0f}, {change} | {names[kind]} vs {other} ({params}) | "
                    f"{o[4]:.2f} ± {o[5]:.2f} (MTFA {o[1]:.0f} ± {o[2]:.0f}; {o[6]:.0f} early) | "
                    f"{d[0]:.2f} ± {d[1]:.2f} (MTFA {fa[0]:.0f} ± {fa[1]:.0f}; {d[2]} early) | "
                    f"{d[0] / o[4]:.2f}× shorter | – | – |"
                )
    path = out / "backend_speed.txt"
    speeds = backend_speeds(path) if path.exists() else {}
    for scenario in sorted({s for s, _ in speeds}):
        native = speeds.get((scenario, "native"))
        for other, want in (("sumo", 30), ("highway-env", 1000)):
            theirs_v = speeds.get((scenario, other))
            if native and theirs_v:
                ratio = native[1] / theirs_v[1]
                table.append(
                    f"| vehicle-steps/s, {scenario} | native ({native[0]:.0f} vehicles) vs "
                    f"{other} ({theirs_v[0]:.0f}) | {fmt_rate(native[1])} | {fmt_rate(theirs_v[1])} | "
                    f"{ratio:.0f}× | ≥ {want}× | {'yes' if ratio >= want else 'no'} |"
                )
    fps = {}
    for backend in ("native", "sumo", "highway-env"):
        p = out / f"run-{backend}.txt"
        if p.exists() and (r := run_fps(p)):
            fps[backend] = r
    if "native" in fps:
        for other in ("sumo", "highway-env"):
            if other in fps:
                n, o = fps["native"], fps[other]
                table.append(
                    f"| `oodwatch run` frames/s (closed loops) | native vs {other} | {n[0]:.0f} "
                    f"(run {n[2]:.1f} s) | {o[0]:.0f} (run {o[2]:.1f} s) | {n[0] / o[0]:.0f}× | – | – |"
                )
    print("\n".join(table))


if __name__ == "__main__":
    main()
