"""Goals the safety filter cannot let every drone reach: pairs of final targets closer
than r_i + r_j + filter.margin are listed, warned about, and counted in the metrics."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import fsapio


def _pairs_scenario(margin: float | None = None) -> fsapio.Scenario:
    """Three drones at rest: goals 0–1 are 10 m apart, goal 2 is far from both."""
    starts = np.array([[0.0, 0.0, 50.0], [0.0, 40.0, 50.0], [200.0, 0.0, 50.0]])
    goals = np.array([[100.0, 0.0, 50.0], [110.0, 0.0, 50.0], [300.0, 80.0, 50.0]])
    parameters: dict[str, object] = {"sim.duration": 0.5}
    if margin is not None:
        parameters["filter.margin"] = margin
    return fsapio.Scenario(
        starts, goals=goals, radii=np.array([2.0, 3.0, 1.0]), parameters=parameters
    )


def test_the_pairs_are_the_brute_force_ones() -> None:
    rng = np.random.default_rng(3)
    for margin in (0.5, 2.0, 13.0):
        starts = np.column_stack(
            [rng.uniform(0, 400, 40), rng.uniform(0, 400, 40), np.full(40, 50.0)]
        )
        goals = np.column_stack(
            [rng.uniform(0, 120, 40), rng.uniform(0, 120, 40), np.full(40, 50.0)]
        )
        radii = rng.uniform(1.0, 6.0, 40)
        scenario = fsapio.Scenario(
            starts, goals=goals, radii=radii, parameters={"filter.margin": margin}
        )
        want = [
            (i, j, float(np.linalg.norm(goals[i] - goals[j])), float(radii[i] + radii[j] + margin))
            for i in range(40)
            for j in range(i + 1, 40)
            if np.linalg.norm(goals[i] - goals[j]) < radii[i] + radii[j] + margin
        ]
        got = fsapio.unreachable_goals(scenario)
        assert [(i, j) for i, j, _, _ in got] == [(i, j) for i, j, _, _ in want]
        np.testing.assert_allclose(
            [d for _, _, d, _ in got], [d for _, _, d, _ in want], rtol=1e-12
        )
        np.testing.assert_allclose(
            [s for _, _, _, s in got], [s for _, _, _, s in want], rtol=1e-12
        )
        assert margin < 2.0 or got, "the check is not vacuous"


def test_a_filtered_run_warns_names_the_drones_and_counts_the_pairs() -> None:
    scenario = _pairs_scenario(margin=13.0)
    assert fsapio.unreachable_goals(scenario) == [(0, 1, 10.0, 18.0)]
    with pytest.warns(UserWarning, match=r"drones 0–1 10\.0 m < 18\.0 m"):
        result = fsapio.simulate(scenario, "cbf", record_every=10**6)
    assert result.metrics["filter_unreachable_goals"] == 1.0
    with pytest.warns(UserWarning, match="filter.margin"):
        fsapio.Simulation(scenario.with_parameters({"filter.cbf": True}), "fsa-pio")


def test_no_warning_without_the_filter_or_with_room() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fsapio.simulate(_pairs_scenario(margin=13.0), "apf", record_every=10**6)
        result = fsapio.simulate(_pairs_scenario(), "cbf", record_every=10**6)
    # The default margin (2 m) leaves the 10 m goals of drones of radii 2 and 3 reachable.
    assert fsapio.unreachable_goals(_pairs_scenario()) == []
    assert result.metrics["filter_unreachable_goals"] == 0.0
