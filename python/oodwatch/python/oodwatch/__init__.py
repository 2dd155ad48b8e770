"""oodwatch's quickest-change detectors for your own prediction-error streams.

Fit Gaussian mixtures to in-distribution errors (``fit``), build a CUSUM or a
baseline detector (``Detector``), calibrate its threshold to a mean time to false
alarm (``calibrate``), measure its delay (``evaluate``) and run it on a stream
(``Detector.update`` sample by sample, ``Detector.run`` on a whole array).

The numbers are those of the ``oodwatch`` command line for the same seeds: both
call the same Rust library.
"""

from ._oodwatch import (
    Detector,
    Gaussian,
    Mixture,
    __version__,
    calibrate,
    evaluate,
    fit,
    moments,
)

KINDS = ("mix", "sinmix", "single", "robust", "zscore", "chisquare")
"""The detector kinds ``Detector``, ``evaluate`` and ``calibrate`` accept."""

__all__ = [
    "Detector",
    "Gaussian",
    "KINDS",
    "Mixture",
    "__version__",
    "calibrate",
    "evaluate",
    "fit",
    "moments",
]
