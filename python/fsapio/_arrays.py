"""Conversion of user input to the floats, float64 arrays and integers the native module
takes, with errors naming the argument."""

from __future__ import annotations

import operator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio._fsapio import InvalidArgumentError
from fsapio._limits import MAX_SEED


def as_float_array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """``value`` as a C-contiguous float64 array; a ``TypeError`` naming ``name`` if it
    cannot be one (strings, objects, complex numbers)."""
    if isinstance(value, np.ndarray) and np.iscomplexobj(value):
        raise TypeError(f"{name} must be real numbers; got a complex array")
    try:
        return np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise TypeError(f"{name} must be an array of real numbers: {error}") from None


def as_float(value: object, name: str) -> float:
    """``value`` as a Python float; a ``TypeError`` naming ``name`` otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number; got {type(value).__name__}")
    return float(value)


def as_int(value: object, name: str) -> int:
    """``value`` as a Python int (anything with ``__index__`` but a bool); a
    ``TypeError`` naming ``name`` otherwise."""
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be an integer; got bool")
    try:
        return operator.index(value)  # type: ignore[arg-type]
    except TypeError:
        raise TypeError(f"{name} must be an integer; got {type(value).__name__}") from None


def as_seed(value: object) -> int:
    """``value`` as a seed in [0, 2⁶⁴ − 1]."""
    seed = as_int(value, "seed")
    if not 0 <= seed <= MAX_SEED:
        raise InvalidArgumentError(f"seed must be in [0, 2**64 - 1]; got {seed}")
    return seed
