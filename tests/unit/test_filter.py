"""The safety filter from Python: the ``cbf`` controller, the ``filter.*`` parameters,
``Simulation.set_accelerations(a, filter=True)`` as a shield for external commands, and
the per-drone ``filter_active`` flags."""

import numpy as np
import pytest

import fsapio


def head_on(speed: float = 15.0) -> fsapio.Scenario:
    """Two drones 300 m apart flying at each other (each bound for the other's start)."""
    return fsapio.Scenario.antipodal(n=2, radius=150.0, seed=0, noise=0.0).with_parameters(
        {"sim.duration": 30.0}
    )


def test_cbf_is_a_controller():
    assert "cbf" in fsapio.CONTROLLER_NAMES


def test_filter_parameters_round_trip_as_bool_and_numbers():
    s = fsapio.Scenario.paper().with_parameters({"filter.cbf": True, "filter.braking": 0.25})
    p = s.parameters()
    assert p["filter.cbf"] is True
    assert p["filter.braking"] == 0.25
    assert fsapio.Scenario.paper().parameters()["filter.cbf"] is False
    with pytest.raises(ValueError, match=r"filter\.braking"):
        fsapio.Simulation(fsapio.Scenario.paper().with_parameters({"filter.braking": 0.9}), "apf")


def test_external_commands_through_the_filter_keep_the_separation():
    scenario = head_on()
    p = scenario.parameters()
    separation = 2 * p["metrics.body_radius"] + p["filter.margin"]
    dt, a_max = p["sim.dt"], p["sim.a_max"]
    alpha = p["filter.braking"] * a_max
    tolerance = (2 * a_max * dt) ** 2 / (4 * alpha) + 2 * a_max * dt**2
    results = {}
    for shielded in (False, True):
        sim = fsapio.Simulation(scenario, controller="apf")
        closest = np.inf
        active_seen = False
        for _ in range(sim.total_steps):
            x = sim.positions
            # Full thrust at the other drone: a policy that would ram it.
            toward = x[::-1] - x
            a = a_max * toward / np.linalg.norm(toward, axis=1, keepdims=True)
            sim.set_accelerations(a, filter=shielded)
            sim.step()
            closest = min(closest, float(np.linalg.norm(sim.positions[0] - sim.positions[1])))
            active = sim.filter_active
            assert active.shape == (2,) and active.dtype == bool
            active_seen |= bool(active.any())
        results[shielded] = (closest, active_seen, sim.metrics())
    assert results[False][0] < 2 * p["metrics.body_radius"], "the unfiltered policy should collide"
    assert "filter_active" not in results[False][2]
    closest, active_seen, metrics = results[True]
    assert active_seen and metrics["filter_active"] > 0
    assert closest >= separation - tolerance


def test_filter_flag_must_be_bool():
    sim = fsapio.Simulation(head_on(), controller="apf")
    with pytest.raises(TypeError, match="filter"):
        sim.set_accelerations(np.zeros((2, 3)), filter="yes")
