"""The figures' proximity functions: the core (``fsapio.metrics``, computed by
``metrics/proximity.rs``) against the NumPy implementation they replaced
(``tests/support/proximity_reference.py``), on a large recorded run.

The run is a random walk of ``--n`` drones (default 1 000) over ``--steps`` steps
(default 500) in a box sized for ``--spacing`` m between neighbours (default 25 m), with
``--cylinders`` cylinders (default 40): conflicts at 15 m / 10 m, collisions at 2 m /
1 m. Timed per function: the conflict and collision entries (``find_conflicts_and_
collisions``'s work), ``close_pairs`` at 15 m, ``min_separation_per_step`` and
``min_clearance_per_step``. Each pair of results is checked equal before its time is
printed. Best of ``--repeats``; the ratio is NumPy ÷ core.

Run: ``.venv/bin/python benchmarks/bench_proximity.py [--n 1000] [--steps 500]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

import fsapio
from fsapio import _fsapio
from fsapio import metrics as proximity

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root: tests.support
from tests.support import proximity_reference as reference  # after the sys.path entry above


def best_of(repeats: int, call):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        out = call()
        times.append(time.perf_counter() - start)
    return min(times), out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1000)
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--spacing", type=float, default=25.0)
    parser.add_argument("--cylinders", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    side = args.spacing * np.cbrt(args.n)
    start = rng.uniform(0.0, side, (1, args.n, 3))
    positions = start + np.cumsum(rng.normal(0.0, 1.0, (args.steps, args.n, 3)), axis=0)
    obstacles = [
        fsapio.Cylinder(*rng.uniform(0.0, side, 2), rng.uniform(2.0, 10.0), side)
        for _ in range(args.cylinders)
    ]
    cylinders = [c.as_tuple() for c in obstacles]
    radii = np.full(args.n, 1.0)

    def core_entries():
        return _fsapio.contact_entries(
            positions, radii, cylinders, conflict_distance=15.0, obstacle_conflict_distance=10.0
        )

    cases = [
        (
            "conflict + collision entries",
            lambda: reference.entries(positions, obstacles, [(15.0, 10.0), (2.0, 1.0)]),
            core_entries,
            lambda ref, core: len(ref[0]) == len(core[1][0]) and len(ref[1]) == len(core[0][0]),
        ),
        (
            "close_pairs (15 m)",
            lambda: reference.close_pairs(positions, 15.0),
            lambda: proximity.close_pairs(positions, 15.0),
            lambda ref, core: np.array_equal(ref[2], core[2]),
        ),
        (
            "min_separation_per_step",
            lambda: reference.min_separation_per_step(positions),
            lambda: proximity.min_separation_per_step(positions),
            lambda ref, core: np.allclose(ref, core, rtol=1e-12),
        ),
        (
            "min_clearance_per_step",
            lambda: reference.min_clearance_per_step(positions, obstacles),
            lambda: proximity.min_clearance_per_step(positions, obstacles),
            lambda ref, core: np.allclose(ref, core, atol=1e-9),
        ),
    ]
    print(
        f"{args.n} drones × {args.steps} steps, {args.cylinders} cylinders; "
        f"{os.cpu_count()} CPUs, RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', '-')}; "
        f"best of {args.repeats}"
    )
    print("| function | NumPy (s) | core (s) | NumPy ÷ core |\n|---|---|---|---|")
    for name, numpy_call, core_call, same in cases:
        numpy_time, expected = best_of(args.repeats, numpy_call)
        core_time, got = best_of(args.repeats, core_call)
        if not same(expected, got):
            raise SystemExit(f"{name}: the core and the NumPy reference disagree")
        print(f"| {name} | {numpy_time:.3f} | {core_time:.3f} | {numpy_time / core_time:.1f} |")


if __name__ == "__main__":
    main()
