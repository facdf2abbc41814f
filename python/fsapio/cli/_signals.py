"""SIGINT and SIGTERM stop every command the same way.

While a command runs, both signals raise ``Interrupted`` (a ``KeyboardInterrupt``)
in the main thread, and the signal is remembered: ``fsapio.cli.main`` prints one
line naming it and exits with ``128 + signal number`` (130 for SIGINT, 143 for SIGTERM,
the shell's convention). Only the first signal raises; later ones while the command
unwinds (removing its partial folder) are noted and ignored, so that cleanup finishes.

Remembering the signal also lets the entry point recognise an interrupt that surfaced
as some other exception: a ``KeyboardInterrupt`` raised while a native call was
importing NumPy's C API becomes pyo3's ``PanicException`` ("Failed to access NumPy array
API capsule"); after a signal that is still an interrupt, not an internal error.
"""

from __future__ import annotations

import _thread
import contextlib
import signal
import sys
import threading
import time
from collections.abc import Iterator
from types import FrameType

#: The signals handled, and their names in messages.
HANDLED: dict[int, str] = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}

_received: list[int] = []

# Signals whose ``Interrupted`` Python swallowed (raised inside a finaliser or a weakref
# callback, where exceptions are only reported): raised once more from ordinary code.
_redeliver: list[int] = []


class Interrupted(KeyboardInterrupt):
    """Raised by the handler of SIGINT or SIGTERM; ``signum`` is the signal."""

    def __init__(self, signum: int) -> None:
        super().__init__(HANDLED.get(signum, str(signum)))
        self.signum = signum


def _handler(signum: int, frame: FrameType | None) -> None:
    first = not _received
    _received.append(signum)
    if first or _redeliver:
        _redeliver.clear()
        raise Interrupted(signum)


def _swallowed(unraisable: sys.UnraisableHookArgs) -> bool:
    """Whether ``unraisable`` is our ``Interrupted`` raised where Python cannot
    propagate it (a signal that arrived while a finaliser or a weakref callback ran).
    If so it is delivered again from another thread (``_thread.interrupt_main``), so
    that the main thread raises it once it is outside that callback (a delivery that
    lands in another such callback is delivered again): the command still stops, and no
    "Exception ignored" traceback is printed."""
    if not isinstance(unraisable.exc_value, Interrupted):
        return False
    signum = unraisable.exc_value.signum
    _redeliver.append(signum)
    # A bare thread: threading.Thread.start would wait for it here, inside the hook,
    # where the delivery would be swallowed again (it would then be delivered once more).
    _thread.start_new_thread(_deliver_later, (signum,))
    return True


def _deliver_later(signum: int) -> None:
    time.sleep(0.005)  # let the main thread leave the hook first
    _thread.interrupt_main(signal.Signals(signum))


def received() -> int | None:
    """The first signal received since ``handled`` was entered, or None."""
    return _received[0] if _received else None


def exit_status(error: BaseException | None = None) -> int:
    """``128 + signum`` of the signal received (130 for a plain ``KeyboardInterrupt``)."""
    signum = received()
    if signum is None and isinstance(error, Interrupted):
        signum = error.signum
    return 128 + (signum if signum is not None else signal.SIGINT)


def name(error: BaseException | None = None) -> str:
    """The name of the signal received (``SIGINT`` for a plain ``KeyboardInterrupt``)."""
    signum = received()
    if signum is None and isinstance(error, Interrupted):
        signum = error.signum
    return HANDLED.get(signum if signum is not None else signal.SIGINT, "SIGINT")


def raise_interrupt(signum: int, frame: FrameType | None) -> None:
    """A signal handler for code that installs its own (``fsapio sweep``): the same
    as the one ``handled`` installs."""
    _handler(signum, frame)


@contextlib.contextmanager
def handled(final: bool = False) -> Iterator[None]:
    """SIGINT and SIGTERM raise ``Interrupted`` inside the block (main thread
    only: elsewhere handlers cannot be set and the block runs unchanged).

    ``final``: the process exits right after the block (the ``fsapio`` program). Both
    signals are then ignored (``SIG_IGN``) instead of meeting Python's handlers again:
    a Python-level handler is reset to the default action while the interpreter
    finalises, so a signal in that window (which lasts while pyarrow, Dask or thread
    pools shut down) killed a finished command with its exit status lost (-2).
    ``SIG_IGN`` is left in place by finalisation. Otherwise (``main([...])`` called in
    a process that goes on) the previous handlers are restored."""
    _received.clear()
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    # A signal the parent told us to ignore (a background job of a non-interactive
    # shell ignores SIGINT) stays ignored.
    previous = {
        signum: signal.signal(signum, _handler)
        for signum in HANDLED
        if signal.getsignal(signum) is not signal.SIG_IGN
    }
    previous_hook = sys.unraisablehook

    def hook(unraisable: sys.UnraisableHookArgs) -> None:
        if not _swallowed(unraisable):
            previous_hook(unraisable)

    sys.unraisablehook = hook
    try:
        yield
    finally:
        sys.unraisablehook = previous_hook
        _redeliver.clear()
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_IGN if final else handler)
