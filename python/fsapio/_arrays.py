"""Conversion of user input to the float64 arrays the native module takes."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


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
