"""The PettingZoo parallel env: the API and seed tests, spaces, reset, bad input."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

with warnings.catch_warnings():
    # pettingzoo.test imports its classic envs through their deprecated creation API.
    warnings.simplefilter("ignore", DeprecationWarning)
    from pettingzoo.test import parallel_api_test, parallel_seed_test

import fsapio
from fsapio import envs


def test_passes_pettingzoo_parallel_api_test(make_env) -> None:
    env = make_env(max_steps=150)
    parallel_api_test(env, num_cycles=200)


@pytest.mark.parametrize("options", [{}, {"action": "residual", "shield": "cbf", "k": 2}])
def test_passes_pettingzoo_seed_test(make_env, options) -> None:
    parallel_seed_test(lambda: make_env(max_steps=60, **options), num_cycles=60)


def test_every_observation_is_in_its_space(make_env) -> None:
    env = make_env(max_steps=120, k=3)
    obs, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    seen = 0
    while env.agents:
        for agent, row in obs.items():
            assert row.dtype == np.float32
            assert env.observation_space(agent).contains(row), (agent, row)
            seen += 1
        actions = {a: env.action_space(a).sample() * rng.uniform() for a in env.agents}
        obs, *_ = env.step(actions)
    assert seen > 6 * 100


def test_reset_with_the_same_seed_gives_the_same_first_observation(make_env) -> None:
    env = make_env()
    first, _ = env.reset(seed=11)
    env.step({a: env.action_space(a).sample() for a in env.agents})
    again, _ = env.reset(seed=11)
    other, _ = env.reset(seed=12)
    assert all(np.array_equal(first[a], again[a]) for a in first)
    # noise = 1 m: another seed is another Monte-Carlo instance
    assert not all(np.array_equal(first[a], other[a]) for a in first)


def test_observation_fields_hold_what_the_docs_say(make_env) -> None:
    env = make_env(k=2)
    obs, _ = env.reset(seed=0)
    f = env.fields
    sim = fsapio.Simulation(env.family.instance(0), "fsa-apf", 0, env.family.safety_model)
    p, v = sim.positions, sim.velocities
    row = obs["drone_0"]
    np.testing.assert_allclose(row[f["velocity"]], v[0], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(row[f["score"]], sim.scores[:1], rtol=1e-6)
    np.testing.assert_allclose(row[f["indicators"]], sim.indicators[0], rtol=1e-5, atol=1e-5)
    distances = np.linalg.norm(p - p[0], axis=1)
    nearest = np.argsort(distances)[1:3]
    expected = (p[nearest] - p[0]).ravel()
    np.testing.assert_allclose(row[f["neighbor_positions"]], expected, rtol=1e-5, atol=1e-4)
    assert row[f["neighbor_mask"]].tolist() == [1.0, 1.0]
    assert row[f["zone"]].sum() == 1.0
    # no obstacles: the clearance is capped at R and the direction is 0
    radius = env.family.parameters["safety.perception_radius"]
    assert row[f["obstacle_clearance"]][0] == np.float32(radius)
    assert not row[f["obstacle_direction"]].any()


def test_padding_is_masked_when_fewer_than_k_neighbours() -> None:
    env = envs.parallel_env(
        "antipodal",
        scenario_options={"n": 3, "radius": 60.0},
        k=5,
    )
    obs, _ = env.reset(seed=0)
    f = env.fields
    row = obs["drone_0"]
    assert row[f["neighbor_mask"]].tolist() == [1.0, 1.0, 0.0, 0.0, 0.0]
    assert not row[f["neighbor_positions"]][6:].any()
    assert not row[f["neighbor_velocities"]][6:].any()


def test_residual_zero_flies_the_controller_bit_for_bit(make_env) -> None:
    env = make_env(action="residual")
    env.reset(seed=5)
    sim = fsapio.Simulation(env.family.instance(5), "fsa-apf", 5, env.family.safety_model)
    for _ in range(40):
        env.step({a: np.zeros(3) for a in env.agents})
    sim.step(40)
    assert json.loads(env.world_state())["positions"] == json.loads(sim.get_state())["positions"]


def test_absolute_actions_are_not_the_controller(make_env) -> None:
    env = make_env(action="absolute")
    env.reset(seed=5)
    sim = fsapio.Simulation(env.family.instance(5), "fsa-apf", 5, env.family.safety_model)
    for _ in range(10):
        env.step({a: np.zeros(3) for a in env.agents})
    sim.step(10)
    assert json.loads(env.world_state())["positions"] != json.loads(sim.get_state())["positions"]


def test_reward_is_the_documented_weighted_sum(make_env) -> None:
    weights = {"progress": 2.0, "effort": -1.0, "conflict": 0.0, "arrival": 0.0}
    env = make_env(reward=weights)
    env.reset(seed=0)
    actions = {a: np.array([1.0, -2.0, 0.5]) for a in env.agents}
    _, rewards, _, _, infos = env.step(actions)
    dt = env.family.parameters["sim.dt"]
    effort = np.sum(np.square([1.0, -2.0, 0.5])) * dt
    for a in rewards:
        expected = 2.0 * infos[a]["progress"] - effort - 100.0 * infos[a]["collided"]
        assert rewards[a] == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_drones_terminate_on_arrival_and_everyone_else_is_truncated(make_env) -> None:
    env = make_env(action="residual", max_steps=1400)
    env.reset(seed=1)
    terminated_by = {}
    truncated = set()
    while env.agents:
        _, _, term, trunc, infos = env.step({a: np.zeros(3) for a in env.agents})
        for a in term:
            if term[a]:
                terminated_by[a] = "arrived" if infos[a]["arrived"] else "collided"
            if trunc[a]:
                truncated.add(a)
    assert set(terminated_by) | truncated == set(env.possible_agents)
    assert "arrived" in terminated_by.values()


def test_bad_input_names_the_argument(make_env) -> None:
    with pytest.raises(fsapio.InvalidArgumentError, match="action"):
        make_env(action="relative")
    with pytest.raises(fsapio.InvalidArgumentError, match="shield"):
        make_env(shield="orca")
    with pytest.raises(fsapio.InvalidArgumentError, match="controller"):
        make_env(controller="nope")
    with pytest.raises(fsapio.OutOfRangeError, match="k must"):
        make_env(k=-1)
    with pytest.raises(fsapio.InvalidArgumentError, match="reward"):
        make_env(reward={"speed": 1.0})
    with pytest.raises(fsapio.NonFiniteError, match=r"reward\.effort"):
        make_env(reward={"effort": float("nan")})
    with pytest.raises(fsapio.InvalidArgumentError, match="scenario"):
        envs.parallel_env("no-such-scenario")
    env = make_env()
    with pytest.raises(fsapio.InvalidArgumentError, match="reset"):
        env.step({})
    env.reset(seed=0)
    good = {a: np.zeros(3) for a in env.agents}
    with pytest.raises(fsapio.NonFiniteError, match="drone_2"):
        env.step({**good, "drone_2": np.array([0.0, np.nan, 0.0])})
    with pytest.raises(fsapio.ShapeError, match="drone_1"):
        env.step({**good, "drone_1": np.zeros(2)})
    with pytest.raises(fsapio.InvalidArgumentError, match="drone_0"):
        env.step({a: v for a, v in good.items() if a != "drone_0"})
    with pytest.raises(fsapio.InvalidArgumentError, match="drone_99"):
        env.step({**good, "drone_99": np.zeros(3)})
