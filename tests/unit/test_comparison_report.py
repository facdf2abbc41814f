"""What a Comparison reports: the terminal table within its width whatever the numbers
and the controllers, the notes on missing intervals and p-value floors, Holm's
adjustment beside the raw p-values, the per-run table, the run limit (checked before
anything is built), and the figure drawn from the data rather than from zero."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from matplotlib.figure import Figure

import fsapio
from fsapio._limits import MAX_COMPARE_RUNS
from fsapio.comparison import METRIC_UNITS, TABLE3_METRICS, Comparison
from fsapio.figures.comparison_figure import plot_comparison
from fsapio.statistics import holm

METRICS = [m for m, _ in TABLE3_METRICS]


def constructed(
    n: int, controllers: tuple[str, ...], scale: float = 1.0, seed: int = 0, **kwargs: object
) -> Comparison:
    """Runs drawn at random, each metric at its own magnitude (``scale`` × 10^k)."""
    rng = np.random.default_rng(seed)
    per_run = {
        c: [
            {m: float(scale * 10.0 ** (k % 7 - 3) * rng.normal(5.0 + i, 1.0))
             for k, m in enumerate(METRICS)}
            for _ in range(n)
        ]
        for i, c in enumerate(controllers)
    }  # fmt: skip
    for runs in per_run.values():
        for run in runs:
            run["conflicts"] = 0.0  # no spread
    return Comparison("constructed", n, 7, per_run, **kwargs)  # type: ignore[arg-type]


@given(
    n=st.integers(1, 12),
    count=st.integers(1, 9),
    scale=st.sampled_from([1e-12, 1e-5, 1.0, -3.0, 1e4, 1e9]),
    width=st.integers(72, 160),
    baseline=st.booleans(),
)
def test_the_terminal_table_fits_its_width(
    n: int, count: int, scale: float, width: int, baseline: bool
) -> None:
    controllers = tuple(f"controller-{k}" for k in range(count))
    # Student t: the widths of the cells are those of a bootstrap's, without its cost
    c = constructed(
        n, controllers, scale, baseline=controllers[0] if baseline else None, interval="t"
    )
    text = c.to_text(width)
    assert max(len(line) for line in text.splitlines()) <= width
    # every controller and every Table 3 metric is shown, with its unit
    for controller in controllers:
        assert controller in text
    for label in ("Approach rate", "Min separation", "Formation error"):
        assert text.count(label) >= 1
    assert "m/s" in text and "count" in text


def test_the_terminal_table_lists_metrics_as_rows_with_units() -> None:
    c = constructed(8, ("apf", "pio", "fsa-pio"))
    lines = c.to_text().splitlines()
    headers = [line.split() for line in lines if line.startswith("metric")]
    assert all(h[:2] == ["metric", "unit"] for h in headers)
    assert [name for h in headers for name in h[2:]] == ["apf", "pio", "fsa-pio"]
    assert len(c.to_text(160).split("\nmetric ")) == 2  # one block when wide enough
    conflicts = next(line for line in lines if line.startswith("Conflicts"))
    assert conflicts.split()[1] == "count" and "0 (no spread)" in conflicts
    assert "(no spread): every run gave the same value" in c.to_text()
    assert "0 (n/a)" not in c.to_text() and "0 (n/a)" not in c.to_markdown()
    # a metric of magnitude 1e-3 (the constructed approach rate: about 0.005) is shown
    # scaled, its unit saying so
    rate = next(line for line in lines if line.startswith("Approach rate"))
    assert rate.split()[2] == "m/s" and rate.split()[3] == "x1e-3"


def test_small_samples_say_so_and_p_values_at_their_floor_are_marked() -> None:
    c = constructed(3, ("apf", "better"), baseline="apf")
    for run, base in zip(c.per_run["better"], c.per_run["apf"], strict=True):
        run["min_separation"] = base["min_separation"] + 1.0  # better on every seed
    c = Comparison("constructed", 3, 7, c.per_run, baseline="apf")
    text = c.to_text()
    assert c.intervals["apf"]["approach_rate"].note == "n < 6"
    assert "(n < 6): too few runs for a 95% bootstrap interval" in text
    test = c.paired["better"]["min_separation"]
    assert test.p_value == test.p_floor == 0.25 and test.at_floor
    paired_part = text.split("Paired against apf")[1]
    row = next(line for line in paired_part.splitlines() if line.startswith("Min separation"))
    assert row.split()[-2:] == ["0.250*", "(1.000)"]
    assert "*: at its floor" in text and "0.25 at n = 3" not in text  # format_p: 0.250
    assert "With 5 or fewer non-zero differences no p-value can fall below 0.05." in text


def test_holm_is_reported_beside_the_raw_p_values() -> None:
    c = constructed(12, ("apf", "pio"), baseline="apf")
    tests = c.paired["pio"]
    raw = [t.p_value for t in tests.values()]
    np.testing.assert_array_equal([t.p_holm for t in tests.values()], holm(raw))
    data = json.loads(c.to_json())
    for metric, test in tests.items():
        cell = data["paired"]["pio"][metric]
        assert cell["p_holm"] == (None if math.isnan(test.p_holm) else test.p_holm)
    assert "Holm's adjustment across the" in c.to_text()


def test_the_json_names_methods_units_and_holds_the_runs() -> None:
    c = constructed(6, ("apf", "pio"), baseline="apf", interval="percentile")
    data = json.loads(c.to_json())
    assert data["interval"] == "percentile" and data["interval_name"] == "percentile bootstrap"
    assert data["paired_test"].startswith("two-sided Wilcoxon signed-rank")
    assert set(data["units"]) >= set(METRICS)
    assert all(data["units"][m] == METRIC_UNITS[m] for m in METRICS)
    assert data["per_run"]["pio"][5]["approach_rate"] == c.per_run["pio"][5]["approach_rate"]
    assert data["frame"] is None  # constructed from numbers: no frame known
    assert "frame: unknown" in c.to_text()


def test_every_run_metric_has_a_unit() -> None:
    assert set(fsapio._fsapio.METRIC_NAMES) <= set(METRIC_UNITS)


def test_the_runs_as_a_table() -> None:
    c = constructed(4, ("apf", "pio"))
    c.per_run["pio"][2]["filter_active"] = 0.5  # reported by one run only
    c = Comparison("constructed", 4, 7, c.per_run)
    table = c.to_arrow()
    assert table.num_rows == 8
    assert table.column_names[:3] == ["controller", "run", "seed"]
    assert table["controller"].to_pylist() == ["apf"] * 4 + ["pio"] * 4
    assert table["seed"].to_pylist() == [7, 8, 9, 10] * 2
    assert table["approach_rate"].to_pylist()[5] == c.per_run["pio"][1]["approach_rate"]
    assert table["filter_active"].to_pylist() == [None] * 6 + [0.5, None]
    pandas = pytest.importorskip("pandas")
    frame = c.to_pandas()
    assert isinstance(frame, pandas.DataFrame) and frame.shape == (8, table.num_columns)


def test_a_run_count_beyond_the_limit_is_refused_before_anything_is_built(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("a scenario was built")

    monkeypatch.setattr(fsapio.Scenario, "named", never)
    with pytest.raises(ValueError) as caught:
        fsapio.compare("paper", ("apf", "pio"), runs=10**7)
    assert str(caught.value).startswith(
        f"runs = 10000000 × 2 controllers = 20000000 runs is beyond the limit of "
        f"{MAX_COMPARE_RUNS} runs in one call"
    )
    limit = f"runs = 10000000 runs is beyond the limit of {MAX_COMPARE_RUNS}"
    with pytest.raises(ValueError, match=limit):
        fsapio.assess_frame("paper", runs=10**7)
    with pytest.raises(ValueError, match="runs = 50001 × 2 controllers = 100002 runs"):
        fsapio.compare("paper", ("apf", "pio"), runs=MAX_COMPARE_RUNS // 2 + 1)


def test_the_cli_refuses_too_many_runs(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    from fsapio.cli import main

    status = main(["compare", "paper", "--runs", "10000000", "--out", str(tmp_path / "c")])
    assert status == 2
    assert capsys.readouterr().err == (
        "fsapio: error: --runs 10000000 with 4 controllers is 40000000 runs, beyond the limit "
        f"of {MAX_COMPARE_RUNS} in one comparison; give fewer --runs (and run the rest with a "
        "later --seed)\n"
    )
    assert not (tmp_path / "c").exists()


def test_the_figure_spans_the_data_not_zero() -> None:
    c = constructed(8, ("apf", "pio"), baseline="apf")
    for runs in c.per_run.values():
        for k, run in enumerate(runs):
            run["arrival_time"] = 180.0 + 0.1 * k  # a spread of 0.7 s around 180 s
    c = Comparison("constructed", 8, 7, c.per_run, baseline="apf")
    means = plot_comparison(c, ["arrival_time", "conflicts"], Figure(), kind="means")
    low, high = means.axes[0].get_ylim()
    assert 179.0 < low < 180.0 < 180.7 < high < 182.0  # not from zero
    assert "no spread" in [t.get_text() for t in means.axes[1].texts]
    differences = plot_comparison(c, ["min_separation"], Figure())  # auto: differences
    assert differences.axes[0].get_lines()  # the zero line
    assert "mean difference to apf" in differences.get_suptitle()
    assert "frame: unknown" in differences.get_suptitle()
    with pytest.raises(ValueError, match="needs a comparison with a baseline"):
        plot_comparison(constructed(3, ("apf",)), kind="differences")
    with pytest.raises(ValueError, match="kind must be one of auto, means, differences"):
        plot_comparison(c, kind="bars")
