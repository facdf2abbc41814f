"""fsapio.statistics: intervals against scipy and closed forms, paired tests on
constructed seeds, degenerate samples, and their use in Comparison."""

import json
import math

import numpy as np
import pytest
from scipy import stats

from fsapio.comparison import TABLE3_METRICS, Comparison
from fsapio.statistics import (
    format_p,
    mean_interval,
    paired,
    t_critical,
    wilcoxon_p,
)

# The example: 50 runs of which 5 have conflicts (3–27).
COUNTS = np.array([3.0, 5.0, 8.0, 12.0, 27.0] + [0.0] * 45)


def test_t_critical_against_scipy():
    for df in (1, 9, 19, 10_000):
        assert t_critical(df) == pytest.approx(stats.t.ppf(0.975, df), rel=1e-12)
    assert t_critical(19) == pytest.approx(2.0930, abs=1e-4)


def test_t_interval_against_scipy():
    rng = np.random.default_rng(5)
    x = rng.normal(3.0, 2.0, 17)
    found = mean_interval(x, "t", 0.9)
    low, high = stats.t.interval(0.9, len(x) - 1, loc=x.mean(), scale=stats.sem(x))
    assert (found.low, found.high) == pytest.approx((low, high), rel=1e-12)
    assert found.mean == pytest.approx(x.mean())


@pytest.mark.parametrize("method", ["bca", "percentile"])
def test_bootstrap_interval_against_scipy(method):
    x = np.random.default_rng(1).exponential(2.0, 30)
    found = mean_interval(x, method, 0.95, seed=7)
    reference = stats.bootstrap(
        (x,), np.mean, n_resamples=9999, method="BCa" if method == "bca" else "percentile",
        rng=np.random.default_rng(7),
    ).confidence_interval  # fmt: skip
    assert (found.low, found.high) == pytest.approx((reference.low, reference.high), rel=1e-12)


def test_bootstrap_is_deterministic():
    assert mean_interval(COUNTS) == mean_interval(COUNTS)


def test_t_interval_covers_zero_for_a_count_but_the_bootstrap_does_not():
    t = mean_interval(COUNTS, "t")
    bca = mean_interval(COUNTS, "bca")
    assert t.low < 0.0 < t.high  # [−0.13, 2.33]: a negative number of conflicts
    assert 0.0 < bca.low < bca.mean < bca.high
    assert t.low == pytest.approx(-0.13, abs=0.01) and t.high == pytest.approx(2.33, abs=0.01)


def test_bca_covers_the_true_mean_about_as_often_as_promised():
    # 300 exponential samples of 25 (skewed, like run metrics); the true mean is 1.
    rng = np.random.default_rng(11)
    hits = 0
    for k in range(300):
        found = mean_interval(rng.exponential(1.0, 25), "bca", 0.9, n_resamples=999, seed=k)
        hits += found.low <= 1.0 <= found.high
    # Binomial(300, ~0.9): 3 standard deviations are ±16; BCa undercovers a little at n=25.
    assert 0.82 * 300 <= hits <= 0.96 * 300


@pytest.mark.parametrize("method", ["bca", "percentile", "t"])
def test_degenerate_samples_have_no_interval(method):
    for sample in ([0.0] * 20, [4.5], [2.0, 2.0]):
        found = mean_interval(sample, method)
        assert found.mean == sample[0]
        assert math.isnan(found.low) and math.isnan(found.high)
        assert found.format() == f"{sample[0]:.4g} (n/a)"
    empty = mean_interval([], method)
    assert math.isnan(empty.mean) and empty.format() == "n/a"


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="interval must be one of bca, percentile, t"):
        mean_interval([1.0, 2.0], "normal")
    with pytest.raises(ValueError, match="confidence must be in"):
        mean_interval([1.0, 2.0], "t", 1.5)
    with pytest.raises(ValueError, match="values must be finite"):
        mean_interval([1.0, math.nan])
    with pytest.raises(ValueError, match="pair up seed by seed"):
        paired([1.0, 2.0], [1.0])


def test_wilcoxon_exact_p_values_of_constructed_differences():
    # Six distinct positive differences: only 1 of the 2^6 sign patterns is as extreme
    # on each side, p = 2/64.
    assert wilcoxon_p([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]) == pytest.approx(2 / 64)
    # One negative of rank 3: W− = 3; subsets of {1..6} summing to <= 3 are {}, {1},
    # {2}, {3}, {1, 2}: p = 2 · 5/64.
    assert wilcoxon_p([1.0, 2.0, -3.0, 4.0, 5.0, 6.0]) == pytest.approx(10 / 64)
    assert math.isnan(wilcoxon_p([0.0, 0.0, 0.0]))
    assert format_p(math.nan) == "n/a" and format_p(1e-5) == "<0.001"


def _comparison(values_by_controller, baseline):
    # every Table 3 metric: conflicts the given values, the others a shift of them
    per_run = {
        c: [{m: (v if m == "conflicts" else 10.0 + v) for m, _ in TABLE3_METRICS} for v in values]
        for c, values in values_by_controller.items()
    }
    return Comparison("constructed", len(next(iter(per_run.values()))), 0, per_run,
                      baseline=baseline)  # fmt: skip


def test_comparison_pairs_seed_by_seed_against_the_baseline():
    base = np.array([5.0, 9.0, 2.0, 7.0, 4.0, 8.0])
    # "better" is the baseline minus 1..6 in seed order: the unpaired samples overlap
    # heavily, the paired test sees six consistent improvements.
    better = base - np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    c = _comparison({"apf": base, "better": better, "same": base}, "apf")
    test = c.paired["better"]["conflicts"]
    assert test.difference == pytest.approx(-3.5) and test.n == 6
    assert test.p_value == pytest.approx(2 / 64)
    assert test.high < 0.0  # the CI of the paired difference excludes 0
    assert stats.mannwhitneyu(better, base).pvalue > 0.05  # unpaired: no evidence
    assert math.isnan(c.paired["same"]["conflicts"].p_value)
    assert "apf" not in c.paired
    table = c.to_markdown()
    assert "Paired against apf" in table and "p 0.031" in table and "p n/a" in table
    data = json.loads(c.to_json())
    assert data["baseline"] == "apf" and data["interval"] == "bca"
    assert data["paired"]["better"]["conflicts"]["p_value"] == pytest.approx(2 / 64)
    assert data["paired"]["same"]["conflicts"]["p_value"] is None


def test_comparison_rows_of_one_run_say_n_a(tmp_path):
    c = _comparison({"apf": [3.0], "pio": [1.0]}, "apf")
    assert "± 0" not in c.to_markdown() and "3 (n/a)" in c.to_markdown()
    data = json.loads(c.to_json())  # strict JSON: NaN is null
    assert data["controllers"]["apf"]["conflicts"]["low"] is None
    import csv

    with open(c.to_csv(tmp_path / "t.csv"), newline="") as handle:
        rows = list(csv.DictReader(handle))
    row = next(r for r in rows if r["controller"] == "pio" and r["metric"] == "conflicts")
    assert row["low"] == "nan" and row["baseline"] == "apf" and row["difference"] == "-2.0"


def test_a_filtered_controller_pairs_against_an_unfiltered_baseline():
    # cbf reports the filter's metrics, apf does not: the paired table covers the shared
    # metrics and the filter's appear in cbf's own row only (examples/table3.py's case).
    c = _comparison({"apf": [1.0, 2.0, 3.0], "cbf": [0.0, 0.0, 1.0]}, "apf")
    for run, active in zip(c.per_run["cbf"], (0.1, 0.2, 0.3), strict=True):
        run["filter_active"] = active
    c = Comparison("constructed", 3, 0, c.per_run, baseline="apf")
    assert "filter_active" in c.intervals["cbf"] and "filter_active" not in c.paired["cbf"]
    assert c.paired["cbf"]["conflicts"].difference == pytest.approx(-5.0 / 3.0)
    assert "Paired against apf" in c.to_markdown()


def test_comparison_rejects_an_unknown_baseline():
    with pytest.raises(ValueError, match="baseline 'orca' is not one of"):
        _comparison({"apf": [1.0, 2.0]}, "orca")
