"""The Gymnasium vector env: spaces, batching, the parallel env's definitions,
next-step autoreset, seeding, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, VectorEnv

import fsapio
from fsapio import envs

from .conftest import FAMILY


@pytest.fixture
def make_vec(frame):
    def make(num_envs=3, **options):
        return envs.vector_env(
            "antipodal", num_envs, scenario_options=FAMILY, safety_model=frame, **options
        )

    return make


def test_is_a_gymnasium_vector_env_with_batched_spaces(make_vec) -> None:
    env = make_vec(num_envs=3, k=2)
    assert isinstance(env, VectorEnv)
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert env.num_envs == 3
    d = env.fields["indicators"].stop
    assert env.single_observation_space.shape == (6, d)
    assert env.observation_space.shape == (3, 6, d)
    assert env.single_action_space.shape == (6, 3)
    assert env.action_space.shape == (3, 6, 3)
    obs, infos = env.reset(seed=0)
    assert obs.shape == (3, 6, d) and obs.dtype == np.float32
    assert env.observation_space.contains(obs)
    env.action_space.seed(0)
    for _ in range(30):
        obs, rewards, terminated, truncated, infos = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        assert rewards.shape == (3,) and rewards.dtype == np.float64
        assert terminated.shape == truncated.shape == (3,)
        assert infos["drone_rewards"].shape == (3, 6) and infos["_drone_rewards"].all()
        np.testing.assert_allclose(rewards, infos["drone_rewards"].sum(axis=1))
    env.close()


def test_world_w_is_the_parallel_env_with_seed_s_plus_w(make_vec, make_env) -> None:
    vec = make_vec(num_envs=2, action="residual", shield="cbf")
    par = make_env(action="residual", shield="cbf")
    obs, _ = vec.reset(seed=20)
    first, _ = par.reset(seed=21)
    assert np.array_equal(obs[1], np.stack([first[a] for a in par.possible_agents]))
    rng = np.random.default_rng(1)
    for _ in range(25):
        actions = rng.uniform(-2, 2, size=(2, 6, 3))
        obs, rewards, _, _, infos = vec.step(actions)
        step = par.step({a: actions[1, i] for i, a in enumerate(par.possible_agents)})
        assert np.array_equal(obs[1], np.stack([step[0][a] for a in par.possible_agents]))
        assert rewards[1] == pytest.approx(sum(step[1].values()), rel=1e-12)
        shield = [step[4][a]["shield_active"] for a in par.possible_agents]
        assert infos["shield_active"][1].tolist() == shield


def test_same_seed_same_first_observations(make_vec) -> None:
    env = make_vec()
    a, _ = env.reset(seed=4)
    env.step(np.zeros((3, 6, 3)))
    b, _ = env.reset(seed=4)
    c, _ = env.reset(seed=[4, 5, 6])
    assert np.array_equal(a, b) and np.array_equal(a, c)
    assert not np.array_equal(a[0], a[1])


def test_next_step_autoreset(make_vec) -> None:
    env = make_vec(num_envs=2, max_steps=4)
    env.reset(seed=0)
    for _ in range(3):
        _, _, terminated, truncated, _ = env.step(np.ones((2, 6, 3)))
        assert not truncated.any()
    _, _, terminated, truncated, _ = env.step(np.ones((2, 6, 3)))
    assert truncated.all() and not terminated.any()
    obs, rewards, terminated, truncated, infos = env.step(np.ones((2, 6, 3)))
    # the reset step: no reward, not done, every drone active again, time 0 again
    assert not rewards.any() and not terminated.any() and not truncated.any()
    assert infos["active"].all()
    assert [json.loads(env.world_state(w))["step_index"] for w in range(2)] == [0, 0]
    assert env.observation_space.contains(obs)
    _, _, _, truncated, _ = env.step(np.ones((2, 6, 3)))
    assert not truncated.any()


def test_bad_input_names_the_argument(make_vec) -> None:
    with pytest.raises(fsapio.OutOfRangeError, match="num_envs"):
        make_vec(num_envs=0)
    env = make_vec()
    with pytest.raises(fsapio.InvalidArgumentError, match="reset"):
        env.step(np.zeros((3, 6, 3)))
    env.reset(seed=0)
    with pytest.raises(fsapio.ShapeError, match="actions"):
        env.step(np.zeros((3, 6)))
    bad = np.zeros((3, 6, 3))
    bad[2, 4, 1] = np.inf
    with pytest.raises(fsapio.NonFiniteError, match="world 2, drone 4"):
        env.step(bad)
    with pytest.raises(fsapio.InvalidArgumentError, match="seed"):
        env.reset(seed=[1, 2])
