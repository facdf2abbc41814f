"""Agent-steps per second of fsapio's vector env against MPE2's simple_spread with the
same agents per world, and the overhead of the Python env layer over the bare engine.

Cases: 64 worlds × 10 drones and 8 worlds × 1 000 drones (antipodal circles), random
actions in the action Box. Measured, each as agent-steps/s (worlds × agents × steps /
CPU time of this process, wall time beside it), the contestants interleaved in rounds
(``benchmarks/timing.py``):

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
from collections.abc import Callable

import numpy as np
from timing import interleaved_per_call, ratio

import fsapio
from fsapio import envs
from fsapio.runs import calibrated_frame

CASES = [(64, 10), (8, 1000)]


def scenario_options(n: int) -> dict[str, float]:
    # The circle grows with n so that neighbour counts stay comparable.
    return {"n": n, "radius": max(60.0, 6.0 * n), "noise": 1.0}


def fsapio_steps(worlds: int, n: int) -> dict[str, Callable[[], object]]:
    """One step of every world, per contestant (module docs)."""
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
    out: dict[str, Callable[[], object]] = {"vector env": lambda: env.step(actions)}
    native = env._worlds
    assert native is not None
    flying = np.ones((worlds, n), dtype=bool)

    def native_step() -> None:
        native.step(actions, flying, [])
        native.observations()
        native.signals()

    out["native worlds"] = native_step
    sims = [fsapio.Simulation(env.family.instance(w), "fsa-apf", w, frame) for w in range(worlds)]

    def loop() -> None:
        for w, sim in enumerate(sims):
            sim.set_accelerations(actions[w])
            sim.step()

    out["Simulation loop"] = loop
    return out


def mpe2_step(worlds: int, n: int) -> Callable[[], object] | None:
    """One step of every MPE2 world (None without mpe2)."""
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

    return step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds")
    args = parser.parse_args()
    print(
        f"Contestants interleaved, {args.rounds} rounds of {args.seconds / args.rounds:.1f} s "
        "each, best round; agent-steps/s of CPU time (of wall time in brackets); ratios of "
        "CPU time."
    )
    print()
    print("| worlds × agents | what | agent-steps/s CPU (wall) | vs MPE2 |")
    print("|---|---|---|---|")
    for worlds, n in CASES:
        steps = fsapio_steps(worlds, n)
        # MPE2 steps a world's N agents in Python with O(N²) pair loops: at 1 000 agents
        # one step takes minutes, so it is measured for the small case only.
        mpe = mpe2_step(worlds, n) if n <= 100 else None
        if mpe is not None:
            steps["MPE2 simple_spread"] = mpe
        timings = {
            what: timing.per(worlds * n)
            for what, timing in interleaved_per_call(args.rounds, args.seconds, steps).items()
        }
        reference = timings.get("MPE2 simple_spread")
        for what, timing in timings.items():
            versus = ratio(reference, timing) if reference else "—"
            print(
                f"| {worlds} × {n} | {what} | {1 / timing.cpu:,.0f} ({1 / timing.wall:,.0f}) "
                f"| {versus} |"
            )
        layer = ratio(timings["vector env"], timings["native worlds"])
        loop = ratio(timings["Simulation loop"], timings["vector env"])
        print(
            f"| {worlds} × {n} | env layer: vector env time / native call time | {layer} "
            f"| Simulation loop / vector env: {loop} |"
        )


if __name__ == "__main__":
    main()
