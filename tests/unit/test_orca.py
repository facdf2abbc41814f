"""ORCA (pyrvo) as an outside reference, and fsapio.evaluate on outside trajectories."""

import numpy as np
import pytest

import fsapio

pytest.importorskip("pyrvo")


def test_evaluate_reproduces_a_fsapio_run():
    s = fsapio.Scenario.paper(seed=2)
    run = fsapio.simulate(s, "fsa-apf", seed=1)
    again = fsapio.evaluate(s, run.times, run.positions, run.velocities, run.safety_model)
    assert again.metrics == run.metrics
    assert again.scores.tobytes() == run.scores.tobytes()
    assert again.controller == "external"


def test_orca_flies_a_planar_scenario_and_is_scored_like_the_others():
    s = fsapio.Scenario.crossing(n=3, seed=1)
    r = fsapio.simulate(s, "orca", record_every=10)
    t = round(240 / 0.05) // 10 + 1
    assert r.positions.shape == (t, 6, 3) and r.scores.shape == (t, 6)
    assert np.all(r.positions[:, :, 2] == 60.0)  # planar: the altitude is kept
    assert all(np.isfinite(v) for v in r.metrics.values())
    speed = np.linalg.norm(r.velocities, axis=2)
    assert speed.max() <= 15.0 + 1e-6


def test_orca_deadlocks_on_the_exactly_symmetric_circle():
    # The known ORCA behaviour on this geometry: 0 of 10 arrive.
    r = fsapio.simulate(fsapio.Scenario.antipodal(n=10, radius=200.0), "orca", record_every=50)
    assert r.metrics["arrived_fraction"] == 0.0
    fsa = fsapio.simulate(fsapio.Scenario.antipodal(n=10, radius=200.0), "fsa-apf")
    assert fsa.metrics["arrived_fraction"] == 1.0


def test_orca_refuses_a_3d_scenario():
    s = fsapio.Scenario([[0, 0, 50], [100, 0, 80]], goals=[[500, 0, 50], [600, 0, 80]])
    with pytest.raises(ValueError, match="controller 'orca' is 2-D"):
        fsapio.simulate(s, "orca")


def test_compare_includes_orca():
    c = fsapio.compare("crossing", controllers=("apf", "orca"), runs=2, n=2)
    assert c.controllers == ("apf", "orca")
    assert len(c.per_run["orca"]) == 2


def test_evaluate_rejects_bad_trajectories():
    s = fsapio.Scenario.paper()
    p = np.zeros((3, s.n_drones, 3))
    with pytest.raises(ValueError, match="times: must increase strictly"):
        fsapio.evaluate(s, [0.0, 1.0, 1.0], p + s.positions, p)
    with pytest.raises(ValueError, match=r"positions has shape \(3, 8\); expected \(3, N, 3\)"):
        fsapio.evaluate(s, [0.0, 1.0, 2.0], np.zeros((3, 8)), p)
