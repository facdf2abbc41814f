"""How close the drones came, from recorded positions: separations, obstacle
clearances, and the conflict and collision entries the run's metrics count.

The figures (``fsapio.figures.plots``) need these per recorded step; the run's
``metrics`` dict only keeps run-level totals. The core computes them
(``metrics/proximity.rs``), with the contact rule and rising edges the metrics use
(``metrics/contacts.rs``, docs/method.md §6), so the entries marked are by construction the ones
counted:

- separation: Euclidean drone–drone distance, m;
- clearance: signed distance from a drone to a cylinder's surface (the cylinder spans
  0 ≤ z ≤ height; negative inside), m;
- a *conflict* is a pair's entry (rising edge) into separation < ``conflict_distance``
  or clearance < ``obstacle_conflict_distance``; a *collision* an entry into separation
  < r_i + r_j or clearance < r_i, r the body radii (the scenario's ``radii``:
  ``metrics.body_radius`` for a drone without a radius of its own). The first recorded
  step counts as an entry for every pair already inside.

With ``record_every = 1`` the counts equal the metrics ``conflicts`` and ``collisions``
(the run's metrics test the neighbours within the perception radius: the same pairs
while the conflict distance is below it and no ``max_neighbors`` cap drops any); with
a coarser recording, entries between recorded steps are not seen. Close pairs come
from the core's grid neighbour search, so memory grows with the number of close pairs,
never with N².
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from numpy.typing import NDArray

from fsapio import _fsapio
from fsapio._fsapio import InvalidArgumentError
from fsapio.obstacles import Cylinder


def _positions(positions: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.ascontiguousarray(positions, dtype=float)


def _cylinders(obstacles: list[Cylinder]) -> list[tuple[float, float, float, float]]:
    return [c.as_tuple() for c in obstacles]


def cylinder_clearance(points: NDArray[np.float64], obstacles: list[Cylinder]) -> NDArray:
    """Signed clearance (m) of ``points`` to each cylinder.

    Outside it is the distance to the solid cylinder; inside, minus the distance to the
    nearest face (side, top or ground).

    Parameters
    ----------
    points
        (..., 3), m.
    obstacles
        K cylinders.

    Returns
    -------
    numpy.ndarray
        (..., K), m.
    """
    points = _positions(points)
    if points.ndim == 0 or points.shape[-1] != 3:
        raise InvalidArgumentError(f"points has shape {points.shape}; expected (..., 3)")
    flat = _fsapio.cylinder_clearance(points.reshape(-1, 3), _cylinders(obstacles))
    return flat.reshape(*points.shape[:-1], len(obstacles))


def close_pairs(positions: NDArray[np.float64], distance: float):
    """Every drone pair closer than ``distance`` at every step of ``positions``.

    Parameters
    ----------
    positions
        (T, N, 3), m.
    distance
        m.

    Returns
    -------
    tuple of numpy.ndarray
        Four arrays ``(step, i, j, separation)`` with i < j, sorted by step, then i, then j.
    """
    return _fsapio.close_pairs(_positions(positions), float(distance))


def per_present_drones(
    positions: NDArray[np.float64],
    per_step: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    empty: float = np.inf,
) -> NDArray[np.float64]:
    """(T,) ``per_step`` with the drones absent at a step left out of that step.

    A drone is absent at a step when its row there is NaN in all three coordinates (a
    flight log that lost it there). ``per_step`` is called once per run of consecutive steps
    with the same drones present. A row with only some NaN coordinates is left in, so
    ``per_step`` refuses it by name.

    Parameters
    ----------
    positions
        (T, N, 3), m, NaN rows for absent drones.
    per_step
        A function of (T', N', 3) positions giving (T',) values, such as
        [`min_separation_per_step`][fsapio.metrics.min_separation_per_step].
    empty
        The value of a step with no drone present.

    Returns
    -------
    numpy.ndarray
        (T,) values.
    """
    positions = np.asarray(positions, dtype=np.float64)
    if positions.ndim != 3 or positions.shape[-1] != 3:
        raise InvalidArgumentError(f"positions has shape {positions.shape}; expected (T, N, 3)")
    present = np.logical_not(np.isnan(positions).all(axis=2))
    if present.all():
        return per_step(positions)
    out = np.full(len(positions), empty)
    change = np.flatnonzero((present[1:] != present[:-1]).any(axis=1)) + 1
    bounds = [0, *change.tolist(), len(positions)]
    for start, stop in pairwise(bounds):
        drones = np.flatnonzero(present[start])
        if len(drones):
            out[start:stop] = per_step(positions[start:stop][:, drones])
    return out


def min_separation_per_step(positions: NDArray[np.float64], start_distance: float = 15.0):
    """(T,) smallest drone–drone separation at each step, m (inf with fewer than two drones).

    Exact, whatever the swarm's spread (a sweep along its longest axis). NaN is refused (for
    a flight log's absent drones, [`per_present_drones`][fsapio.metrics.per_present_drones]).

    Parameters
    ----------
    positions
        (T, N, 3), m, finite.
    start_distance
        Accepted for callers of the earlier grid search, which it seeded; the result does
        not depend on it.

    Returns
    -------
    numpy.ndarray
        (T,) m.
    """
    del start_distance
    return _fsapio.min_separation_per_step(_positions(positions))


def min_clearance_per_step(positions: NDArray[np.float64], obstacles: list[Cylinder]):
    """(T,) smallest drone–cylinder clearance at each step, m (inf without obstacles).

    Parameters
    ----------
    positions
        (T, N, 3), m.
    obstacles
        The cylinders.

    Returns
    -------
    numpy.ndarray
        (T,) m.
    """
    return _fsapio.min_clearance_per_step(_positions(positions), _cylinders(obstacles))


@dataclass(frozen=True)
class ProximityEvents:
    """Entries of pairs into conflict (or collision), one row per entry (E entries).

    Parameters
    ----------
    step
        (E,) the recorded step index.
    time
        (E,) s.
    drone
        (E,) the drone (the lower index of a drone pair).
    other
        (E,) the second drone, or the cylinder's index in ``scenario.obstacles`` when
        ``with_obstacle``.
    with_obstacle
        (E,) bool: a drone–cylinder entry.
    position
        (E, 3) m: the pair's midpoint (drone pair) or the drone (obstacle).
    distance
        (E,) the separation or clearance at entry, m.
    """

    step: NDArray[np.int64]
    time: NDArray[np.float64]
    drone: NDArray[np.int64]
    other: NDArray[np.int64]
    with_obstacle: NDArray[np.bool_]
    position: NDArray[np.float64]
    distance: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.step)


def _events(result, columns) -> ProximityEvents:
    """The events of one kind from the core's columns, ordered by (step, drone, other)
    (a drone pair before a cylinder of the same index)."""
    step, drone, other, with_obstacle, distance = columns
    positions = np.asarray(result.positions, dtype=float)
    order = np.lexsort((other, drone, step))
    step, drone, other = step[order], drone[order], other[order]
    with_obstacle, distance = with_obstacle[order], distance[order]
    at = positions[step, drone]
    mate = positions[step, np.where(with_obstacle, drone, other)]
    return ProximityEvents(
        step=step,
        time=np.asarray(result.times, dtype=float)[step],
        drone=drone,
        other=other,
        with_obstacle=with_obstacle,
        position=0.5 * (at + mate),
        distance=distance,
    )


def find_conflicts_and_collisions(result) -> tuple[ProximityEvents, ProximityEvents]:
    """[`find_conflicts`][fsapio.metrics.find_conflicts] and
    [`find_collisions`][fsapio.metrics.find_collisions] from one search (what the top view
    draws).

    Parameters
    ----------
    result
        A [`fsapio.SimResult`][fsapio.SimResult] with positions recorded.

    Returns
    -------
    tuple of ProximityEvents
        ``(conflicts, collisions)``.
    """
    positions = _positions(result.positions)
    radii = np.asarray(result.scenario.radii, dtype=float)
    collisions, conflicts = _fsapio.contact_entries(
        positions,
        radii,
        _cylinders(result.scenario.obstacles),
        conflict_distance=float(result.scenario.parameters()["metrics.conflict_distance"]),
        obstacle_conflict_distance=float(
            result.scenario.parameters()["metrics.obstacle_conflict_distance"]
        ),
    )
    return _events(result, conflicts), _events(result, collisions)


def find_conflicts(result) -> ProximityEvents:
    """The conflict entries of ``result``: separation < ``metrics.conflict_distance`` or
    clearance < ``metrics.obstacle_conflict_distance``.

    Parameters
    ----------
    result
        A [`fsapio.SimResult`][fsapio.SimResult] with positions recorded.

    Returns
    -------
    ProximityEvents
        ``result.metrics["conflicts"]`` of them with ``record_every = 1``.
    """
    return find_conflicts_and_collisions(result)[0]


def find_collisions(result) -> ProximityEvents:
    """The collision entries of ``result``: separation < r_i + r_j or clearance < r_i (r the
    scenario's body ``radii``).

    Parameters
    ----------
    result
        A [`fsapio.SimResult`][fsapio.SimResult] with positions recorded.

    Returns
    -------
    ProximityEvents
        ``result.metrics["collisions"]`` of them with ``record_every = 1``.
    """
    return find_conflicts_and_collisions(result)[1]
