"""Holm's adjustment (fsapio.statistics.holm) against an independent reference — the
step-down *procedure* run at every level α, the adjusted p-value being the least α at
which it rejects — and its invariants under Hypothesis: never below the raw p-value,
never above 1, order-preserving, independent of the order given, NaN kept out."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fsapio.statistics import holm


def step_down_rejects(p: list[float], alpha: float) -> set[int]:
    """Holm's procedure at level ``alpha``: test the smallest p against α/m, the next
    against α/(m − 1), …, stop at the first that fails; the indices rejected."""
    order = sorted(range(len(p)), key=lambda i: p[i])
    m = len(p)
    rejected: set[int] = set()
    for j, i in enumerate(order):
        if (m - j) * p[i] <= alpha:  # p₍ⱼ₊₁₎ ≤ α/(m − j), as the levels are computed
            rejected.add(i)
        else:
            break
    return rejected


def reference_holm(p: list[float]) -> list[float]:
    """The least α at which the procedure rejects each hypothesis (1 if none below):
    the procedure's rejections change only at α = (m − j)·p₍ⱼ₎, so those (and 1) are
    the levels to try."""
    m = len(p)
    levels = sorted({min(1.0, (m - j) * q) for j, q in enumerate(sorted(p))} | {1.0})
    adjusted = []
    for i in range(m):
        adjusted.append(next(a for a in levels if i in step_down_rejects(p, a) or a == 1.0))
    return adjusted


def test_a_worked_example() -> None:
    # p = 0.01, 0.04, 0.03, 0.005 (m = 4): sorted 0.005, 0.01, 0.03, 0.04 → 4·0.005 = 0.02,
    # 3·0.01 = 0.03, 2·0.03 = 0.06, 1·0.04 = 0.04 → running max 0.02, 0.03, 0.06, 0.06
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert holm([0.5, 0.9]).tolist() == [1.0, 1.0]
    assert holm([]).tolist() == []


def test_nan_entries_are_not_tests() -> None:
    adjusted = holm([0.01, math.nan, 0.02])
    assert math.isnan(adjusted[1])
    assert adjusted[[0, 2]] == pytest.approx([0.02, 0.02])  # m = 2, not 3


def test_bad_p_values_are_named() -> None:
    with pytest.raises(ValueError, match=r"p_values must lie in \[0, 1\]; got 1.5"):
        holm([0.2, 1.5])
    with pytest.raises(ValueError, match="p_values must be one-dimensional"):
        holm([[0.1]])


probabilities = st.floats(min_value=0.0, max_value=1.0, allow_nan=False)
families = st.lists(
    st.one_of(probabilities, st.sampled_from([0.0, 1.0, 0.05, 0.05, 1e-300])),
    min_size=1,
    max_size=25,
)


@given(families)
def test_holm_equals_the_step_down_procedure(p: list[float]) -> None:
    np.testing.assert_allclose(holm(p), reference_holm(p), rtol=1e-12, atol=0.0)


@given(families)
def test_holm_invariants(p: list[float]) -> None:
    adjusted = holm(p)
    raw = np.array(p)
    assert np.all(adjusted >= raw) and np.all(adjusted <= 1.0)
    # order-preserving: a smaller raw p never gets a larger adjusted one
    order = np.argsort(raw, kind="stable")
    assert np.all(np.diff(adjusted[order]) >= 0.0)
    # independent of the order the family is given in
    permutation = np.random.default_rng(len(p)).permutation(len(p))
    np.testing.assert_array_equal(holm(raw[permutation]), adjusted[permutation])
    # never larger than Bonferroni, and equal to it for the smallest p-value
    assert np.all(adjusted <= np.minimum(1.0, len(p) * raw) * (1 + 1e-12))
    assert adjusted[order[0]] == min(1.0, len(p) * raw[order[0]])


@given(families, st.lists(probabilities, min_size=1, max_size=5))
def test_adding_tests_never_lowers_an_adjusted_p_value(p: list[float], more: list[float]) -> None:
    # a larger family can only make each adjustment stricter
    assert np.all(holm(p + more)[: len(p)] >= holm(p) * (1 - 1e-12))
