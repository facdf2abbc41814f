"""Confidence intervals and paired tests for Monte-Carlo metrics.

The metrics of :func:`fsapio.compare` and of sweeps are small samples (tens of runs)
of skewed quantities: conflicts and collisions are counts, mostly zero. The Student-t
interval ``x̄ ± t_{(1+c)/2, n−1} · s / √n`` assumes a roughly normal mean and can
reach below zero for a non-negative count; the default here is therefore the
bias-corrected and accelerated (BCa) bootstrap of the mean
(:func:`scipy.stats.bootstrap`, Efron 1987), with a fixed seed so that every table is
reproducible bit for bit. The t interval stays available as ``interval="t"``.

Controllers of one comparison fly the same seeds, so their runs pair up.
:func:`paired` compares a controller with a baseline on the shared seeds: the mean
of the differences ``d_k = a_k − b_k`` with its bootstrap CI, and the two-sided
Wilcoxon signed-rank p-value (:func:`scipy.stats.wilcoxon`; zero differences dropped,
exact distribution for small samples without ties, the normal approximation
otherwise).

Degenerate samples get no interval rather than a false "± 0": with fewer than 2
values, or when every value is the same (an all-zero count), ``low`` and ``high`` are
NaN; with no non-zero difference the Wilcoxon p-value is NaN. Tables print NaN as
``n/a``, JSON as ``null``, CSV as ``nan``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio._uninterrupted import uninterrupted

#: The interval methods: ``"bca"`` (default, BCa bootstrap), ``"percentile"``
#: (percentile bootstrap) and ``"t"`` (Student t).
INTERVAL_METHODS: tuple[str, ...] = ("bca", "percentile", "t")

#: Bootstrap resamples (scipy's default).
N_RESAMPLES = 9999

#: The seed of every bootstrap: tables are deterministic.
BOOTSTRAP_SEED = 0


@dataclass(frozen=True)
class Interval:
    """A sample's mean and its confidence interval ``[low, high]`` (the sample's
    units); ``n`` values; ``method`` one of :data:`INTERVAL_METHODS`; ``low`` and
    ``high`` are NaN for a degenerate sample (see the module docs)."""

    mean: float
    low: float
    high: float
    n: int
    method: str
    confidence: float = 0.95

    @property
    def defined(self) -> bool:
        """Whether the interval exists (not a degenerate sample)."""
        return not (math.isnan(self.low) or math.isnan(self.high))

    def format(self, digits: int = 4) -> str:
        """``mean [low, high]``, or ``mean (n/a)`` for a degenerate sample, ``n/a``
        for an empty one."""
        if math.isnan(self.mean):
            return "n/a"
        if not self.defined:
            return f"{self.mean:.{digits}g} (n/a)"
        return f"{self.mean:.{digits}g} [{self.low:.{digits}g}, {self.high:.{digits}g}]"


@dataclass(frozen=True)
class PairedTest:
    """A controller against a baseline on ``n`` shared seeds: ``difference`` the mean
    of ``a − b`` (the metric's units) with its CI ``[low, high]``, and ``p_value`` the
    two-sided Wilcoxon signed-rank p-value (NaN when no pair differs)."""

    difference: float
    low: float
    high: float
    p_value: float
    n: int
    method: str
    confidence: float = 0.95


def _check(method: str, confidence: float) -> None:
    if method not in INTERVAL_METHODS:
        raise ValueError(f"interval must be one of {', '.join(INTERVAL_METHODS)}; got {method!r}")
    if isinstance(confidence, bool) or not 0.0 < float(confidence) < 1.0:
        raise ValueError(f"confidence must be in (0, 1); got {confidence!r}")


def _sample(values: ArrayLike, name: str) -> NDArray[np.float64]:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional; got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite; got {array[~np.isfinite(array)][0]!r}")
    return array


def t_critical(df: int, confidence: float = 0.95) -> float:
    """The two-sided Student-t critical value ``t_{(1+c)/2, df}``; e.g. 2.093 for df
    19 at c = 0.95."""
    with uninterrupted():
        from scipy.stats import t

    return float(t.ppf(0.5 + confidence / 2.0, df))


def mean_interval(
    values: ArrayLike,
    interval: str = "bca",
    confidence: float = 0.95,
    *,
    n_resamples: int = N_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> Interval:
    """The mean of ``values`` and its ``confidence`` interval by ``interval`` (see
    :data:`INTERVAL_METHODS`); bootstrap intervals are seeded (``seed``) and so
    deterministic. Degenerate samples give NaN bounds (module docs)."""
    _check(interval, confidence)
    array = _sample(values, "values")
    n = len(array)
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0, interval, confidence)
    mean = float(array.mean())
    if n < 2 or np.all(array == array[0]):
        return Interval(mean, math.nan, math.nan, n, interval, confidence)
    if interval == "t":
        half = t_critical(n - 1, confidence) * float(array.std(ddof=1)) / math.sqrt(n)
        return Interval(mean, mean - half, mean + half, n, interval, confidence)
    low, high = _bootstrap(array, interval, confidence, n_resamples, seed)
    return Interval(mean, low, high, n, interval, confidence)


def _bootstrap(
    array: NDArray[np.float64], method: str, confidence: float, n_resamples: int, seed: int
) -> tuple[float, float]:
    with uninterrupted():
        from scipy.stats import bootstrap

    with warnings.catch_warnings():
        # A bootstrap distribution with (almost) no spread: BCa is undefined and scipy
        # warns and returns NaN, which is the answer reported.
        warnings.simplefilter("ignore", RuntimeWarning)
        warnings.filterwarnings("ignore", message=".*degenerate.*")
        result = bootstrap(
            (array,),
            np.mean,
            confidence_level=confidence,
            n_resamples=n_resamples,
            method="BCa" if method == "bca" else "percentile",
            vectorized=True,
            rng=np.random.default_rng(seed),
        )
    low, high = float(result.confidence_interval.low), float(result.confidence_interval.high)
    return low, high


def paired(
    values: ArrayLike,
    baseline: ArrayLike,
    interval: str = "bca",
    confidence: float = 0.95,
    *,
    n_resamples: int = N_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> PairedTest:
    """``values`` against ``baseline``, element k of each from the same seed: the mean
    difference ``values − baseline`` with its CI (:func:`mean_interval` of the
    differences) and the Wilcoxon signed-rank p-value (module docs)."""
    a = _sample(values, "values")
    b = _sample(baseline, "baseline")
    if a.shape != b.shape:
        raise ValueError(
            f"values and baseline must pair up seed by seed; got {len(a)} and {len(b)} values"
        )
    differences = a - b
    ci = mean_interval(differences, interval, confidence, n_resamples=n_resamples, seed=seed)
    return PairedTest(
        ci.mean, ci.low, ci.high, wilcoxon_p(differences), len(a), interval, confidence
    )


def wilcoxon_p(differences: ArrayLike) -> float:
    """The two-sided Wilcoxon signed-rank p-value of paired ``differences`` (zeros
    dropped); NaN when none is non-zero."""
    with uninterrupted():
        from scipy.stats import wilcoxon

    d = _sample(differences, "differences")
    if not np.any(d != 0.0):
        return math.nan
    with warnings.catch_warnings():
        # scipy warns that few non-zero differences make the normal approximation
        # coarse; the p-value is still the one scipy defines.
        warnings.simplefilter("ignore", UserWarning)
        return float(wilcoxon(d, zero_method="wilcox", alternative="two-sided").pvalue)


def nan_to_none(value: float) -> float | None:
    """``None`` for NaN (JSON has no NaN), the value otherwise."""
    return None if isinstance(value, float) and math.isnan(value) else value


def format_p(p: float) -> str:
    """A p-value for a table: ``n/a`` for NaN, ``<0.001`` below 0.001, else 3 digits."""
    if math.isnan(p):
        return "n/a"
    return "<0.001" if p < 0.001 else f"{p:.3f}"
