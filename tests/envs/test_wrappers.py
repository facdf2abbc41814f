"""The common wrappers' routes for agents that leave: PettingZoo's convention (a step
with no agent left is a no-op returning empty dicts) and SuperSuit's
black_death_v3 → pettingzoo_env_to_vec_env_v1 → concat_vec_envs_v1 (the pinned 3.11.0,
whose black death ends an episode only on that empty step)."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

from fsapio import envs

from .conftest import FAMILY

ss = pytest.importorskip("supersuit")


def test_a_step_after_every_drone_has_finished_is_a_no_op(make_env) -> None:
    env = make_env(max_steps=5)
    env.reset(seed=0)
    while env.agents:
        env.step({a: np.zeros(3) for a in env.agents})
    state = env.world_state()
    for _ in range(3):
        assert env.step({}) == ({}, {}, {}, {}, {})
    assert env.world_state() == state
    with pytest.raises(Exception, match="every agent has finished"):
        env.step({"drone_0": np.zeros(3)})
    env.reset(seed=1)
    assert len(env.agents) == 6


def _supersuit_route(make_env, copies, max_steps):
    env = make_env(max_steps=max_steps)
    env.reset(seed=0)  # as PettingZoo's tutorial does before wrapping
    env = ss.black_death_v3(env)
    env = ss.pettingzoo_env_to_vec_env_v1(env)
    return ss.concat_vec_envs_v1(env, copies, num_cpus=0, base_class="gymnasium")


def test_supersuit_black_death_route_ends_and_resets_episodes(make_env) -> None:
    venv = _supersuit_route(make_env, copies=2, max_steps=12)
    obs, _ = venv.reset(seed=3)
    assert obs.shape[0] == 12  # 2 copies × 6 drones
    ends = []
    for t in range(40):
        obs, _rewards, terminations, truncations, _infos = venv.step(np.zeros((12, 3), np.float32))
        done = terminations | truncations
        if done.any():
            ends.append(t)
            assert done.all()  # black death ends every agent of a copy together
    # 12 steps truncate every drone; SuperSuit 3.11 sees the end on the next (empty) step
    assert ends == [12, 25, 38]


def test_black_death_zeroes_the_drones_that_finished(make_env) -> None:
    """A ramming pair terminates early; until the episode ends its slots are black
    (observation 0, reward 0) while the others still fly."""
    venv = _supersuit_route(make_env, copies=1, max_steps=400)
    obs, _ = venv.reset(seed=0)
    a_max = 8.0
    black_seen = False
    for _ in range(400):
        rows = obs.reshape(6, -1)
        towards = rows[:, 6:9]  # neighbor_positions of the nearest (k = 4)
        norms = np.linalg.norm(towards, axis=1, keepdims=True)
        actions = (a_max * towards / np.maximum(norms, 1e-9)).astype(np.float32)
        obs, rewards, terminations, truncations, infos = venv.step(actions)
        if (terminations | truncations).any():
            break
        black = [i for i, info in enumerate(infos) if not info]
        if black and len(black) < 6:
            black_seen = True
            assert not obs[black].any() and not rewards[black].any()
    assert black_seen


def test_copies_share_nothing_and_are_set_apart_by_a_seeded_reset(make_env) -> None:
    env = make_env()
    env.reset(seed=5)
    twins = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    for twin in twins:
        assert twin.agents == [] and twin._worlds is None  # the episode is not copied
        with pytest.raises(Exception, match="reset"):
            twin.step({})
    # the same generator: the same next episode
    first = [t.reset()[0]["drone_0"] for t in twins]
    assert np.array_equal(*first)
    venv = _supersuit_route(make_env, copies=3, max_steps=10)
    obs, _ = venv.reset(seed=7)  # copy i gets seed 7 + i
    per_copy = obs.reshape(3, 6, -1)
    assert not np.array_equal(per_copy[0], per_copy[1])
    assert not np.array_equal(per_copy[1], per_copy[2])


def test_vector_env_same_step_mode_holds_the_final_observations(frame) -> None:
    vec = envs.vector_env(
        "antipodal",
        2,
        scenario_options=FAMILY,
        safety_model=frame,
        max_steps=4,
        autoreset_mode="same_step",
    )
    vec.reset(seed=0)
    for _ in range(3):
        obs, *_ = vec.step(np.ones((2, 6, 3)))
    last = obs
    obs, rewards, _terminated, truncated, infos = vec.step(np.ones((2, 6, 3)))
    assert truncated.all() and infos["_final_obs"].all()
    assert infos["final_obs"][0].shape == last[0].shape
    assert not np.array_equal(infos["final_obs"][0], obs[0])  # obs: the new episode
    np.testing.assert_allclose(rewards, infos["final_info"]["drone_rewards"].sum(axis=1))
    assert infos["active"].all() and not vec.finished.any()
    # the next step flies the new episodes (no reset step in this mode)
    _, rewards, *_ = vec.step(np.ones((2, 6, 3)))
    assert rewards.any()
