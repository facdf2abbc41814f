"""Big swarms: fsapio `apf` / `fsa-apf` steps against ORCA (pyrvo `do_step`), scaling
from N = 1 000 to 100 000, 1 vs 2 threads, and the engine's memory per drone.

Geometries (the same in `crates/fsapio-core/examples/swarm_step/main.rs`), both planar and
both capped to the 10 nearest neighbours (ORCA's maxNeighbors = 10):

* circle: the antipodal circle, 30 m between neighbours on the circle, R = 300 m;
* crossing: uniform random in a square at 25 m spacing (one drone per 625 m²), each
  bound for its mirror image through the centre, R = 60 m (≈ 18 drones within R).

ORCA gets the same agents, neighbour distance R, maxNeighbors 10, radius 8.25 m
(`fsapio.orca`), time horizon 5 s; only `do_step` is timed (its per-agent Python calls
are timed apart). fsapio is timed through `fsapio.Simulation.step(k)` (in the general
frame of the row layout: the swarms' own R and cap would have them calibrated on
themselves first, and a frame's cost does not depend on its values), in a subprocess
per thread count (``RAYON_NUM_THREADS``). The contestants of a row are interleaved:
``--repeats`` rounds of ORCA, fsapio on 1 thread, fsapio on 2 threads, each round a few
steps from the initial state, and each figure is the best round. Every time is both
wall and CPU time (the process's CPU time over all its threads, ``time.process_time``):
on a shared machine the wall time of a round also counts the other processes, its CPU
time does not, so the ratios are taken of CPU time and the wall ratios printed beside
them. fsapio's first step is not timed (it sizes the buffers that every later step
reuses), and ORCA's rounds reuse one simulator reset to the initial state, so its best
round is warm too: both are timed in their steady state. The engine's memory is the
growth of the process's peak resident set from just before the Simulation is built
(Linux resets the peak through ``/proc/self/clear_refs``; elsewhere the peak since the
process started is the baseline).

Run: .venv/bin/python benchmarks/bench_swarm.py [--sizes 1000 10000 100000] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time

import numpy as np
from timing import WORST, Timing

import fsapio

ORCA_RADIUS = 8.25
MAX_NEIGHBORS = 10
#: The general frame of the swarms' row layout (9 columns: no obstacles).
FRAME = fsapio.general_frame(fsapio.Scenario.antipodal(n=8, radius=40.0))


def swarm(kind: str, n: int) -> fsapio.Scenario:
    """The benchmark scenario ``kind`` ("circle" or "crossing") with ``n`` drones."""
    if kind == "circle":
        scenario = fsapio.Scenario.antipodal(n=n, radius=30.0 * n / (2 * np.pi), seed=1, noise=4.0)
        radius = 300.0
    elif kind == "crossing":
        side = 25.0 * np.sqrt(n)
        rng = np.random.default_rng(1)
        positions = np.column_stack([rng.uniform(0, side, (n, 2)), np.full(n, 60.0)])
        # as Scenario::dense_crossing: a drone within two body radii (2 m) of an earlier
        # one is drawn again (no scenario may start with bodies overlapping)
        while (overlap := fsapio._fsapio.first_overlap(positions, np.ones(n))) is not None:
            positions[overlap[1], :2] = rng.uniform(0, side, 2)
        goals = 2 * np.array([side / 2, side / 2, 60.0]) - positions
        scenario = fsapio.Scenario(positions, goals=goals, name="crossing")
        radius = 60.0
    else:
        raise ValueError(kind)
    return scenario.with_parameters(
        {"safety.max_neighbors": MAX_NEIGHBORS, "safety.perception_radius": radius}
    )


def steps_for(n: int) -> int:
    return max(3, min(20, 200_000 // n))


def best_of(repeats: int, call) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        best = min(best, time.perf_counter() - start)
    return best


def fsapio_worker(kind: str, n: int, controllers: list[str]) -> dict:
    """Wall and CPU seconds per step of each controller, one round (run in a subprocess
    with its thread count)."""
    scenario = swarm(kind, n)
    steps = steps_for(n)
    out = {}
    for controller in controllers:
        sim = fsapio.Simulation(scenario, controller, safety_model=FRAME)
        sim.step()  # untimed: the first step sizes the per-thread buffers
        wall, cpu = time.perf_counter(), time.process_time()
        sim.step(steps)
        out[controller] = Timing(
            (time.perf_counter() - wall) / steps, (time.process_time() - cpu) / steps
        )._asdict()
    return out


def peak_rss() -> int:
    """The process's peak resident set (Linux: ``VmHWM``, which ``reset_peak_rss``
    resets), bytes."""
    try:
        with open("/proc/self/status") as status:
            line = next(line for line in status if line.startswith("VmHWM:"))
        return int(line.split()[1]) * 1024
    except (OSError, StopIteration, ValueError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def reset_peak_rss() -> int:
    """Resets the peak resident set to the current one (Linux) and returns it, bytes;
    elsewhere returns the peak so far."""
    try:
        with open("/proc/self/clear_refs", "w") as refs:
            refs.write("5")
    except OSError:
        pass
    return peak_rss()


def memory_worker(n: int) -> dict:
    """Peak RSS growth from building and stepping an N-drone Simulation, bytes."""
    scenario = swarm("circle", n)
    before = reset_peak_rss()
    sim = fsapio.Simulation(scenario, "fsa-apf", safety_model=FRAME)
    sim.step(3)
    return {"bytes": peak_rss() - before}


def run_worker(args: list[str], threads: int) -> dict:
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    command = [sys.executable, __file__, "--worker", *args]
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


class Orca:
    """ORCA (pyrvo) on one benchmark swarm, reset to the initial state for each round."""

    def __init__(self, kind: str, n: int) -> None:
        import pyrvo

        self.scenario = swarm(kind, n)
        p = self.scenario.parameters()
        self.sim = pyrvo.RVOSimulator(
            p["sim.dt"], p["safety.perception_radius"], MAX_NEIGHBORS, 5.0, 5.0,
            ORCA_RADIUS, p["sim.v_max"],
        )  # fmt: skip
        for x, y, _ in self.scenario.positions:
            self.sim.add_agent((float(x), float(y)))
        self.n, self.steps = n, steps_for(n)

    def round(self) -> tuple[Timing, Timing]:
        """One round: per step, ``do_step`` and ORCA's per-agent Python calls."""
        sim, n, goals = self.sim, self.n, self.scenario.goals
        for i, (x, y, _) in enumerate(self.scenario.positions):
            sim.set_agent_position(i, (float(x), float(y)))
            sim.set_agent_velocity(i, (0.0, 0.0))
        step = [0.0, 0.0]
        calls = [0.0, 0.0]
        for _ in range(self.steps):
            start = (time.perf_counter(), time.process_time())
            positions = np.array([sim.get_agent_position(i).to_tuple() for i in range(n)])
            preferred = goals[:, :2] - positions
            speed = np.linalg.norm(preferred, axis=1, keepdims=True)
            preferred *= np.minimum(1.0, 10.0 / np.maximum(speed, 1e-300))
            for i in range(n):
                sim.set_agent_pref_velocity(i, (float(preferred[i, 0]), float(preferred[i, 1])))
            middle = (time.perf_counter(), time.process_time())
            sim.do_step()
            end = (time.perf_counter(), time.process_time())
            for k in range(2):
                step[k] += end[k] - middle[k]
                calls[k] += middle[k] - start[k]
        return (
            Timing(step[0] / self.steps, step[1] / self.steps),
            Timing(calls[0] / self.steps, calls[1] / self.steps),
        )


def step_overhead(repeats: int) -> tuple[float, float, float]:
    """The paper scenario (8 drones) and the 1 000-drone circle: seconds per step
    through ``step(1)`` called once per step and through one ``step(k)`` call, and
    the difference (the Python call's overhead) in seconds."""
    paper = fsapio.Scenario.paper(seed=0)
    frame = fsapio.simulate(paper, "apf", record_every=10**9).safety_model
    k = 2000

    def one_by_one() -> None:
        sim = fsapio.Simulation(paper, "fsa-apf", safety_model=frame)
        for _ in range(k):
            sim.step()

    def at_once() -> None:
        fsapio.Simulation(paper, "fsa-apf", safety_model=frame).step(k)

    single = best_of(repeats, one_by_one) / k
    batch = best_of(repeats, at_once) / k
    return single, batch, single - batch


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            cpu = next(line.split(":", 1)[1].strip() for line in info if "model name" in line)
    except (OSError, StopIteration):
        pass
    return f"{platform.platform()}, {cpu}, {os.cpu_count()} CPUs"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", help="also write the tables as Markdown to this file")
    parser.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        if args.worker[0] == "memory":
            print(json.dumps(memory_worker(int(args.worker[1]))))
        else:
            kind, n, *controllers = args.worker
            print(json.dumps(fsapio_worker(kind, int(n), controllers)))
        return

    lines = [
        "# Big-swarm benchmark (`make bench`; written by benchmarks/bench_swarm.py)",
        "",
        f"command: `{' '.join(['.venv/bin/python', 'benchmarks/bench_swarm.py', *sys.argv[1:]])}`",
        "",
        f"machine: {machine()}",
        f"python {platform.python_version()}, numpy {np.__version__}, fsapio {fsapio.__version__}",
        "",
        "Shared machine: timings vary by up to 2x between runs; compare within a row.",
        "",
        "Ratios are of CPU time (wall-time ratio in brackets); ×: how many times "
        "faster than ORCA's do_step on one thread.",
        "",
        "| scenario | N | steps | ORCA do_step ms (cpu) | ORCA Python calls ms "
        "| apf 1 thr ms (cpu) | fsa-apf 1 thr ms (cpu) | fsa-apf 2 thr ms (cpu) "
        "| fsa-apf 2 thr agent-steps/s | fsa-apf vs ORCA 1 thr | fsa-apf vs ORCA 2 thr "
        "| 2 thr / 1 thr wall | apf vs ORCA 1 thr |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    print("\n".join(lines), flush=True)

    def ms(t: Timing) -> str:
        return f"{t.wall * 1e3:.2f} ({t.cpu * 1e3:.2f})"

    def ratio(a: Timing, b: Timing) -> str:
        return f"{a.cpu / b.cpu:.2f}x ({a.wall / b.wall:.2f}x)"

    per_agent = {}
    for kind in ("circle", "crossing"):
        for n in args.sizes:
            orca_runner = Orca(kind, n)
            orca = calls = apf = one = two = WORST
            for _ in range(args.repeats):  # interleaved: ORCA, 1 thread, 2 threads
                step, python = orca_runner.round()
                orca, calls = orca.best(step), calls.best(python)
                first = run_worker([kind, str(n), "apf", "fsa-apf"], 1)
                apf = apf.best(Timing(**first["apf"]))
                one = one.best(Timing(**first["fsa-apf"]))
                two = two.best(Timing(**run_worker([kind, str(n), "fsa-apf"], 2)["fsa-apf"]))
            per_agent[kind, n] = (one.cpu / n, two.wall / n)
            row = (
                f"| {kind} | {n} | {steps_for(n)} | {ms(orca)} | {calls.wall * 1e3:.2f} "
                f"| {ms(apf)} | {ms(one)} | {ms(two)} "
                f"| {n / two.wall:.3g} | {ratio(orca, one)} "
                f"| {orca.wall / two.wall:.2f}x wall | {one.wall / two.wall:.2f}x "
                f"| {ratio(orca, apf)} |"
            )
            lines.append(row)
            print(row, flush=True)
    lines += ["", "Scaling of fsa-apf, µs per agent-step (flat = linear):", ""]
    lines += [
        "| scenario | N | 1 thread CPU | 2 threads wall | 1 thread vs smallest N |",
        "|---|---|---|---|---|",
    ]
    for kind in ("circle", "crossing"):
        base = per_agent[kind, args.sizes[0]][0]
        for n in args.sizes:
            one, two = per_agent[kind, n]
            lines.append(
                f"| {kind} | {n} | {one * 1e6:.3f} | {two * 1e6:.3f} | {one / base:.2f}x |"
            )
    n_memory = max(args.sizes)
    memory = run_worker(["memory", str(n_memory)], 2)["bytes"]
    lines += [
        "",
        f"Engine memory (peak RSS growth of building and stepping an fsa-apf Simulation of "
        f"the {n_memory}-drone circle, no recording): {memory / 2**20:.1f} MiB, "
        f"{memory / n_memory:.0f} bytes per drone.",
    ]
    single, batch, overhead = step_overhead(args.repeats)
    lines += [
        "",
        f"Python step() overhead (paper scenario, 8 drones, fsa-apf): {single * 1e6:.1f} µs per "
        f"step via step() once per step, {batch * 1e6:.1f} µs per step via one step(2000): "
        f"{overhead * 1e6:.1f} µs per call, {overhead / batch:.2f}x of an 8-drone step, "
        f"{overhead / (per_agent['circle', args.sizes[0]][0] * args.sizes[0]):.4f}x of a "
        f"{args.sizes[0]}-drone circle step.",
    ]
    print("\n".join(lines[-(2 * len(args.sizes) + 8) :]))
    if args.out:
        with open(args.out, "w") as handle:
            handle.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
