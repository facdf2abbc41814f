"""Simulation state snapshots, copies and pickling: bit for bit."""

from __future__ import annotations

import copy
import json
import pickle

import numpy as np
import pytest

import fsapio


def _trajectory(sim, steps):
    out = []
    for _ in range(steps):
        sim.step()
        out.append((sim.positions, sim.velocities, sim.scores, sim.indicators, sim.accelerations))
    return out


def _assert_same(a, b):
    assert len(a) == len(b)
    for step_a, step_b in zip(a, b, strict=True):
        for x, y in zip(step_a, step_b, strict=True):
            assert np.array_equal(x, y)


@pytest.fixture(params=["pio", "cbf"])
def running(request, frame):
    """A simulation 45 steps in, with commands set for the next step (pio draws
    random numbers from about step 49 of this case on: the round trips cover them)."""
    scenario = fsapio.Scenario.antipodal(n=6, radius=60.0, noise=1.0)
    sim = fsapio.Simulation(scenario, request.param, seed=7, safety_model=frame)
    sim.step(44)
    sim.set_accelerations(np.full((6, 3), 0.5), filter=True)
    sim.step()
    sim.set_accelerations(np.ones((6, 3)))
    return sim


def test_restored_state_steps_bit_for_bit(running) -> None:
    state = running.get_state()
    fresh = fsapio.Simulation(
        running.scenario, running.controller, running.seed, running.safety_model
    )
    fresh.set_state(state)
    assert fresh.step_index == running.step_index
    assert np.array_equal(fresh.filter_active, running.filter_active)
    _assert_same(_trajectory(fresh, 40), _trajectory(running, 40))


def test_a_pickled_copy_steps_bit_for_bit(running) -> None:
    clone = pickle.loads(pickle.dumps(running))
    assert clone.get_state() == running.get_state()
    assert clone.scenario == running.scenario
    _assert_same(_trajectory(clone, 40), _trajectory(running, 40))


def test_copy_is_independent_and_identical(running) -> None:
    clone = copy.deepcopy(running)
    ahead = _trajectory(clone, 30)
    assert clone.step_index == running.step_index + 30
    _assert_same(ahead, _trajectory(running, 30))
    assert json.dumps(clone.metrics()) == json.dumps(running.metrics())


def test_the_random_stream_is_part_of_the_state(frame) -> None:
    scenario = fsapio.Scenario.antipodal(n=6, radius=60.0, noise=1.0)
    a = fsapio.Simulation(scenario, "pio", seed=1, safety_model=frame)
    b = fsapio.Simulation(scenario, "pio", seed=2, safety_model=frame)
    a.step(45)
    b.step(45)
    state = json.loads(a.get_state())
    state["rng"] = json.loads(b.get_state())["rng"]
    c = fsapio.Simulation(scenario, "pio", seed=1, safety_model=frame)
    c.set_state(json.dumps(state))
    # positions of a, stream of b: the next steps differ from a's
    ta, tc = _trajectory(a, 20), _trajectory(c, 20)
    assert not all(np.array_equal(x[0], y[0]) for x, y in zip(ta, tc, strict=True))


def test_controller_command_then_set_accelerations_is_the_controllers_step(frame) -> None:
    scenario = fsapio.Scenario.antipodal(n=6, radius=60.0, noise=1.0)
    a = fsapio.Simulation(scenario, "pio", seed=3, safety_model=frame)
    b = fsapio.Simulation(scenario, "pio", seed=3, safety_model=frame)
    for _ in range(70):
        a.set_accelerations(a.controller_command())
        a.step()
        b.step()
    assert a.get_state() == b.get_state()


def test_bad_states_are_refused_with_the_field_named(running) -> None:
    state = json.loads(running.get_state())
    before = running.get_state()
    with pytest.raises(fsapio.InvalidArgumentError, match="state"):
        running.set_state("{not json")
    with pytest.raises(fsapio.InvalidArgumentError, match="format"):
        running.set_state(json.dumps({**state, "format": 99}))
    with pytest.raises(fsapio.ShapeError, match=r"state\.positions"):
        running.set_state(json.dumps({**state, "positions": state["positions"][:5]}))
    with pytest.raises(fsapio.TooLargeError, match=r"state\.velocities"):
        running.set_state(json.dumps({**state, "velocities": [[1e300, 0, 0]] * 6}))
    with pytest.raises(fsapio.OutOfRangeError, match=r"state\.radii"):
        running.set_state(json.dumps({**state, "radii": [0.0] * 6}))
    with pytest.raises(TypeError, match="state"):
        running.set_state(b"bytes")  # type: ignore[arg-type]
    assert running.get_state() == before
