"""Type stubs of the compiled module (see ``oodwatch``'s docstrings)."""

from typing import Literal, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

Kind = Literal["mix", "sinmix", "single", "robust", "zscore", "chisquare"]
Kappa = Union[float, str]
ArrayLike = npt.ArrayLike

class Gaussian:
    """A Gaussian law N(mean, sd²); ``ValueError`` unless finite with sd > 0."""

    def __init__(self, mean: float, sd: float) -> None: ...
    @property
    def mean(self) -> float: ...
    @property
    def sd(self) -> float: ...
    def pdf(self, x: float) -> float: ...

class BicRow(TypedDict):
    k: int
    log_likelihood: float
    bic: float
    converged: bool

class Mixture:
    """A Gaussian mixture of ``(weight, mean, sd)`` components, weights summing to 1."""

    def __init__(self, components: Sequence[tuple[float, float, float]]) -> None: ...
    @staticmethod
    def parse(spec: str) -> Mixture:
        """``normal:MEAN,SD`` or ``gmm:W,MEAN,SD;W,MEAN,SD[;...]``, as on the command line."""
    @property
    def components(self) -> list[tuple[float, float, float]]: ...
    @property
    def k(self) -> int: ...
    @property
    def mean(self) -> float: ...
    @property
    def sd(self) -> float: ...
    @property
    def spec(self) -> str:
        """The command line's spelling, for ``--pre`` and ``--post``."""
    @property
    def bic_table(self) -> Optional[list[BicRow]]:
        """The BIC of every K tried, for a mixture returned by ``fit``; else ``None``."""
    def pdf(self, x: float) -> float: ...

Model = Union[Gaussian, Mixture]

class Detector:
    """A quickest-change detector at a threshold; it keeps updating after an alarm."""

    def __init__(
        self,
        kind: Kind,
        *,
        pre: Model,
        post: Optional[Model] = None,
        threshold: float,
        kappa: Optional[Kappa] = None,
        window: Optional[int] = None,
        bins: Optional[int] = None,
    ) -> None: ...
    def update(self, x: float) -> bool:
        """Feeds one sample; whether the statistic is past the threshold now."""
    def run(self, values: ArrayLike) -> npt.NDArray[np.float64]:
        """The statistic after each sample, as ``update`` one by one would give."""
    def reset(self) -> None: ...
    @property
    def statistic(self) -> float: ...
    @property
    def drift_detected(self) -> bool:
        """Whether the last update alarmed."""
    @property
    def threshold(self) -> float: ...
    @property
    def kind(self) -> Kind: ...
    @property
    def skipped(self) -> int:
        """Non-finite samples ignored since the last reset."""
    @property
    def warm_up(self) -> int: ...

class Estimate(TypedDict):
    mean: float
    stderr: float
    censored: int
    trials: int

class Evaluation(TypedDict):
    detector: Kind
    threshold: float
    mtfa: Estimate
    wadd: Estimate

class Calibration(TypedDict):
    detector: Kind
    target: float
    threshold: float
    mtfa: Estimate

Law = Union[Gaussian, Mixture, ArrayLike]

def fit(
    values: ArrayLike, max_k: int = 4, *, restarts: Optional[int] = None, seed: Optional[int] = None
) -> Mixture: ...
def evaluate(
    kind: Kind,
    pre: Model,
    post: Optional[Model] = None,
    *,
    threshold: float,
    trials: int = 10000,
    seed: int = 42,
    max_len: int = 100000,
    actual_pre: Optional[Law] = None,
    actual_post: Optional[Law] = None,
    kappa: Optional[Kappa] = None,
    window: Optional[int] = None,
    bins: Optional[int] = None,
) -> Evaluation: ...
def calibrate(
    kind: Kind,
    pre: Model,
    post: Optional[Model] = None,
    *,
    mtfa: float,
    trials: int = 10000,
    seed: int = 42,
    max_len: int = 100000,
    actual_pre: Optional[Law] = None,
    kappa: Optional[Kappa] = None,
    window: Optional[int] = None,
    bins: Optional[int] = None,
) -> Calibration: ...
def moments(
    pre: Model,
    post: Model,
    *,
    actual_post: Optional[Model] = None,
    kappa: Optional[Kappa] = None,
) -> dict: ...
