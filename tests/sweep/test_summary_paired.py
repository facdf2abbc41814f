"""Sweep summaries: intervals and paired tests against a baseline on constructed rows
(pairs by seed within a point, never across points)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from fsapio.sweeps.summary import summarize, to_markdown

SPEC = {
    "controllers": ["apf", "pio"],
    "swept": ["apf.k_r"],
    "metrics": ["conflicts"],
    "fixed": {},
    "scenario": "paper",
}
META = {"spec": SPEC, "total": 24, "source": "constructed.toml"}


def rows() -> list[dict]:
    out = []
    for point, k_r in enumerate((10.0, 20.0)):
        for seed in range(6):
            base = float((seed * 7) % 5 + point)
            out.append({"point": point, "apf.k_r": k_r, "controller": "apf", "seed": seed,
                        "conflicts": base})  # fmt: skip
            # pio: the baseline minus seed + 1 at point 0; identical at point 1
            pio = base - (seed + 1) if point == 0 else base
            out.append({"point": point, "apf.k_r": k_r, "controller": "pio", "seed": seed,
                        "conflicts": pio})  # fmt: skip
    return out


def test_paired_against_the_baseline_seed_by_seed() -> None:
    records = summarize(META, rows(), baseline="apf")
    pio0 = next(r for r in records if r["point"] == 0 and r["controller"] == "pio")
    test = pio0["paired"]["conflicts"]
    assert test.n == 6 and test.difference == pytest.approx(-3.5)
    assert test.p_value == pytest.approx(2 / 64)  # six negative differences, exact
    pio1 = next(r for r in records if r["point"] == 1 and r["controller"] == "pio")
    assert math.isnan(pio1["paired"]["conflicts"].p_value)  # no pair differs
    apf0 = next(r for r in records if r["point"] == 0 and r["controller"] == "apf")
    assert apf0["paired"] == {}
    values = [r["conflicts"] for r in rows() if r["point"] == 0 and r["controller"] == "apf"]
    reference = stats.bootstrap((np.array(values),), np.mean, rng=np.random.default_rng(0))
    interval = apf0["stats"]["conflicts"]
    assert (interval.low, interval.high) == pytest.approx(
        (reference.confidence_interval.low, reference.confidence_interval.high)
    )
    table = to_markdown(META, records)
    assert "Paired against the baseline" in table and "p 0.031" in table and "p n/a" in table


def test_a_baseline_that_is_not_a_controller_is_named() -> None:
    with pytest.raises(ValueError, match="baseline 'orca' is not a controller of this sweep"):
        summarize(META, rows(), baseline="orca")
