"""Trains PPO (Stable-Baselines3) on fsapio's antipodal swarm for a few thousand steps
on CPU, one policy shared by every drone, through either documented route:

- ``--route sb3`` (default): ``fsapio.envs.sb3.sb3_vec_env``, the drones of W worlds
  as the environments of an SB3 ``VecEnv``, every world stepped in one native call;
- ``--route supersuit``: PettingZoo's route, SuperSuit's ``black_death_v3`` →
  ``pettingzoo_env_to_vec_env_v1`` → ``concat_vec_envs_v1`` (W copies of the
  parallel env).

Prints the PPO timesteps (drone slots × steps, black slots included), the agent-steps
(drone-steps flown by the policy), wall and CPU time, and the mean drone return of a
deterministic evaluation (the same 2 episode seeds) before and after training; with
``--json``, one JSON line of the same numbers. A few thousand steps do not make a good
policy: the numbers say how fast it trains, not how well.

Run: .venv/bin/python examples/train_ppo.py [--route sb3|supersuit] [--steps 5000]
[--worlds 4] [--seed 0] [--threads 1] [--json]. Needs stable-baselines3 (and torch) besides the `rl`
extra; the second route needs supersuit (see docs/envs.md).
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np

from fsapio import envs

#: The scenario family: six drones swapping across a 60 m circle, 200-step episodes.
SCENARIO = "antipodal"
OPTIONS: dict[str, Any] = {
    "scenario_options": {"n": 6, "radius": 60.0, "noise": 1.0},
    "max_steps": 200,
    "shield": "cbf",
}
#: PPO's settings: short rollouts, so that a few thousand steps make several updates.
PPO_SETTINGS: dict[str, Any] = {"n_steps": 128, "batch_size": 256, "n_epochs": 4, "device": "cpu"}
#: The episode seeds of the evaluation.
EVALUATION_SEEDS = (10_000, 10_001)


def mean_return(model: Any) -> float:
    """The mean per-drone return of the deterministic policy over the evaluation seeds."""
    env = envs.parallel_env(SCENARIO, **OPTIONS)
    totals = []
    for seed in EVALUATION_SEEDS:
        obs, _ = env.reset(seed=seed)
        returns = dict.fromkeys(env.possible_agents, 0.0)
        while env.agents:
            live = list(env.agents)
            actions, _ = model.predict(np.stack([obs[a] for a in live]), deterministic=True)
            obs, rewards, *_ = env.step(dict(zip(live, actions, strict=True)))
            for agent, reward in rewards.items():
                returns[agent] += reward
        totals.extend(returns.values())
    return float(np.mean(totals))


class AgentSteps:
    """Counts the drone-steps the policy flew on the SuperSuit route (a black slot's
    info is empty, a live drone's has the env's signals)."""

    def __init__(self) -> None:
        self.count = 0

    def __call__(self, infos: list[dict[str, Any]]) -> None:
        self.count += sum("progress" in info for info in infos)


def supersuit_env(worlds: int, seed: int) -> Any:
    """PettingZoo's route to SB3 (see the module docs)."""
    import supersuit as ss

    env = envs.parallel_env(SCENARIO, **OPTIONS)
    env = ss.black_death_v3(env)
    env = ss.pettingzoo_env_to_vec_env_v1(env)
    venv = ss.concat_vec_envs_v1(env, worlds, num_cpus=0, base_class="stable_baselines3")
    # The copies are pickled from one env, generator included: seeding them here sets
    # them apart (copy i gets seed + i). SuperSuit 3.11's ConcatVecEnv has no seed(),
    # so PPO(seed=...) would fail on this route.
    venv.venv.reset(seed=seed)
    return venv


def train(route: str, steps: int, worlds: int, seed: int, threads: int = 1) -> dict[str, Any]:
    """Trains and evaluates; the numbers the module docs list. ``threads``: torch's
    (one is the fastest for these small networks on a 2-core machine)."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    torch.set_num_threads(threads)

    counter = AgentSteps()

    class CountAgentSteps(BaseCallback):
        def _on_step(self) -> bool:
            counter(self.locals["infos"])
            return True

    if route == "sb3":
        from fsapio.envs.sb3 import sb3_vec_env

        venv = sb3_vec_env(SCENARIO, worlds, **OPTIONS)
        model = PPO("MlpPolicy", venv, seed=seed, **PPO_SETTINGS)
    else:
        from stable_baselines3.common.utils import set_random_seed

        venv = supersuit_env(worlds, seed)
        set_random_seed(seed)  # what PPO(seed=...) would do, but for the env
        model = PPO("MlpPolicy", venv, **PPO_SETTINGS)
    before = mean_return(model)
    wall, cpu = time.perf_counter(), time.process_time()
    model.learn(total_timesteps=steps, callback=None if route == "sb3" else CountAgentSteps())
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    agent_steps = venv.agent_steps if route == "sb3" else counter.count
    after = mean_return(model)
    venv.close()
    return {
        "route": route,
        "timesteps": int(model.num_timesteps),
        "agent_steps": int(agent_steps),
        "wall_s": round(wall, 2),
        "cpu_s": round(cpu, 2),
        "mean_return_before": round(before, 3),
        "mean_return_after": round(after, 3),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--route", choices=("sb3", "supersuit"), default="sb3")
    parser.add_argument("--steps", type=int, default=5000, help="PPO timesteps (default 5000)")
    parser.add_argument("--worlds", type=int, default=4, help="worlds (copies) trained on")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    parser.add_argument("--json", action="store_true", help="print one JSON line")
    args = parser.parse_args()
    result = train(args.route, args.steps, args.worlds, args.seed, args.threads)
    if args.json:
        print(json.dumps(result))
        return
    print(
        f"{result['route']}: {result['timesteps']} PPO timesteps, {result['agent_steps']} "
        f"agent-steps in {result['wall_s']} s wall ({result['cpu_s']} s CPU); mean drone "
        f"return {result['mean_return_before']} before, {result['mean_return_after']} after"
    )


if __name__ == "__main__":
    main()
