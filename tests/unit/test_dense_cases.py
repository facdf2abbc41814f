"""The dense-random-case generator of ``benchmarks/dense_cases.py``: its cases keep
the stated spacings, are reproducible, and a case is scored failed when it fails."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.distance import pdist, squareform

_PATH = Path(__file__).resolve().parents[2] / "benchmarks" / "dense_cases.py"
_spec = importlib.util.spec_from_file_location("dense_cases", _PATH)
assert _spec is not None and _spec.loader is not None
dense_cases = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("dense_cases", dense_cases)  # dataclasses look their module up
_spec.loader.exec_module(dense_cases)


@pytest.mark.parametrize("n", [2, 5, 10])
@pytest.mark.parametrize("seed", [0, 1, 17])
def test_cases_keep_their_spacings(n: int, seed: int) -> None:
    case = dense_cases.make_case(n, seed)
    assert case.starts.shape == case.goals.shape == (n, 3)
    assert np.all((case.goals[:, :2] >= 0) & (case.goals[:, :2] <= 150.0))
    assert np.all((case.starts[:, :2] >= 0) & (case.starts[:, :2] <= 150.0))
    goals = squareform(pdist(case.goals))
    starts = squareform(pdist(case.starts))
    np.fill_diagonal(goals, np.inf)
    np.fill_diagonal(starts, np.inf)
    assert goals.min() >= 10.0
    collision = 2.0 * case.radii.max()
    assert starts.min() >= 1.5 * collision - 1e-9
    assert np.all(starts.min(axis=1) <= 1.5 * collision + 1.0 + 1e-9)  # each beside one
    again = dense_cases.make_case(n, seed)
    np.testing.assert_array_equal(again.starts, case.starts)
    np.testing.assert_array_equal(again.goals, case.goals)


def test_per_drone_radii_widen_the_start_spacing() -> None:
    case = dense_cases.make_case(6, 3, radii=(1.0, 2.0))
    assert np.all((case.radii >= 1.0) & (case.radii <= 2.0))
    starts = squareform(pdist(case.starts))
    np.fill_diagonal(starts, np.inf)
    assert starts.min() >= 1.5 * 2.0 * case.radii.max() - 1e-9
    scenario = dense_cases.case_scenario(case)
    np.testing.assert_array_equal(scenario.radii, case.radii)  # collisions at r_i + r_j


def test_goals_leave_room_for_the_bodies() -> None:
    # Radii 2-8 m with goals only 10 m apart would ask two drones to park overlapping.
    for seed in range(20):
        case = dense_cases.make_case(10, seed, radii=(2.0, 8.0), goal_margin=1.5)
        goals = squareform(pdist(case.goals))
        need = np.maximum(10.0, case.radii[:, None] + case.radii[None, :] + 1.5)
        np.fill_diagonal(goals, np.inf)
        assert np.all(goals >= need - 1e-9), seed


def test_a_case_too_short_to_arrive_is_failed() -> None:
    case = dense_cases.make_case(2, 0)
    passed = dense_cases.run_case(case, ["apf"])["apf"]
    short = dense_cases.run_case(case, ["apf"], factor=0.01)["apf"]
    assert short["failed"] == 1.0 and short["worst"] > 2.0
    assert passed["worst"] < short["worst"]
