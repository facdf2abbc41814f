"""Confidence intervals and paired tests for Monte-Carlo metrics.

The metrics of [`fsapio.compare`][fsapio.compare] and of sweeps are small samples (tens of runs)
of skewed quantities: conflicts and collisions are counts, mostly zero. The Student-t
interval ``x̄ ± t_{(1+c)/2, n−1} · s / √n`` assumes a roughly normal mean and can
reach below zero for a non-negative count; the default here is therefore the
bias-corrected and accelerated (BCa) bootstrap of the mean
(``scipy.stats.bootstrap``, Efron 1987), with a fixed seed so that every table is
reproducible bit for bit. The t interval stays available as ``interval="t"``.

Controllers of one comparison fly the same seeds, so their runs pair up.
[`paired`][fsapio.statistics.paired] compares a controller with a baseline on the shared seeds: the
mean of the differences ``d_k = a_k − b_k`` with its bootstrap CI, and the two-sided Wilcoxon
signed-rank p-value (``scipy.stats.wilcoxon``; zero differences dropped, exact distribution for
small samples without ties, the normal approximation otherwise).

Degenerate samples get no interval rather than a false "± 0": with fewer than 2
values, or when every value is the same (an all-zero count), ``low`` and ``high`` are
NaN; with no non-zero difference the Wilcoxon p-value is NaN. Tables print NaN as
``n/a`` with the reason (``1 run``, ``no spread``, ``n < 6``), JSON as ``null``, CSV
as ``nan``.

**Small samples.** A bootstrap interval of the mean never leaves the sample's range
``[min, max]`` (every resampled mean lies in it); at n = 2 the 95% BCa or percentile
interval *is* the range of the two runs. The range holds the population median with
probability ``1 − 2^(1−n)`` only (each value falls on either side of it with
probability ½), so below [`min_bootstrap_runs`][fsapio.statistics.min_bootstrap_runs] ``= ⌈1 +
log₂(1/(1 − c))⌉`` runs (6 at c = 0.95, 8 at 0.99) a bootstrap interval cannot reach its confidence
even for a symmetric distribution: it is reported as n/a (note ``n < 6``). The Student-t interval is
exact for normal runs at any n ≥ 2 and stays reported (wide: t₀.₉₇₅,₁ = 12.7). From that n on, a
bootstrap interval is still approximate (BCa undercovers a little at n = 25; tested).

A Wilcoxon p-value is never below its **floor**, the p-value of the most extreme
signs the non-zero differences could have (all one way): ``2/2^n`` for the exact test
(n non-zero differences, no ties: 0.5 at n = 2, 0.0625 at n = 5, 0.002 at n = 10),
computed by scipy for the normal approximation. [`PairedTest`][fsapio.statistics.PairedTest] reports
it (``p_floor``); tables mark a p-value at its floor, and a floor above ``1 − c`` means no result of
this many runs could be significant at that level.

**Several metrics.** Each metric's test is one hypothesis; the chance that one of
m true nulls gives p < α grows to about m·α. [`holm`][fsapio.statistics.holm] adjusts p-values for
the family (Holm 1979, step-down: never below the raw p-value, never above 1, and rejecting at α
exactly the hypotheses Holm's procedure rejects); a [`Comparison`][fsapio.Comparison] reports both,
the family being the metrics tested for one controller against the baseline.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio._fsapio import InvalidArgumentError
from fsapio._uninterrupted import uninterrupted

INTERVAL_METHODS: tuple[str, ...] = ("bca", "percentile", "t")
"""The interval methods: ``"bca"`` (default, BCa bootstrap), ``"percentile"``
(percentile bootstrap) and ``"t"`` (Student t)."""

N_RESAMPLES = 9999
"""Bootstrap resamples (scipy's default)."""

BOOTSTRAP_SEED = 0
"""The seed of every bootstrap: tables are deterministic."""

#: Resampled values drawn at once by a bootstrap (resamples × n): 32 MB of floats.
BOOTSTRAP_BATCH_VALUES = 1 << 22


@dataclass(frozen=True)
class Interval:
    """A sample's mean and its confidence interval ``[low, high]`` (the sample's units).

    ``low`` and ``high`` are NaN for a degenerate sample (see the module docs).

    Parameters
    ----------
    mean
        The sample's mean.
    low
        The interval's lower bound (NaN: none).
    high
        The interval's upper bound (NaN: none).
    n
        The number of values.
    method
        One of [`INTERVAL_METHODS`][fsapio.statistics.INTERVAL_METHODS].
    confidence
        The confidence level.
    note
        Why there is no interval ([`note`][fsapio.statistics.Interval.note]).
    """

    mean: float
    low: float
    high: float
    n: int
    method: str
    confidence: float = 0.95
    note: str = ""
    """Why there is no interval: ``"no runs"``, ``"1 run"``, ``"no spread"`` (every
    value the same) or ``"n < K"`` (a bootstrap of fewer than
    [`min_bootstrap_runs`][fsapio.statistics.min_bootstrap_runs] values); empty when there is one.
    """

    @property
    def defined(self) -> bool:
        """Whether the interval exists (not a degenerate sample)."""
        return not (math.isnan(self.low) or math.isnan(self.high))

    def format(self, digits: int = 4) -> str:
        """``mean [low, high]``, or ``mean (note)`` without an interval (``0 (no spread)``,
        ``3 (1 run)``, ``1.2 (n < 6)``), ``n/a`` for an empty sample.

        Parameters
        ----------
        digits
            Significant digits.

        Returns
        -------
        str
            The text.
        """
        if math.isnan(self.mean):
            return "n/a"
        if not self.defined:
            return f"{self.mean:.{digits}g} ({self.note or 'n/a'})"
        return f"{self.mean:.{digits}g} [{self.low:.{digits}g}, {self.high:.{digits}g}]"


@dataclass(frozen=True)
class PairedTest:
    """A controller against a baseline on ``n`` shared seeds.

    Parameters
    ----------
    difference
        The mean of ``a − b`` (the metric's units).
    low
        The lower bound of its confidence interval.
    high
        The upper bound of its confidence interval.
    p_value
        The two-sided Wilcoxon signed-rank p-value (NaN when no pair differs).
    n
        The number of pairs.
    method
        The interval method (one of [`INTERVAL_METHODS`][fsapio.statistics.INTERVAL_METHODS]).
    confidence
        The confidence level.
    p_floor
        The smallest p-value the test can give ([`p_floor`][fsapio.statistics.PairedTest.p_floor]).
    n_nonzero
        The pairs that differ.
    note
        Why the difference has no interval.
    p_holm
        The Holm-adjusted p-value ([`p_holm`][fsapio.statistics.PairedTest.p_holm]).
    """

    difference: float
    low: float
    high: float
    p_value: float
    n: int
    method: str
    confidence: float = 0.95
    p_floor: float = math.nan
    """The smallest p-value the test can give with these differences' magnitudes (every
    sign one way): ``2/2^n_nonzero`` for the exact test; NaN when none differs."""
    n_nonzero: int = 0
    """The pairs that differ (the Wilcoxon test drops zero differences)."""
    note: str = ""
    """Why the difference has no interval (see [`Interval.note`][fsapio.statistics.Interval.note]).
    """
    p_holm: float = math.nan
    """The p-value adjusted by [`holm`][fsapio.statistics.holm] over the family it was tested in
    (set by [`Comparison`][fsapio.Comparison]; NaN outside one)."""

    @property
    def at_floor(self) -> bool:
        """Whether the p-value is the smallest these runs can give (module docs)."""
        return not math.isnan(self.p_value) and self.p_value <= self.p_floor * (1 + 1e-9)


def _check(method: str, confidence: float) -> None:
    if method not in INTERVAL_METHODS:
        raise InvalidArgumentError(
            f"interval must be one of {', '.join(INTERVAL_METHODS)}; got {method!r}"
        )
    if isinstance(confidence, bool) or not 0.0 < float(confidence) < 1.0:
        raise InvalidArgumentError(f"confidence must be in (0, 1); got {confidence!r}")


def _sample(values: ArrayLike, name: str) -> NDArray[np.float64]:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise InvalidArgumentError(f"{name} must be one-dimensional; got shape {array.shape}")
    if not np.isfinite(array).all():
        raise InvalidArgumentError(f"{name} must be finite; got {array[~np.isfinite(array)][0]!r}")
    return array


def min_bootstrap_runs(confidence: float = 0.95) -> int:
    """The fewest values a bootstrap interval at ``confidence`` is reported for:
    ``⌈1 + log₂(1/(1 − c))⌉`` (6 at 0.95, 8 at 0.99; module docs, "Small samples").

    Parameters
    ----------
    confidence
        c, in (0, 1).

    Returns
    -------
    int
        The number of values.

    Examples
    --------
    >>> from fsapio.statistics import min_bootstrap_runs
    >>> min_bootstrap_runs(0.95), min_bootstrap_runs(0.99)
    (6, 8)
    """
    _check("bca", confidence)
    return max(2, math.ceil(1.0 + math.log2(1.0 / (1.0 - float(confidence))) - 1e-9))


def t_critical(df: int, confidence: float = 0.95) -> float:
    """The two-sided Student-t critical value ``t_{(1+c)/2, df}``.

    Parameters
    ----------
    df
        Degrees of freedom, ≥ 1.
    confidence
        c, in (0, 1).

    Returns
    -------
    float
        The critical value.

    Examples
    --------
    >>> from fsapio.statistics import t_critical
    >>> round(t_critical(19), 3)
    2.093
    """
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
    """The mean of ``values`` and its ``confidence`` interval by ``interval``.

    Bootstrap intervals are seeded (``seed``) and so deterministic. Degenerate samples give
    NaN bounds (module docs).

    Parameters
    ----------
    values
        (n,) the sample.
    interval
        One of [`INTERVAL_METHODS`][fsapio.statistics.INTERVAL_METHODS]: ``"bca"``,
        ``"percentile"`` or ``"t"``.
    confidence
        The confidence level, in (0, 1).
    n_resamples
        Bootstrap resamples.
    seed
        Seeds the bootstrap.

    Returns
    -------
    Interval
        The mean and the interval.

    Raises
    ------
    ValueError
        An unknown ``interval`` or a confidence out of (0, 1).
    """
    _check(interval, confidence)
    array = _sample(values, "values")
    n = len(array)
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0, interval, confidence, "no runs")
    mean = float(array.mean())
    note = ""
    if n < 2:
        note = "1 run"
    elif np.all(array == array[0]):
        note = "no spread"
    elif interval != "t" and n < min_bootstrap_runs(confidence):
        note = f"n < {min_bootstrap_runs(confidence)}"
    if note:
        return Interval(mean, math.nan, math.nan, n, interval, confidence, note)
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
            # resamples drawn in batches of about 4 M values: memory bounded for any n
            batch=max(1, BOOTSTRAP_BATCH_VALUES // len(array)),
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
    """``values`` against ``baseline``, element k of each from the same seed.

    The mean difference ``values − baseline`` with its CI
    ([`mean_interval`][fsapio.statistics.mean_interval] of the differences) and the Wilcoxon
    signed-rank p-value (module docs).

    Parameters
    ----------
    values
        (n,) the controller's values.
    baseline
        (n,) the baseline's values, paired with ``values``.
    interval
        As for [`mean_interval`][fsapio.statistics.mean_interval].
    confidence
        The confidence level, in (0, 1).
    n_resamples
        Bootstrap resamples.
    seed
        Seeds the bootstrap.

    Returns
    -------
    PairedTest
        The difference, its interval and the p-value.

    Raises
    ------
    ValueError
        ``values`` and ``baseline`` of different lengths, or as for
        [`mean_interval`][fsapio.statistics.mean_interval].
    """
    a = _sample(values, "values")
    b = _sample(baseline, "baseline")
    if a.shape != b.shape:
        raise InvalidArgumentError(
            f"values and baseline must pair up seed by seed; got {len(a)} and {len(b)} values"
        )
    differences = a - b
    ci = mean_interval(differences, interval, confidence, n_resamples=n_resamples, seed=seed)
    return PairedTest(
        ci.mean,
        ci.low,
        ci.high,
        wilcoxon_p(differences),
        len(a),
        interval,
        confidence,
        p_floor=wilcoxon_floor(differences),
        n_nonzero=int(np.count_nonzero(differences)),
        note=ci.note,
    )


def wilcoxon_p(differences: ArrayLike) -> float:
    """The two-sided Wilcoxon signed-rank p-value of paired ``differences`` (zeros dropped).

    Parameters
    ----------
    differences
        (n,) paired differences.

    Returns
    -------
    float
        The p-value; NaN when none is non-zero.
    """
    d = _sample(differences, "differences")
    if not np.any(d != 0.0):
        return math.nan
    return _wilcoxon(d)


def wilcoxon_floor(differences: ArrayLike) -> float:
    """The smallest p-value [`wilcoxon_p`][fsapio.statistics.wilcoxon_p] can give for
    differences of these magnitudes: that of every non-zero difference taking one sign
    (``2/2^n`` for n non-zero differences without ties, the exact test's; scipy's own for
    ties and large n).

    Parameters
    ----------
    differences
        (n,) paired differences.

    Returns
    -------
    float
        The floor; NaN when none is non-zero.

    Examples
    --------
    >>> from fsapio.statistics import wilcoxon_floor
    >>> wilcoxon_floor([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]) == 2 / 2**10
    True
    """
    d = _sample(differences, "differences")
    if not np.any(d != 0.0):
        return math.nan
    return _wilcoxon(np.abs(d))


def _wilcoxon(d: NDArray[np.float64]) -> float:
    with uninterrupted():
        from scipy.stats import wilcoxon

    with warnings.catch_warnings():
        # scipy warns that few non-zero differences make the normal approximation
        # coarse; the p-value is still the one scipy defines.
        warnings.simplefilter("ignore", UserWarning)
        return float(wilcoxon(d, zero_method="wilcox", alternative="two-sided").pvalue)


def holm(p_values: ArrayLike) -> NDArray[np.float64]:
    """Holm's step-down adjustment of a family of p-values (Holm 1979).

    With the m defined p-values sorted, ``p₍₁₎ ≤ … ≤ p₍ₘ₎``, the adjusted
    ``p̃₍ᵢ₎ = min(1, max_{j ≤ i} (m − j + 1)·p₍ⱼ₎)``, back in the given order. A hypothesis
    is rejected at α by Holm's procedure exactly when ``p̃ ≤ α``, which controls the chance
    of any false rejection in the family at α for any dependence between the tests. (scipy
    has no Holm adjustment: ``false_discovery_control`` is Benjamini–Hochberg's, which
    controls the false discovery rate instead.)

    Parameters
    ----------
    p_values
        (m,) p-values; NaN entries (no test) stay NaN and are not counted in m.

    Returns
    -------
    numpy.ndarray
        (m,) the adjusted p-values, in the given order.

    Examples
    --------
    >>> from fsapio.statistics import holm
    >>> holm([0.01, 0.04, 0.03]).tolist()
    [0.03, 0.06, 0.06]
    """
    p = np.asarray(p_values, dtype=float)
    if p.ndim != 1:
        raise InvalidArgumentError(f"p_values must be one-dimensional; got shape {p.shape}")
    defined = ~np.isnan(p)
    outside = defined & ((p < 0.0) | (p > 1.0))
    if outside.any():
        raise InvalidArgumentError(f"p_values must lie in [0, 1]; got {float(p[outside][0])!r}")
    adjusted = np.full(p.shape, math.nan)
    q = p[defined]
    m = len(q)
    if m:
        order = np.argsort(q, kind="stable")
        steps = np.maximum.accumulate((m - np.arange(m)) * q[order])
        back = np.empty(m)
        back[order] = np.minimum(steps, 1.0)
        adjusted[defined] = back
    return adjusted


def nan_to_none(value: float) -> float | None:
    """``None`` for NaN (JSON has no NaN), the value otherwise.

    Parameters
    ----------
    value
        A float.

    Returns
    -------
    float or None
        ``value``, or None for NaN.
    """
    return None if isinstance(value, float) and math.isnan(value) else value


def format_p(p: float) -> str:
    """A p-value for a table: ``n/a`` for NaN, ``<0.001`` below 0.001, else 3 digits
    (2 significant below 0.01: 0.0039, not 0.004).

    Parameters
    ----------
    p
        The p-value.

    Returns
    -------
    str
        The text.
    """
    if math.isnan(p):
        return "n/a"
    if p < 0.001:
        return "<0.001"
    return f"{p:.2g}" if p < 0.01 else f"{p:.3f}"
