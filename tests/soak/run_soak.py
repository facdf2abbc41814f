"""Soak test (``make soak``; not part of ``make test``): 1 000 drones for 100 000 steps.

Flies the 1 000-drone antipodal circle (20 m spacing, ORCA's 10-neighbour cap) for
100 000 steps of 0.05 s with ``record_every`` = 10 000, sampling the process's resident
memory (``VmRSS``) once a second from a thread while Rust runs with the GIL released.

Passes (exit 0) when memory stays flat — the peak after the first 10% of the run is at
most 5% (and 32 MiB) above the RSS at 10% — no recorded value is NaN, and every metric is
finite. Prints the RSS curve's start, peak and end, and writes it to ``out/soak_rss.csv``.
Options: ``--steps`` and ``--drones`` for a shorter rehearsal.
"""

from __future__ import annotations

import argparse
import math
import sys
import threading
import time
from pathlib import Path

import numpy as np

import fsapio
from fsapio._atomic import atomic_open


def rss_mib() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    raise RuntimeError("no VmRSS in /proc/self/status (Linux only)")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--drones", type=int, default=1000)
    args = parser.parse_args()
    n, steps = args.drones, args.steps
    scenario = fsapio.Scenario.antipodal(
        n=n, radius=20.0 * n / (2 * math.pi), noise=1.0
    ).with_parameters({"safety.max_neighbors": 10})
    dt = scenario.parameters()["sim.dt"]
    scenario = scenario.with_parameters({"sim.duration": steps * dt})
    frame = fsapio.runs.calibrated_frame(
        scenario.with_parameters({"sim.duration": min(steps, 2000) * dt})
    )
    samples: list[tuple[float, float]] = []
    done = threading.Event()
    started = time.perf_counter()

    def sample() -> None:
        while not done.wait(1.0):
            samples.append((time.perf_counter() - started, rss_mib()))

    samples.append((0.0, rss_mib()))
    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    result = fsapio.simulate(
        scenario, "fsa-apf", seed=0, record_every=max(1, steps // 10), safety_model=frame
    )
    done.set()
    sampler.join()
    samples.append((time.perf_counter() - started, rss_mib()))

    out = Path("out")
    with atomic_open(out / "soak_rss.csv") as handle:
        handle.write("seconds,rss_mib\n")
        handle.writelines(f"{t:.1f},{m:.1f}\n" for t, m in samples)
    wall = samples[-1][0]
    warm = [m for t, m in samples if t >= 0.1 * wall]
    reference = warm[0] if warm else samples[-1][1]
    peak = max(m for _, m in samples)
    late_peak = max(warm) if warm else peak
    print(
        f"{n} drones × {steps} steps in {wall:.0f} s ({n * steps / wall / 1e6:.2f} M agent-steps/s)"
    )
    print(
        f"RSS MiB: start {samples[0][1]:.0f}, at 10% {reference:.0f}, peak {peak:.0f}, "
        f"end {samples[-1][1]:.0f} ({len(samples)} samples in {out / 'soak_rss.csv'})"
    )
    failures = []
    if late_peak > max(reference * 1.05, reference + 32.0):
        failures.append(f"memory grew from {reference:.0f} to {late_peak:.0f} MiB")
    for name in ("positions", "velocities", "scores", "indicators"):
        if not np.all(np.isfinite(getattr(result, name))):
            failures.append(f"non-finite values in the recorded {name}")
    for name, value in result.metrics.items():
        if isinstance(value, float) and not math.isfinite(value) and name != "arrival_time":
            failures.append(f"metric {name} = {value}")
    print("metrics:", {k: result.metrics[k] for k in ("collisions", "conflicts", "min_separation")})
    for failure in failures:
        print("FAIL:", failure, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
