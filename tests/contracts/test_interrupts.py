"""Ctrl-C inside long native calls: SIGINT sent to a subprocess at a random (seeded)
moment of a long ``simulate``, a ``Simulation`` construction (its calibration flights),
``Simulation.step(10**9)``, ``compare``, ``assess_frame`` or a thread-pool sweep
raises ``KeyboardInterrupt`` within :data:`BOUND` seconds of the signal — no
``PanicException``, no traceback, no waiting for the call to finish (each would run for
minutes). The native side polls for signals every 50 ms (``run_interruptible`` in
``crates/fsapio-py/src/runtime.rs``); the sweep's pool threads, which cannot see
signals, run in a ``CancelScope`` the main thread cancels."""

from __future__ import annotations

import random
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import fsapio
from fsapio import _fsapio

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
# calibrated on itself (the general frame would skip the calibration flights)
own = long.with_parameters({"safety.frame": "scenario"})
frame = fsapio.SafetyModel.fit(np.random.default_rng(0).random((20, len(long.indicator_names))))
"""

CASES = {
    "simulate": "fsapio.simulate(long, 'fsa-apf', record=(), record_every=10**6, "
    "safety_model=frame)",
    "simulate-calibrating": "fsapio.simulate(own, 'apf', record=(), record_every=10**6)",
    "Simulation-construction": "fsapio.Simulation(own)",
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


@pytest.mark.parametrize("name", list(CASES))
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


# ------------------------------------------------------------------ CancelScope
def _long_run() -> fsapio.Scenario:
    """Seconds to minutes of flight (10**6 steps of 30 drones), never recorded."""
    return fsapio.Scenario.antipodal(n=30).with_parameters({"sim.duration": 1e5})


def _fly(scenario: fsapio.Scenario) -> None:
    frame = fsapio.SafetyModel.fit(
        np.random.default_rng(0).random((20, len(scenario.indicator_names)))
    )
    fsapio.simulate(scenario, "fsa-apf", record=(), record_every=10**6, safety_model=frame)


def test_a_call_started_in_a_cancelled_scope_raises_at_once() -> None:
    # The sweep's race: a pool thread that begins its native call only after Ctrl-C
    # (it was still building its scenario, or waiting for the point's frame) must not
    # fly its whole run.
    scope = _fsapio.CancelScope()
    scope.cancel()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt, match="CancelScope"), scope:
        _fly(_long_run())
    assert time.monotonic() - started < 1.0
    assert scope.cancelled


def test_cancel_from_another_thread_stops_a_running_call_and_only_in_its_scope() -> None:
    scope = _fsapio.CancelScope()
    outcome: list[BaseException | None] = []

    def worker() -> None:
        try:
            with scope:
                _fly(_long_run())
            outcome.append(None)
        except BaseException as err:  # KeyboardInterrupt is what we expect
            outcome.append(err)

    thread = threading.Thread(target=worker)
    thread.start()
    time.sleep(0.3)
    assert thread.is_alive(), "the run finished before the cancel"
    sent = time.monotonic()
    scope.cancel()
    thread.join(timeout=30)
    assert not thread.is_alive()
    assert time.monotonic() - sent < BOUND
    assert len(outcome) == 1 and isinstance(outcome[0], KeyboardInterrupt), outcome
    # Outside the scope (and on this thread, which never entered it) calls still run.
    short = fsapio.Scenario.antipodal(n=5)
    assert fsapio.simulate(short, "apf", record=()).metrics["arrival_time"] > 0
    with scope:
        pass
    assert fsapio.simulate(short, "apf", record=()).metrics["arrival_time"] > 0
