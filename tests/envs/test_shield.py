"""The CBF shield: a policy that flies straight at its neighbours collides without it
and does not with it; infos say when and by how much the shield acted."""

from __future__ import annotations

import numpy as np


def _at_nearest_neighbour(env, obs):
    """Full thrust (a_max) at the nearest neighbour."""
    a_max = env.family.parameters["sim.a_max"]
    f = env.fields
    actions = {}
    for agent in env.agents:
        towards = obs[agent][f["neighbor_positions"]][:3].astype(np.float64)
        actions[agent] = a_max * towards / max(np.linalg.norm(towards), 1e-9)
    return actions


def _fly(env, seed=0):
    obs, _ = env.reset(seed=seed)
    collided, shield_steps, corrections = set(), 0, []
    while env.agents:
        obs, _, _, _, infos = env.step(_at_nearest_neighbour(env, obs))
        for agent, info in infos.items():
            if info["collided"]:
                collided.add(agent)
            shield_steps += info["shield_active"]
            corrections.append(info["shield_correction"])
    return collided, shield_steps, np.array(corrections)


def test_the_shield_prevents_the_collisions_of_a_ramming_policy(make_env) -> None:
    unshielded, steps, corrections = _fly(make_env(max_steps=300))
    assert unshielded, "the ramming policy must collide without the shield"
    assert steps == 0 and not corrections.any()
    shielded, steps, corrections = _fly(make_env(max_steps=300, shield="cbf"))
    assert shielded == set()
    assert steps > 0
    assert corrections.max() > 0.0
    # a correction never exceeds the two a_max-clipped commands apart
    a_max = make_env().family.parameters["sim.a_max"]
    assert corrections.max() <= 2 * a_max + 1e-9
