"""A 40-run ``compare`` of the paper scenario on 1 and on 2 threads.

``fsapio.compare`` runs its Monte-Carlo runs in parallel (rayon, GIL released). This
times ``compare("paper", controllers=(C,), runs=40)`` for each controller C with
``RAYON_NUM_THREADS=1`` and ``=2`` — each in its own subprocess, because rayon sizes its
pool once per process — and prints the ratio. The frame is fitted once beforehand and
handed to every call (``safety_model=``), so the time is the runs' own; the calibration
is timed apart. Best of ``--repeats`` (by wall time: the speed-up of a second thread is a
wall-time figure); the CPU time of the process is printed beside it, so that the second
thread's cost shows (CPU / wall: how busy the threads were).

Run: .venv/bin/python benchmarks/bench_compare.py [--runs 40] [--controllers fsa-apf pio]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import textwrap

_WORKER = textwrap.dedent(
    """
    import json, sys, time
    import fsapio

    controllers, runs, repeats = sys.argv[1].split(","), int(sys.argv[2]), int(sys.argv[3])
    start = time.perf_counter()
    frame = fsapio.calibrate(fsapio.Scenario.paper())
    out = {"calibration": time.perf_counter() - start}
    for controller in controllers:
        best = (float("inf"), float("inf"))
        for _ in range(repeats):
            wall, cpu = time.perf_counter(), time.process_time()
            fsapio.compare("paper", (controller,), runs=runs, seed=0, safety_model=frame)
            wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
            best = min(best, (wall, cpu))
        out[controller] = best
    print(json.dumps(out))
    """
)


def timings(threads: int, controllers: list[str], runs: int, repeats: int) -> dict:
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    done = subprocess.run(
        [sys.executable, "-c", _WORKER, ",".join(controllers), str(runs), str(repeats)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=40)
    parser.add_argument("--controllers", nargs="+", default=["fsa-apf", "fsa-pio", "pio"])
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs")
    print(f"load   : {' '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min)")
    one = timings(1, args.controllers, args.runs, args.repeats)
    two = timings(2, args.controllers, args.runs, args.repeats)
    print(f"\ncompare('paper', runs={args.runs}), frame given; best of {args.repeats}\n")
    print(
        "| controller | 1 thread s (cpu) | 2 threads s (cpu) | 2 threads / 1 thread, wall "
        "| CPU / wall at 2 threads |"
    )
    print("|---|---|---|---|---|")
    for controller in args.controllers:
        (a, a_cpu), (b, b_cpu) = one[controller], two[controller]
        print(
            f"| {controller} | {a:.2f} ({a_cpu:.2f}) | {b:.2f} ({b_cpu:.2f}) | {a / b:.2f}x "
            f"| {b_cpu / b:.2f} |"
        )
    print(
        f"\ncalibration of the frame (one APF run, serial): {one['calibration']:.3f} s "
        f"(1 thread), {two['calibration']:.3f} s (2 threads)"
    )
    print(f"load after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
