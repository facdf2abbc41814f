"""Agent-steps per second of fsapio's vector env against MPE2's simple_spread with the
same agents per world, and the overhead of the Python env layer over the bare engine.

Cases: 64 worlds × 10 drones and 8 worlds × 1 000 drones (antipodal circles), random
actions in the action Box. Measured, each as agent-steps/s (worlds × agents × steps /
wall time):

- ``vector env``: ``fsapio.envs.vector_env(...).step`` (one native call for all worlds);
- ``native worlds``: the same native call without the Python env layer (no rewards,
  infos or checks), to isolate the layer's overhead;
- ``Simulation loop``: one ``fsapio.Simulation`` per world, ``set_accelerations`` +
  ``step()`` each in a Python loop (the bare engine as a user would drive it);
- ``MPE2 simple_spread``: ``mpe2.simple_spread_v4.parallel_env(N=agents,
  continuous_actions=True)``, one env per world in a loop (if mpe2 is installed:
  ``pip install mpe2``; not a CI dependency).

Run: .venv/bin/python benchmarks/bench_envs.py [--seconds 3]. Not a test: the numbers
depend on the machine; ratios are printed.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import fsapio
from fsapio import envs
from fsapio.runs import calibrated_frame

CASES = [(64, 10), (8, 1000)]


def rate(step, agent_steps_per_call: int, seconds: float) -> float:
    """Agent-steps/s of ``step()`` over about ``seconds`` (after one warm-up call)."""
    step()
    calls, start = 0, time.perf_counter()
    while True:
        step()
        calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return calls * agent_steps_per_call / elapsed


def scenario_options(n: int) -> dict[str, float]:
    # The circle grows with n so that neighbour counts stay comparable.
    return {"n": n, "radius": max(60.0, 6.0 * n), "noise": 1.0}


def fsapio_rates(worlds: int, n: int, seconds: float) -> dict[str, float]:
    options = scenario_options(n)
    # One frame for every size (calibrating on a 1 000-drone run would take longer than
    # the benchmark; the frame changes the scores, not the work per step).
    frame = calibrated_frame(fsapio.Scenario.antipodal(**scenario_options(10)))
    env = envs.vector_env(
        "antipodal", worlds, scenario_options=options, safety_model=frame, max_steps=10**9
    )
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    a_max = env.family.parameters["sim.a_max"]
    actions = rng.uniform(-a_max, a_max, size=(worlds, n, 3))
    out = {"vector env": rate(lambda: env.step(actions), worlds * n, seconds)}
    native = env._worlds
    assert native is not None
    flying = np.ones((worlds, n), dtype=bool)

    def native_step() -> None:
        native.step(actions, flying, [])
        native.observations()
        native.signals()

    out["native worlds"] = rate(native_step, worlds * n, seconds)
    sims = [fsapio.Simulation(env.family.instance(w), "fsa-apf", w, frame) for w in range(worlds)]

    def loop() -> None:
        for w, sim in enumerate(sims):
            sim.set_accelerations(actions[w])
            sim.step()

    out["Simulation loop"] = rate(loop, worlds * n, seconds)
    return out


def mpe2_rate(worlds: int, n: int, seconds: float) -> float | None:
    try:
        import mpe2.simple_spread_v4 as simple_spread_v4
    except ImportError:
        return None
    games = [simple_spread_v4.parallel_env(N=n, continuous_actions=True) for _ in range(worlds)]
    for w, game in enumerate(games):
        game.reset(seed=w)
        for agent in game.possible_agents:
            game.action_space(agent).seed(w)

    def step() -> None:
        for game in games:
            if not game.agents:
                game.reset()
            game.step({a: game.action_space(a).sample() for a in game.agents})

    return rate(step, worlds * n, seconds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    args = parser.parse_args()
    print("| worlds × agents | what | agent-steps/s | vs MPE2 |")
    print("|---|---|---|---|")
    for worlds, n in CASES:
        rates = fsapio_rates(worlds, n, args.seconds)
        # MPE2 steps a world's N agents in Python with O(N²) pair loops: at 1 000 agents
        # one step takes minutes, so it is measured for the small case only.
        mpe = mpe2_rate(worlds, n, args.seconds) if n <= 100 else None
        if mpe is not None:
            rates["MPE2 simple_spread"] = mpe
        for what, value in rates.items():
            ratio = f"{value / mpe:.1f}×" if mpe else "—"
            print(f"| {worlds} × {n} | {what} | {value:,.0f} | {ratio} |")
        overhead = rates["native worlds"] / rates["vector env"]
        loop = rates["vector env"] / rates["Simulation loop"]
        print(
            f"| {worlds} × {n} | env layer: vector env time / native call time | "
            f"{overhead:.2f} | vector env / Simulation loop: {loop:.1f}× |"
        )


if __name__ == "__main__":
    main()
