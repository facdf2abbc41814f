"""The observation of one drone: a float32 row of D = 14 + 7k + M numbers.

======================== ======= ==========================================================
field                    columns content
======================== ======= ==========================================================
``velocity``             3       own velocity vᵢ, m/s
``to_target``            3       gᵢ(t) − pᵢ, m, to the current target (it moves with its leader)
``neighbor_positions``   3k      pⱼ − pᵢ of the k nearest neighbours within the perception
                                 radius R, nearest first (ties: lower index), m
``neighbor_velocities``  3k      vⱼ − vᵢ of the same neighbours, m/s
``neighbor_mask``        k       1 for a real neighbour, 0 for padding; padded rows are 0
``obstacle_clearance``   1       signed clearance to the nearest obstacle surface, m, capped at R
``obstacle_direction``   3       unit vector towards that surface (0 when capped)
``score``                1       own safety score in the scenario's frozen frame, [0, 1]
``zone``                 3       own zone one-hot: safe, alert, high-risk
``indicators``           M       own indicator row
([`Scenario.indicator_names`][fsapio.Scenario.indicator_names]) ======================== =======
==========================================================

The layout is the native module's (``fsapio_core::simulation::observation``);
[`observation_fields`][fsapio.envs.observation_fields] gives each field's columns. The Box bounds
are finite where the quantity is bounded by construction (relative positions within R, mask,
direction, score, zone) and infinite elsewhere: velocities may start above v_max in a scenario file,
targets and indicators are unbounded.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from fsapio import _fsapio
from fsapio._arrays import as_int

OBSERVATION_FIELDS: tuple[str, ...] = tuple(_fsapio.OBSERVATION_FIELDS)
"""The observation fields, in row order."""


#: The most neighbours an observation row holds (the ``k`` option's bound).
MAX_NEIGHBORS = 64


def observation_fields(k: int, n_indicators: int) -> dict[str, slice]:
    """Each field's columns in an observation row.

    Parameters
    ----------
    k
        Neighbours observed, 0 … ``MAX_NEIGHBORS``.
    n_indicators
        M, ≥ 1: a safety model's ``n_features``.

    Returns
    -------
    dict of slice
        The columns of each field, by name, in row order.

    Raises
    ------
    TypeError
        ``k`` or ``n_indicators`` not an int.
    OutOfRangeError
        ``k`` or ``n_indicators`` out of range, naming it.
    """
    k = as_int(k, "k")
    if not 0 <= k <= MAX_NEIGHBORS:
        raise _fsapio.OutOfRangeError(f"k must be in [0, {MAX_NEIGHBORS}] neighbours; got {k}")
    n_indicators = as_int(n_indicators, "n_indicators")
    if n_indicators < 1:
        raise _fsapio.OutOfRangeError(
            f"n_indicators must be >= 1 (a safety model's n_features); got {n_indicators}"
        )
    widths = {
        "velocity": 3,
        "to_target": 3,
        "neighbor_positions": 3 * k,
        "neighbor_velocities": 3 * k,
        "neighbor_mask": k,
        "obstacle_clearance": 1,
        "obstacle_direction": 3,
        "score": 1,
        "zone": 3,
        "indicators": n_indicators,
    }
    fields: dict[str, slice] = {}
    start = 0
    for name in OBSERVATION_FIELDS:
        fields[name] = slice(start, start + widths[name])
        start += widths[name]
    return fields


def observation_bounds(
    k: int, n_indicators: int, perception_radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 rows of the observation Box (see the module docs)."""
    fields = observation_fields(k, n_indicators)
    width = fields["indicators"].stop
    low = np.full(width, -np.inf, dtype=np.float32)
    high = np.full(width, np.inf, dtype=np.float32)
    # One part in 10⁶ over R: the neighbour search's d² ≤ R² test and the f32 rounding.
    radius = np.float32(perception_radius) * np.float32(1 + 1e-6)
    for name, lo, hi in (
        ("neighbor_positions", -radius, radius),
        ("neighbor_mask", 0.0, 1.0),
        ("obstacle_direction", -1.0, 1.0),
        ("score", 0.0, 1.0),
        ("zone", 0.0, 1.0),
    ):
        low[fields[name]] = lo
        high[fields[name]] = hi
    high[fields["obstacle_clearance"]] = radius
    return low, high


def observation_space(k: int, n_indicators: int, perception_radius: float) -> spaces.Box:
    """The Box of one drone's observation row."""
    low, high = observation_bounds(k, n_indicators, perception_radius)
    return spaces.Box(low, high, dtype=np.float32)


def action_space(a_max: float) -> spaces.Box:
    """The Box of one drone's action: an acceleration, m/s², each component in
    [−a_max, a_max] (the engine then clips its norm to a_max)."""
    return spaces.Box(-np.float32(a_max), np.float32(a_max), shape=(3,), dtype=np.float32)
