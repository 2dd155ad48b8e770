"""Monitor your own model: fit the in-distribution errors, calibrate, watch a stream.

Replace the two arrays below with your predictor's errors (ADE in metres, say):
``validation`` from in-distribution validation data, ``stream`` as they arrive in
deployment. Here both are simulated so that the script runs as it is.
"""

import numpy as np

import oodwatch

rng = np.random.default_rng(0)
# In-distribution validation errors: mostly small, sometimes a lane change.
validation = np.abs(
    np.where(rng.random(20_000) < 0.8, rng.normal(0.4, 0.15, 20_000), rng.normal(1.2, 0.4, 20_000))
)
# Deployment: 3,000 in-distribution errors, then the predictor degrades.
stream = np.concatenate([validation[:3_000] * rng.uniform(0.9, 1.1, 3_000),
                         np.abs(rng.normal(1.6, 0.5, 500))])

# 1. The pre-change law f: a Gaussian mixture, K chosen by BIC.
f = oodwatch.fit(validation, max_k=4)
print(f"f = {f.spec}  (K = {f.k} of {len(f.bic_table)} tried)")

# 2. The assumed post-change law g: here f shifted by one standard deviation.
g = oodwatch.Mixture([(w, m + f.sd, s) for (w, m, s) in f.components])

# 3. The threshold for one false alarm per 10,000 samples, by Monte Carlo on the
#    validation errors themselves (resampled), not on the fitted model.
cal = oodwatch.calibrate("mix", f, g, mtfa=10_000, actual_pre=validation, trials=2_000)
print(f"threshold {cal['threshold']:.3f} (MTFA {cal['mtfa']['mean']:.0f} samples)")

# 4. Watch: the statistic after every sample, without a Python call per sample.
detector = oodwatch.Detector("mix", pre=f, post=g, threshold=cal["threshold"])
statistics = detector.run(stream)
alarms = np.flatnonzero(statistics >= detector.threshold)
first = int(alarms[0]) if alarms.size else None
print(f"first alarm at sample {first} (the change is at sample 3000)")
