"""Sections a signal must not cut: SIGINT and SIGTERM are held back while they run and
delivered, to whatever handler was in place, the moment they end.

Two kinds of section need it:

* **Imports of compiled libraries** (matplotlib, SciPy, pyarrow). A ``KeyboardInterrupt``
  raised while such a module initialises leaves the module half-built; CPython then
  finds it broken, and an extension whose C++ statics were created but never
  registered for cleanup can abort the interpreter at exit ("Fatal Python error: ...
  the current Python thread state is NULL") — after the command has already reported
  its interrupt, so the exit status is lost.
* **Renames that must happen together** (the two renames of an overwrite in
  ``fsapio._result_dir``).

Why handlers and not ``pthread_sigmask``: a signal mask is per thread, and a process
directs SIGINT and SIGTERM to any thread that does not block them — rayon's workers,
once a native call has started them. Python then runs its handler in the main thread at
the next bytecode, inside the section. So ``uninterrupted`` swaps the handlers
themselves for one that only records the signal, and on leaving restores them and
re-raises each recorded signal with ``signal.raise_signal``: the restored handler
(Python's, fsapio's CLI one, or the default action) runs as if the signal had come
then. Delay: at most the section's length (an import: ~0.5 s for matplotlib).

Only the main thread can set handlers; elsewhere the section runs unchanged (signals
are not handled on other threads anyway). Sections nest: the inner one re-raises into
the outer one's recorder. A signal ignored (``SIG_IGN``) stays ignored.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType

#: The signals held back.
HELD: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def uninterrupted() -> Iterator[None]:
    """Holds SIGINT and SIGTERM back while the block runs; delivers them after it, in
    the order they came (each signal once, as the kernel would)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def hold(signum: int, frame: FrameType | None) -> None:
        if signum not in pending:
            pending.append(signum)

    previous = {}
    for signum in HELD:
        handler = signal.getsignal(signum)
        if handler is signal.SIG_IGN or handler is None:  # None: set outside Python
            continue
        previous[signum] = signal.signal(signum, hold)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        for signum in pending:
            signal.raise_signal(signum)
