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
    min_bootstrap_runs,
    paired,
    t_critical,
    wilcoxon_floor,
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
def test_degenerate_samples_have_no_interval_and_say_why(method):
    for sample, note in (([0.0] * 20, "no spread"), ([4.5], "1 run"), ([2.0, 2.0], "no spread")):
        found = mean_interval(sample, method)
        assert found.mean == sample[0] and found.note == note
        assert math.isnan(found.low) and math.isnan(found.high)
        assert found.format() == f"{sample[0]:.4g} ({note})"
    empty = mean_interval([], method)
    assert math.isnan(empty.mean) and empty.format() == "n/a" and empty.note == "no runs"


def test_min_bootstrap_runs_is_where_the_range_can_hold_the_median():
    # 1 - 2^(1-n) >= c: the smallest n at which [min, max] can cover at c
    for confidence, expected in ((0.95, 6), (0.99, 8), (0.9, 5), (0.75, 3), (0.5, 2)):
        assert min_bootstrap_runs(confidence) == expected
        n = expected
        assert 1 - 2.0 ** (1 - n) >= confidence > 1 - 2.0 ** (2 - n) or n == 2


@pytest.mark.parametrize("method", ["bca", "percentile"])
def test_a_bootstrap_at_small_n_is_not_reported(method):
    # at n = 2 the 95% bootstrap interval is the range of the two runs
    rng = np.random.default_rng(3)
    for n in range(2, 6):
        found = mean_interval(rng.normal(size=n), method)
        assert math.isnan(found.low) and found.note == "n < 6"
        assert found.format().endswith("(n < 6)")
    six = mean_interval(rng.normal(size=6), method)
    assert six.defined and six.note == ""
    assert mean_interval([1.0, 3.0], method, 0.5).defined  # n >= 2 suffices at c = 0.5


def test_the_t_interval_stays_at_n_2_and_is_wide():
    found = mean_interval([1.0, 3.0], "t")
    assert found.defined
    assert (found.low, found.high) == pytest.approx((2 - 12.7062, 2 + 12.7062), abs=1e-3)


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
    assert format_p(2 / 2**10) == "0.002" and format_p(0.0039) == "0.0039"


def test_the_wilcoxon_floor_is_two_over_two_to_the_n():
    rng = np.random.default_rng(0)
    for n in range(1, 16):
        d = rng.permutation(np.arange(1.0, n + 1)) * rng.choice([-1.0, 1.0], n)
        assert wilcoxon_floor(d) == pytest.approx(min(1.0, 2.0 / 2**n), rel=1e-12)
        assert wilcoxon_p(d) >= wilcoxon_floor(d) * (1 - 1e-12)
    assert wilcoxon_floor([0.1, 0.2]) == 0.5  # the 0.5 at n = 2
    assert wilcoxon_floor(np.arange(1.0, 11.0)) == pytest.approx(0.001953125)  # 0.002 at 10
    assert wilcoxon_floor([0.0, 1.0, 2.0]) == 0.5  # zeros dropped: n = 2
    assert math.isnan(wilcoxon_floor([0.0, 0.0]))
    # ties and large n: scipy's own p-value of the all-one-sign differences
    tied = np.array([1.0, 1.0, 2.0, 2.0, 3.0] * 12)
    assert wilcoxon_floor(-tied) == pytest.approx(stats.wilcoxon(tied).pvalue, rel=1e-12)
    test = paired([2.0, 3.0, 4.0], [1.0, 1.0, 1.0], "t")
    assert test.p_floor == 0.25 and test.at_floor and test.n_nonzero == 3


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
    assert "Paired against apf" in table and "p 0.031*" in table
    assert "p n/a (no pair differs)" in table
    data = json.loads(c.to_json())
    assert data["baseline"] == "apf" and data["interval"] == "bca"
    better = data["paired"]["better"]["conflicts"]
    assert better["p_value"] == pytest.approx(2 / 64) and better["p_floor"] == 2 / 64
    assert better["at_floor"] is True and better["n_nonzero"] == 6
    # Holm over the 12 metrics "better" reports (all at p = 2/64): 12 × 2/64
    assert better["p_holm"] == pytest.approx(12 * 2 / 64)
    assert data["paired"]["same"]["conflicts"]["p_value"] is None
    assert data["paired"]["same"]["conflicts"]["p_holm"] is None


def test_comparison_rows_of_one_run_say_why_they_have_no_interval(tmp_path):
    c = _comparison({"apf": [3.0], "pio": [1.0]}, "apf")
    assert "± 0" not in c.to_markdown() and "3 (1 run)" in c.to_markdown()
    assert "(1 run): one run has no interval." in c.to_markdown()
    assert "3 (1 run)" in c.to_text()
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
