"""Ctrl-C inside long native calls: SIGINT sent to a subprocess at a random (seeded)
moment of a long ``simulate``, a ``Simulation`` construction (its calibration flights),
``Simulation.step(10**9)``, ``compare``, ``assess_frame`` or a thread-pool sweep
raises ``KeyboardInterrupt`` within :data:`BOUND` seconds of the signal — no
``PanicException``, no traceback, no waiting for the call to finish (each would run for
minutes). The native side polls for signals every 50 ms (``run_interruptible`` in
``crates/fsapio-py/src/errors.rs``)."""

from __future__ import annotations

import random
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

#: Seconds from the signal to the end of the process (KeyboardInterrupt handled,
#: interpreter shut down). The native poll is 50 ms; the rest is slack for a loaded
#: 2-core machine and the interpreter's exit.
BOUND = 1.5

SETUP = """
import sys, numpy as np, fsapio
# Minutes of flight: 10**6 steps of 30 drones (a few ms per 100 steps).
long = fsapio.Scenario.antipodal(n=30).with_parameters({"sim.duration": 1e5})
frame = fsapio.SafetyModel.fit(np.random.default_rng(0).random((20, 8)))
"""

CASES = {
    "simulate": "fsapio.simulate(long, 'fsa-apf', record=(), record_every=10**6, "
    "safety_model=frame)",
    "simulate-calibrating": "fsapio.simulate(long, 'apf', record=(), record_every=10**6)",
    "Simulation-construction": "fsapio.Simulation(long)",
    "Simulation.step": "fsapio.Simulation(long, safety_model=frame).step(10**9)",
    "compare": "fsapio.compare(long, controllers=('apf', 'fsa-apf'), runs=4, safety_model=frame)",
    "assess_frame": "fsapio.assess_frame(long, frame, runs=2)",
    "sweep": "fsapio.sweep(SPEC, out=OUT, workers=2, format='csv')",
}

SWEEP = (
    'scenario = "antipodal"\ncontrollers = ["apf"]\nseeds = 4\nmetrics = ["conflicts"]\n'
    "[fixed]\nsim.duration = 100000.0\nswarm.n = 30\n"
)


def script(call: str) -> str:
    return SETUP + textwrap.dedent(f"""
        print("ready", flush=True)
        try:
            {call}
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(130)
        sys.exit(0)
        """)


# The thread-pool sweep sometimes ignores the signal (seen once in a fresh-clone CI run:
# no exit within 60 s): a SIGINT that lands before the pool's first native call starts
# is not yet carried to the runs started after it. Known defect of issue 17, kept
# visible here rather than removed.
SWEEP_RACE = pytest.mark.xfail(
    reason="sweep: a SIGINT before the pool's first native call can be lost", strict=False
)


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=SWEEP_RACE) if n == "sweep" else n for n in CASES]
)
def test_sigint_stops_a_long_native_call(tmp_path: Path, name: str) -> None:
    call = CASES[name]
    if name == "sweep":
        spec = tmp_path / "sweep.toml"
        spec.write_text(SWEEP, encoding="utf-8")
        call = call.replace("SPEC", repr(str(spec))).replace("OUT", repr(str(tmp_path / "res")))
    process = subprocess.Popen(
        [sys.executable, "-c", script(call)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert process.stdout is not None
        assert process.stdout.readline() == "ready\n"
        time.sleep(random.Random(f"fsapio-interrupt-{name}").uniform(0.05, 1.5))
        assert process.poll() is None, "the call finished before the signal"
        sent = time.monotonic()
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
        latency = time.monotonic() - sent
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    print(f"{name}: exit {process.returncode} {latency:.3f} s after SIGINT")
    assert process.returncode == 130 and out == "interrupted\n", err
    assert "Traceback" not in err and "PanicException" not in err and "panicked" not in err, err
    assert latency < BOUND, f"{name} stopped {latency:.2f} s after SIGINT"
