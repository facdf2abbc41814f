"""Simulator throughput from Python, in agent-steps per second.

* the whole paper scenario (200 s at Δt = 0.05 s, 8 drones) under each controller,
  with and without the calibration run of the frozen frame;
* short antipodal runs (1 s = 20 steps) at N = 100, 1 000, 10 000 drones at constant
  density (30 m between neighbours on the circle), frame given, record_every = 20;
* the zones firing (``--fire``, the speed target of the FSA-PIO issue): the 1 000-drone
  antipodal circle at the same density with the default frame calibrated on its
  100-drone version (calibrating on the 1 000 itself flies one 12 800-step APF flight
  whose crowd puts ~1 000 drones in every perception radius: minutes), flown under
  fsa-apf until the high-risk share first exceeds 10%; from the last state with a
  share ≤ 10% (``Simulation.get_state``), fsa-apf and fsa-pio each fly 20 steps, timed
  (the same state, frame and seed; interleaved, fsa-apf then fsa-pio in each round),
  with the high-risk share printed and the ratio taken of CPU time (all threads of the
  process, ``time.process_time``) beside the wall-time ratio.

Run: .venv/bin/python benchmarks/bench_simulator.py   (best of --repeats runs)
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time

import numpy as np

import fsapio


def best_of(repeats: int, call) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="antipodal up to N = 1 000 only")
    parser.add_argument("--fire", action="store_true", help="only the zones-firing window")
    args = parser.parse_args()
    print(f"machine : {platform.platform()} ({platform.machine()}), {os.cpu_count()} CPUs")
    print(
        f"python  : {platform.python_version()}, numpy {np.__version__}, "
        f"fsapio {fsapio.__version__}"
    )

    paper = fsapio.Scenario.paper(seed=0)
    steps = round(paper.parameters()["sim.duration"] / paper.parameters()["sim.dt"])
    frame = fsapio.simulate(paper, "apf", record_every=steps).safety_model
    print(f"\npaper scenario: {paper.n_drones} drones x {steps} steps")
    print(
        f"{'controller':10s} {'with calibration s':>20s} {'frame given s':>15s} "
        f"{'agent-steps/s':>15s}"
    )
    for controller in fsapio.CONTROLLER_NAMES:
        full = best_of(args.repeats, lambda c=controller: fsapio.simulate(paper, c))
        given = best_of(
            args.repeats, lambda c=controller: fsapio.simulate(paper, c, safety_model=frame)
        )
        print(f"{controller:10s} {full:20.4f} {given:15.4f} {paper.n_drones * steps / given:15.3g}")

    if args.fire:
        fire_window(args.repeats)
        return
    sizes = (100, 1000) if args.quick else (100, 1000, 10000)
    print("\nantipodal, 20 steps, frame given (the general frame)")
    print(f"{'N':>7s} {'controller':10s} {'ms/step':>10s} {'agent-steps/s':>15s}")
    for n in sizes:
        scenario = fsapio.Scenario.antipodal(n=n, radius=30.0 * n / (2 * math.pi), noise=4.0)
        scenario = scenario.with_parameters({"sim.duration": 1.0})
        model = fsapio.general_frame(scenario)
        for controller in fsapio.CONTROLLER_NAMES:
            seconds = best_of(
                args.repeats,
                lambda s=scenario, c=controller, m=model: fsapio.simulate(
                    s, c, record_every=20, safety_model=m
                ),
            )
            per_step = seconds / 20
            print(f"{n:7d} {controller:10s} {1e3 * per_step:10.3f} {n / per_step:15.3g}")


def fire_window(repeats: int, n: int = 1000) -> None:
    """fsa-pio vs fsa-apf from one 1 000-drone state with ≤ 10% of drones high-risk."""
    spacing = 30.0
    scenario = fsapio.Scenario.antipodal(n=n, radius=spacing * n / (2 * math.pi), noise=4.0)
    small = fsapio.Scenario.antipodal(n=100, radius=spacing * 100 / (2 * math.pi), noise=4.0)
    frame = fsapio.runs.calibrated_frame(small)
    sim = fsapio.Simulation(scenario, "fsa-apf", safety_model=frame)
    state, share, when = sim.get_state(), 0.0, 0.0
    while sim.step_index < sim.total_steps:
        sim.step(20)
        now = float(np.mean(sim.zones == 2))
        if now > 0.10:
            break
        if now >= share:
            state, share, when = sim.get_state(), now, sim.time
    print(
        f"\nzones firing: antipodal N = {n}, frame calibrated on N = 100 ({frame.calibration}); "
        f"state at t = {when:.0f} s, high-risk share {share:.3f}; 20 steps, best of {repeats}"
    )
    controllers = ("fsa-apf", "fsa-pio")
    wall = {c: math.inf for c in controllers}
    cpu = {c: math.inf for c in controllers}
    share_after = {}
    for _ in range(repeats):
        for controller in controllers:  # interleaved: A B A B
            run = fsapio.Simulation(scenario, controller, safety_model=frame)
            run.set_state(state)
            start, cpu_start = time.perf_counter(), time.process_time()
            run.step(20)
            wall[controller] = min(wall[controller], (time.perf_counter() - start) / 20)
            cpu[controller] = min(cpu[controller], (time.process_time() - cpu_start) / 20)
            share_after[controller] = float(np.mean(run.zones == 2))
    for controller in controllers:
        print(
            f"{controller:8s} {1e3 * wall[controller]:9.2f} ms/step wall, "
            f"{1e3 * cpu[controller]:9.2f} ms/step CPU   high-risk share after 20 steps "
            f"{share_after[controller]:.3f}"
        )
    print(
        f"fsa-pio / fsa-apf: {cpu['fsa-pio'] / cpu['fsa-apf']:.1f}x CPU "
        f"({wall['fsa-pio'] / wall['fsa-apf']:.1f}x wall; target ≤ 3x)"
    )


if __name__ == "__main__":
    main()
