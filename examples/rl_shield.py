"""A random and a greedy-to-goal policy on fsapio's learning environment, with and
without the CBF shield: collisions, arrivals, and how often the shield acted.

The greedy policy flies at a_max straight at its target, the random one samples the
action Box; neither looks at its neighbours, so whatever keeps them apart is the
shield. Run: .venv/bin/python examples/rl_shield.py [--steps 600] [--seed 0]
Needs the `rl` extra (gymnasium, pettingzoo).
"""

from __future__ import annotations

import argparse

import numpy as np

from fsapio import envs

CASES = {
    "antipodal circle (12)": ("antipodal", {"n": 12, "radius": 100.0, "noise": 1.0}),
    "head-on crossing (2 × 8)": ("crossing", {"n": 8}),
    "forest (10, 40 cylinders)": ("forest", {"n": 10, "n_obstacles": 40}),
}


def greedy(env, obs):
    """a_max towards the current target."""
    a_max = env.family.parameters["sim.a_max"]
    to_target = env.fields["to_target"]
    out = {}
    for agent in env.agents:
        d = obs[agent][to_target].astype(np.float64)
        out[agent] = a_max * d / max(np.linalg.norm(d), 1e-9)
    return out


def random_policy(env, obs):
    """A sample of the action Box."""
    return {agent: env.action_space(agent).sample() for agent in env.agents}


def episode(env, policy, seed):
    """(collided, arrived, shield share of drone-steps) of one episode."""
    obs, _ = env.reset(seed=seed)
    for agent in env.agents:
        env.action_space(agent).seed(seed)
    collided = arrived = shield_steps = drone_steps = 0
    while env.agents:
        obs, _, _, _, infos = env.step(policy(env, obs))
        for info in infos.values():
            collided += info["collided"]
            arrived += info["arrived"]
            shield_steps += info["shield_active"]
            drone_steps += 1
    return collided, arrived, shield_steps / max(drone_steps, 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=600, help="episode length (steps)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print("| case | policy | shield | collided | arrived | shield acted |")
    print("|---|---|---|---|---|---|")
    for label, (name, options) in CASES.items():
        for policy in (greedy, random_policy):
            collisions = {}
            for shield in (None, "cbf"):
                env = envs.parallel_env(
                    name, scenario_options=options, shield=shield, max_steps=args.steps
                )
                n = len(env.possible_agents)
                collided, arrived, share = episode(env, policy, args.seed)
                collisions[shield] = collided
                print(
                    f"| {label} | {policy.__name__} | {shield or 'none'} | {collided}/{n} "
                    f"| {arrived}/{n} | {share:.1%} of drone-steps |"
                )
            # what the table shows: the shield never adds collisions
            assert collisions["cbf"] <= collisions[None], (label, policy.__name__, collisions)


if __name__ == "__main__":
    main()
