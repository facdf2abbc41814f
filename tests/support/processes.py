"""Helpers for tests that signal the command line in a subprocess."""

from __future__ import annotations

import signal
import time
from pathlib import Path


def wait_until_handled(pid: int) -> None:
    """Waits until process ``pid`` catches SIGTERM (Linux: the ``SigCgt`` mask of
    /proc/PID/status), i.e. until the command's handlers are installed. Before that
    Python is still importing fsapio, and a signal has Python's default effect (nothing
    has been written yet); that window is not what these tests are about."""
    status = Path(f"/proc/{pid}/status")
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            fields = dict(
                line.split(":", 1) for line in status.read_text().splitlines() if ":" in line
            )
        except FileNotFoundError:
            return  # already finished
        if int(fields["SigCgt"].strip(), 16) & (1 << (signal.SIGTERM - 1)):
            return
        time.sleep(0.005)
    raise AssertionError("the command never installed its SIGTERM handler")
