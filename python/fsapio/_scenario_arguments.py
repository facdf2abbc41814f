"""Argument checks of [`Scenario`][fsapio.Scenario] and [`Formation`][fsapio.Formation]:
each turns a user's value into what the native layer takes, or raises an error naming
the argument and its first bad entry."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio._arrays import as_float, as_float_array
from fsapio._fsapio import COORDINATE_LIMIT, InvalidArgumentError
from fsapio._limits import MAX_SEED
from fsapio._parameters import CHOICE_VALUES, PARAMETERS


def as_count(value: object, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int; got {type(value).__name__}")
    if value < 0:
        raise InvalidArgumentError(f"{name} must be >= 0; got {value}")
    if value > MAX_SEED:  # a u64 (seed) or usize (count) in the native core
        raise InvalidArgumentError(f"{name} must be <= 2**64 - 1 = {MAX_SEED}; got {value}")
    return int(value)


def vector3(value: ArrayLike, name: str) -> list[float]:
    array = as_float_array(value, name)
    if array.shape != (3,):
        raise InvalidArgumentError(f"{name} has shape {array.shape}; expected (3,)")
    return array.tolist()


def body_radii(value: ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    """``value`` as ``n`` body radii (m): finite, > 0 and at most 1e9; the error names
    ``name`` and the first bad entry (``radii[3]``)."""
    radii = as_float_array(value, name)
    if radii.shape != (n,):
        raise InvalidArgumentError(
            f"{name} has shape {radii.shape}; expected ({n},), one per drone"
        )
    bad = ~(np.isfinite(radii) & (radii > 0) & (radii <= COORDINATE_LIMIT))
    if bad.any():
        k = int(np.argmax(bad))
        raise InvalidArgumentError(
            f"{name}[{k}] must be a body radius: finite, > 0 and at most 1e9 m; got {radii[k]}"
        )
    return radii


def parameter_pairs(parameters: Mapping[str, Any] | None) -> list[tuple[str, float | str]]:
    """(name, value) pairs for the native layer: a str value goes to the named choice
    of that name (the core names the parameter and lists the values if it is not one),
    anything else must be a number (a flag may be a bool; a count that allows none,
    None for 0)."""
    pairs: list[tuple[str, float | str]] = []
    for key, value in (parameters or {}).items():
        if not isinstance(key, str):
            raise TypeError(f"parameter names must be str; got {key!r}")
        if isinstance(value, (str, np.str_)):
            pairs.append((key, str(value)))
            continue
        parameter = PARAMETERS.get(key)
        kind = parameter.kind if parameter is not None else None
        if kind == "choice":
            values = ", ".join(CHOICE_VALUES[key])
            raise TypeError(f"{key} is a named choice: give a str, one of {values}; got {value!r}")
        if parameter is not None and parameter.none is not None and value is None:
            value = 0
        if kind == "flag" and isinstance(value, (bool, np.bool_)):
            value = float(value)
        pairs.append((key, as_float(value, key)))
    return pairs


def cooperation_flags(value: ArrayLike, n: int) -> list[bool]:
    """``value`` as ``n`` cooperation flags (bools, or 0/1); the error names
    ``cooperative`` and the first bad entry."""
    flags = np.asarray(value)
    if flags.shape != (n,):
        raise ValueError(f"cooperative has shape {flags.shape}; expected ({n},), one per drone")
    if flags.dtype != np.bool_:
        if not np.issubdtype(flags.dtype, np.number) or not np.isin(flags, (0, 1)).all():
            bad = next(
                k for k, f in enumerate(flags.tolist()) if isinstance(f, str) or f not in (0, 1)
            )
            raise ValueError(
                f"cooperative[{bad}] must be a bool (True: the drone cooperates); "
                f"got {flags[bad]!r}"
            )
    return [bool(f) for f in flags.tolist()]
