"""Loads NumPy's C API into the native module once, at import.

rust-numpy fetches NumPy's C-API capsule the first time a native call touches an
array, and that fetch runs Python code (NumPy's version check). A ``KeyboardInterrupt``
raised there by a pending Ctrl-C or SIGTERM handler cannot be returned by rust-numpy
and becomes a panic — ``PanicException: Failed to access NumPy array API capsule`` with
a Rust backtrace on standard error — instead of the interrupt. Fetching the capsule at
import, before any long call can be interrupted, leaves no such first fetch for a
signal to fall into.
"""

from __future__ import annotations

import numpy as np

from fsapio import _fsapio


def load_numpy_api() -> None:
    """One tiny native call that takes and returns an array (the capsule is cached)."""
    _fsapio.zones(np.zeros(1), 0.3, 0.7)


load_numpy_api()
