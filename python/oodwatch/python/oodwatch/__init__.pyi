from ._oodwatch import (
    Detector as Detector,
    Gaussian as Gaussian,
    Mixture as Mixture,
    __version__ as __version__,
    calibrate as calibrate,
    evaluate as evaluate,
    fit as fit,
    moments as moments,
)

KINDS: tuple[str, ...]
