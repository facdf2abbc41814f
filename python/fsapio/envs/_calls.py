"""How a call on an environment runs: one at a time, and all or nothing.

- **One at a time.** An environment is not thread-safe (its native worlds are stepped
  with the GIL released). A call (``reset``, ``step``, ``render``, …) that finds
  another thread's call on the same environment running raises
  ``EnvInUseError`` at once, naming both calls; it never waits, since two
  threads taking turns on one environment would interleave their episodes without a
  word. Give each thread its own environment.
- **All or nothing.** ``reset`` and ``step`` make their change inside
  ``all_or_nothing``: SIGINT and SIGTERM are held back while it runs
  (``fsapio._uninterrupted``) and delivered when it ends; if the block raises, or
  the delivered signal's handler does (Ctrl-C's ``KeyboardInterrupt``), the block's
  undos run and the exception propagates. So ``step()`` either returns its result or
  raises with the environment as before the call. One window is left, as for any
  Python function: a signal in the few bytecodes after the work is done (the lock's
  release, the return, the caller's assignment) raises there, after the step.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator
from typing import Any

from fsapio import _fsapio
from fsapio._uninterrupted import uninterrupted

EnvInUseError = _fsapio.EnvInUseError
"""Raised by a call on an environment while another thread's call on it runs (a
[`fsapio.FsapioError`][fsapio.FsapioError] and a ``RuntimeError``)."""


class CallGuard:
    """The one-call-at-a-time rule of an environment. Copies (pickling, ``copy``) get
    a guard of their own."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._running = ""

    @contextlib.contextmanager
    def exclusive(self, call: str) -> Iterator[None]:
        """Runs the block as ``call``, or raises ``EnvInUseError`` if another call
        on the environment is running."""
        if not self._lock.acquire(blocking=False):
            raise EnvInUseError(
                f"{call}: this environment is in use by another thread's {self._running} "
                "call; an environment is not thread-safe (give each thread its own)"
            )
        self._running = f"{call}()"
        try:
            yield
        finally:
            self._running = ""
            self._lock.release()

    def __getstate__(self) -> dict[str, Any]:
        return {}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._lock = threading.Lock()
        self._running = ""


@contextlib.contextmanager
def all_or_nothing() -> Iterator[list[Callable[[], None]]]:
    """Runs the block with SIGINT and SIGTERM held back; the block appends an undo for
    each change as it makes it. If the block raises, or a held signal's handler raises
    when the signal is delivered at the block's end, the undos run (last first) and
    the exception propagates; otherwise the changes stand."""
    undos: list[Callable[[], None]] = []
    try:
        with uninterrupted():
            yield undos
    except BaseException:
        for undo in reversed(undos):
            undo()
        raise
