"""Ctrl-C inside ``Simulation.step(n)`` for any n and swarm size: SIGINT sent to a
subprocess stepping 10, 400 or 10 000 drones (fsa-apf; a 60-drone cbf pair of rings)
with ``step(10**9)`` raises ``KeyboardInterrupt`` within :data:`BOUND` of the signal,
and the simulation is left at a consistent step (``time == step_index · dt``, and it
steps on afterwards)."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(
    not Path("/proc/self/status").exists(), reason="POSIX signals, Linux /proc"
)

#: Seconds from the signal to the KeyboardInterrupt (the native poll is every 50 ms,
#: plus one step: 0.12 s at 10 000 drones on this machine).
BOUND = 1.0

SCRIPT = """
import sys, time, numpy as np, fsapio
n, controller = {n}, {controller!r}
s = fsapio.Scenario.antipodal(n, max(200.0, 2.0 * n))
frame = fsapio.SafetyModel.fit(np.random.default_rng(0).random((20, 8)))
sim = fsapio.Simulation(s, controller, safety_model=frame)
sim.step(2)
print("ready", flush=True)
try:
    sim.step(10**9)
except KeyboardInterrupt:
    at = time.monotonic()
    k = sim.step_index
    consistent = abs(sim.time - k * s.parameters()["sim.dt"]) < 1e-9 * max(1, k)
    sim.step(1)
    print(f"interrupted {{at}} {{k}} {{consistent and sim.step_index == k + 1}}", flush=True)
    sys.exit(130)
"""


@pytest.mark.parametrize(
    ("n", "controller"), [(10, "fsa-apf"), (400, "fsa-apf"), (60, "cbf"), (10_000, "fsa-apf")]
)
def test_sigint_stops_a_long_step_at_any_swarm_size(n: int, controller: str) -> None:
    process = subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(SCRIPT.format(n=n, controller=controller))],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdout is not None
        assert process.stdout.readline() == "ready\n"
        time.sleep(1.0)
        assert process.poll() is None
        sent = time.monotonic()
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 130, err
    word, at, step, consistent = out.split()
    latency = float(at) - sent
    print(f"{n} drones {controller}: KeyboardInterrupt {latency:.3f} s after SIGINT, step {step}")
    assert word == "interrupted" and consistent == "True", out
    assert int(step) > 2
    assert latency < BOUND, f"{n} drones: {latency:.2f} s after SIGINT"
