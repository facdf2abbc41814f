"""The SB3 adapter's slots against SB3's conventions, as a program: run by
tests/envs/test_sb3.py in a subprocess, so that torch (which stable-baselines3 imports)
never loads into the test process, where its deprecated attributes warn in other tests'
garbage-collector scans. Exits 0 when every check holds."""

from __future__ import annotations

import numpy as np

import fsapio
from fsapio.envs.sb3 import FsapioSB3VecEnv, sb3_vec_env


def _pair_and_bystanders() -> fsapio.Scenario:
    """Drones 0 and 1 fly head-on into each other; 2 and 3 float far away, 200 m from
    their targets."""
    return fsapio.Scenario(
        np.array([[0.0, 0.0, 10.0], [6.0, 0.0, 10.0], [0.0, 300.0, 10.0], [0.0, -300.0, 10.0]]),
        np.array([[5.0, 0.0, 0.0], [-5.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]),
        goals=np.array(
            [[50.0, 0.0, 10.0], [-50.0, 0.0, 10.0], [200.0, 300.0, 10.0], [200.0, -300.0, 10.0]]
        ),
    )


def check_slots_follow_sb3_conventions() -> None:
    venv = sb3_vec_env(_pair_and_bystanders(), 2, max_steps=30)
    assert isinstance(venv, FsapioSB3VecEnv) and venv.num_envs == 8
    venv.seed(3)
    obs = venv.reset()
    assert obs.shape == (8, venv.observation_space.shape[0])
    ahead = np.zeros((8, 3), dtype=np.float32)
    ahead[[0, 4]] = [8.0, 0.0, 0.0]  # drone 0 of each world rams drone 1
    ahead[[1, 5]] = [-8.0, 0.0, 0.0]
    ended_at, black, episodes = {}, set(), []
    for t in range(30):
        obs, rewards, dones, infos = venv.step(ahead)
        for slot in np.flatnonzero(dones):
            info = infos[slot]
            assert "terminal_observation" in info
            if info.get("black"):
                black.add(slot)
                assert not info["terminal_observation"].any() and "episode" not in info
            else:
                ended_at.setdefault(slot, t)
                episodes.append(info["episode"])
                assert info["TimeLimit.truncated"] == (t == 29)
        for slot, t_end in ended_at.items():
            if t_end < t < 29:  # black until the world's episode ends
                assert not obs[slot].any() and rewards[slot] == 0.0
    # the rammers end early (collision), the bystanders at the truncation (step 30);
    # the rammers' slots are then black and end with their world
    assert all(ended_at[s] < 29 for s in (0, 1, 4, 5))
    assert all(ended_at[s] == 29 for s in (2, 3, 6, 7))
    assert black == {0, 1, 4, 5}
    assert all(e["r"] < -50 for e in episodes[:4])  # the collision penalty
    assert venv.agent_steps == sum(e["l"] for e in episodes)


def check_render_tiles_one_frame_per_world() -> None:
    venv = sb3_vec_env(_pair_and_bystanders(), 3, render_mode="rgb_array")
    venv.reset()
    assert len(venv.get_images()) == 3
    assert venv.render().shape == (2 * 480, 2 * 640, 3)  # SB3 tiles 3 frames 2 × 2


if __name__ == "__main__":
    check_slots_follow_sb3_conventions()
    check_render_tiles_one_frame_per_world()
    print("ok")
