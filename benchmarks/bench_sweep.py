"""Sweep throughput: one 40-run sweep of the paper scenario, timed four ways.

* a Dask ``LocalCluster`` with 1 worker process (1 thread), then with 2;
* the local default (no cluster: one thread per core), and local with 1 thread.

Each sweep writes to a fresh directory (Parquet parts, no summary); the clusters are
started before the clock starts and the sweeps get the ``Client`` itself, so the times
are the sweeps' own: expansion, submission, the runs, streaming the rows to disk. The
run: the paper scenario (200 s, Δt = 0.05 s, 8 drones) under ``--controller`` with
seeds 0..39, all scored in the point's frame (fitted once per process).

Run: .venv/bin/python benchmarks/bench_sweep.py [--controller fsa-pio] [--runs 40]
(`pio` runs are ≈1 s each, `fsa-pio` ≈0.03 s: the latter shows the per-run overhead).
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import fsapio


def timed(spec: dict, out: Path, **kwargs) -> float:
    start = time.perf_counter()
    result = fsapio.sweep(spec, out=out, summary=False, **kwargs)
    elapsed = time.perf_counter() - start
    assert result.complete and not result.failures, result.failures
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--controller", default="fsa-pio", choices=fsapio.CONTROLLER_NAMES)
    parser.add_argument("--runs", type=int, default=40, help="seeds (= runs); default 40")
    parser.add_argument("--duration", type=float, default=None, help="sim.duration, s")
    args = parser.parse_args()
    from distributed import Client, LocalCluster

    print(f"machine : {platform.platform()} ({platform.machine()}), {os.cpu_count()} CPUs")
    print(f"load    : {' '.join(f'{x:.2f}' for x in os.getloadavg())} (1, 5, 15 min)")
    spec = {
        "scenario": "paper",
        "controllers": [args.controller],
        "seeds": args.runs,
        "metrics": ["conflicts", "min_separation"],
        "fixed": {} if args.duration is None else {"sim.duration": args.duration},
    }
    print(f"sweep   : paper, {args.controller}, {args.runs} runs")
    # Worker processes import this fsapio.
    root = str(Path(fsapio.__file__).resolve().parents[1])
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH")) if p)
    times = {}
    with tempfile.TemporaryDirectory() as tmp:
        for n in (1, 2):
            with (
                LocalCluster(
                    n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None
                ) as cluster,
                Client(cluster) as client,
            ):
                client.wait_for_workers(n)
                times[f"dask, {n} worker{'s' * (n > 1)}"] = timed(
                    spec, Path(tmp) / f"dask{n}", client=client
                )
        times["local, 1 thread"] = timed(spec, Path(tmp) / "local1", workers=1)
        times[f"local default ({os.cpu_count()} threads)"] = timed(spec, Path(tmp) / "local")
    for name, seconds in times.items():
        print(f"  {name:28s} {seconds:7.2f} s   {args.runs / seconds:6.1f} runs/s")
    dask1, dask2, local1, local = times.values()
    print(f"dask 2 workers vs 1     : {dask1 / dask2:.2f}x")
    print(f"local default vs 1 thread: {local1 / local:.2f}x")
    print(f"local default vs dask 2 : {dask2 / local:.2f}x (above 1: local is faster)")
    print(f"load after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
