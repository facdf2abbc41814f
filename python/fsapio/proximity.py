"""How close the drones came, recomputed from recorded positions: separations, obstacle
clearances, and the conflict and collision entries the run's metrics count.

The figures (:mod:`fsapio.plots`) need these per recorded step; the run's ``metrics``
dict only keeps run-level totals. Definitions follow ``metrics.rs`` (SPEC.md §6):

- separation: Euclidean drone–drone distance, m;
- clearance: signed distance from a drone to a cylinder's surface (the cylinder spans
  0 ≤ z ≤ height; negative inside), m;
- a *conflict* is a pair's entry (rising edge) into separation < ``conflict_distance``
  or clearance < ``obstacle_conflict_distance``; a *collision* an entry into separation
  < 2 ``body_radius`` or clearance < ``body_radius``. The first recorded step counts as
  an entry for every pair already inside.

With ``record_every = 1`` the counts equal the metrics ``conflicts`` and
``collisions``; with a coarser recording, entries between recorded steps are not seen.
Everything is numpy only and scales to large swarms: close pairs come from a uniform
grid over (step, cell) keys, processed in chunks of steps, so memory grows with the
number of close pairs, never with N².
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import numpy as np
from numpy.typing import NDArray

from fsapio.obstacles import Cylinder

#: Up to this many drones, separations are computed for every pair (brute force).
BRUTE_FORCE_MAX_DRONES = 64

# Elements per chunk of work (about 32 MB of float64 intermediates).
_CHUNK_ELEMENTS = 4_000_000

# The drone's own (x, y) column and the four neighbouring columns with a
# lexicographically positive offset: each unordered pair of adjacent columns once.
_HALF_COLUMNS = [(0, 0), *(o for o in product((-1, 0, 1), repeat=2) if o > (0, 0))]


def cylinder_clearance(points: NDArray[np.float64], obstacles: list[Cylinder]) -> NDArray:
    """Signed clearance (m) of ``points`` (..., 3) to each cylinder: (..., K). Outside
    it is the distance to the solid cylinder; inside, minus the distance to the
    nearest face (side, top or ground)."""
    points = np.asarray(points, dtype=float)
    if not obstacles:
        return np.empty((*points.shape[:-1], 0))
    table = np.array([c.as_tuple() for c in obstacles])
    cx, cy, radius, height = (table[:, k] for k in range(4))
    x, y, z = (points[..., k, None] for k in range(3))
    radial = np.hypot(x - cx, y - cy) - radius
    vertical = np.maximum(z - height, -z)  # > 0 above the top or below the ground
    outside = np.hypot(np.maximum(radial, 0.0), np.maximum(vertical, 0.0))
    inside = np.maximum(radial, vertical)  # both ≤ 0 inside: minus the nearest face
    return np.where((radial > 0) | (vertical > 0), outside, inside)


def _steps_per_chunk(n: int, per_drone: int = 1) -> int:
    return max(1, _CHUNK_ELEMENTS // max(1, n * per_drone))


def _brute_force_pairs(positions: NDArray, distance: float):
    """(step, i, j, separation) of every pair closer than ``distance``, small N."""
    t_count, n, _ = positions.shape
    first, second = np.triu_indices(n, 1)
    out = []
    chunk = _steps_per_chunk(len(first), 3)
    for start in range(0, t_count, chunk):
        block = positions[start : start + chunk]
        sep = np.linalg.norm(block[:, first] - block[:, second], axis=-1)
        steps, pairs = np.nonzero(sep < distance)
        out.append((steps + start, first[pairs], second[pairs], sep[steps, pairs]))
    return out


def _grid_pairs(positions: NDArray, distance: float):
    """(step, i, j, separation) of every pair closer than ``distance``: a uniform grid of
    cell ``distance`` keyed by (step, cell), candidates from adjacent cells only.

    Keys are ordered (step, x cell, y cell, z cell), so the three cells stacked along z
    in one (x, y) column are one contiguous key range: five ranges (the drone's own
    column upward, and four neighbouring columns) cover each adjacent pair once."""
    t_count, n, _ = positions.shape
    out = []
    chunk = _steps_per_chunk(n, 16)
    for start in range(0, t_count, chunk):
        block = positions[start : start + chunk]
        steps = block.shape[0]
        points = block.reshape(-1, 3)
        cells = np.floor(points / distance)
        cells -= cells.min(axis=0) - 1  # every cell index ≥ 1: offsets of ±1 never wrap
        dims = cells.max(axis=0) + 2
        if float(np.prod(dims)) * steps > 2.0**62:  # keys would overflow int64
            out.extend(_brute_force_pairs_chunked(block, distance, start))
            continue
        cells = cells.astype(np.int64)
        dims = dims.astype(np.int64)
        step_of = np.repeat(np.arange(steps, dtype=np.int64), n)
        key = ((step_of * dims[0] + cells[:, 0]) * dims[1] + cells[:, 1]) * dims[2] + cells[:, 2]
        order = np.argsort(key, kind="stable")
        sorted_key = key[order]
        sorted_points = points[order]
        rank = np.arange(len(key))
        for dx, dy in _HALF_COLUMNS:
            shift = (dx * dims[1] + dy) * dims[2]
            own_column = (dx, dy) == (0, 0)
            low = np.searchsorted(sorted_key, sorted_key + shift - (0 if own_column else 1))
            high = np.searchsorted(sorted_key, sorted_key + shift + 1, "right")
            counts = high - low
            total = int(counts.sum())
            if total == 0:
                continue
            a = np.repeat(rank, counts)
            b = np.repeat(low - np.cumsum(counts) + counts, counts) + np.arange(total)
            if own_column:  # the own cell: each pair once; the cell above: all
                keep = b > a
                a, b = a[keep], b[keep]
            sep = np.linalg.norm(sorted_points[a] - sorted_points[b], axis=-1)
            close = sep < distance
            a, b, sep = order[a[close]], order[b[close]], sep[close]
            i, j = a % n, b % n
            out.append((a // n + start, np.minimum(i, j), np.maximum(i, j), sep))
    return out


def _brute_force_pairs_chunked(block: NDArray, distance: float, start: int):
    """Fallback for coordinates too spread for int64 grid keys: row chunks, O(N) memory
    per row."""
    out = []
    for s, frame in enumerate(block):
        for i in range(len(frame) - 1):
            sep = np.linalg.norm(frame[i + 1 :] - frame[i], axis=-1)
            (j,) = np.nonzero(sep < distance)
            out.append((np.full(len(j), start + s), np.full(len(j), i), j + i + 1, sep[j]))
    return out


def close_pairs(positions: NDArray[np.float64], distance: float):
    """Every drone pair closer than ``distance`` (m) at every step of ``positions``
    (T, N, 3): four arrays ``(step, i, j, separation)`` with i < j, sorted by step."""
    positions = np.asarray(positions, dtype=float)
    if positions.ndim != 3 or positions.shape[2] != 3:
        raise ValueError(f"positions has shape {positions.shape}; expected (T, N, 3)")
    if not distance > 0:
        raise ValueError(f"distance must be > 0; got {distance}")
    n = positions.shape[1]
    empty = np.empty(0, dtype=np.int64)
    if n < 2 or positions.shape[0] == 0:
        return empty, empty, empty, np.empty(0)
    parts = (
        _brute_force_pairs(positions, distance)
        if n <= BRUTE_FORCE_MAX_DRONES
        else _grid_pairs(positions, distance)
    )
    if not parts:
        return empty, empty, empty, np.empty(0)
    step, i, j, sep = (np.concatenate(column) for column in zip(*parts, strict=True))
    order = np.lexsort((j, i, step))
    return step[order].astype(np.int64), i[order], j[order], sep[order]


def min_separation_per_step(positions: NDArray[np.float64], start_distance: float = 15.0):
    """(T,) smallest drone–drone separation at each step, m (inf with fewer than two
    drones). Exact: steps whose closest pair is beyond the grid cell are redone with
    the cell doubled, so the cost follows the swarm's density, not N²."""
    positions = np.asarray(positions, dtype=float)
    t_count, n = positions.shape[:2]
    best = np.full(t_count, np.inf)
    if n < 2:
        return best
    if n <= BRUTE_FORCE_MAX_DRONES:
        first, second = np.triu_indices(n, 1)
        chunk = _steps_per_chunk(len(first), 3)
        for start in range(0, t_count, chunk):
            block = positions[start : start + chunk]
            sep = np.linalg.norm(block[:, first] - block[:, second], axis=-1)
            best[start : start + chunk] = sep.min(axis=1)
        return best
    pending = np.arange(t_count)
    distance = float(start_distance)
    while len(pending):
        step, _, _, sep = close_pairs(positions[pending], distance)
        found = np.full(len(pending), np.inf)
        np.minimum.at(found, step, sep)
        resolved = np.isfinite(found)
        best[pending[resolved]] = found[resolved]
        pending = pending[~resolved]
        distance *= 2.0
    return best


def min_clearance_per_step(positions: NDArray[np.float64], obstacles: list[Cylinder]):
    """(T,) smallest drone–cylinder clearance at each step, m (inf without obstacles)."""
    positions = np.asarray(positions, dtype=float)
    t_count, n = positions.shape[:2]
    best = np.full(t_count, np.inf)
    if not obstacles or n == 0:
        return best
    chunk = _steps_per_chunk(n, len(obstacles))
    for start in range(0, t_count, chunk):
        clearance = cylinder_clearance(positions[start : start + chunk], obstacles)
        best[start : start + chunk] = clearance.min(axis=(1, 2))
    return best


@dataclass(frozen=True)
class ProximityEvents:
    """Entries of pairs into conflict (or collision), one row per entry.

    ``step`` recorded step index; ``time`` s; ``drone`` the drone (the lower index of
    a drone pair); ``other`` the second drone, or the cylinder's index in
    ``scenario.obstacles`` when ``with_obstacle``; ``position`` (E, 3) m, the pair's
    midpoint (drone pair) or the drone (obstacle); ``distance`` the separation or
    clearance at entry, m.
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


def _rising_edges(step: NDArray, pair_key: NDArray) -> NDArray[np.bool_]:
    """Rows (sorted by key, then step) where a pair is in and was not at the step before."""
    if len(step) == 0:
        return np.zeros(0, dtype=bool)
    new = np.ones(len(step), dtype=bool)
    new[1:] = (pair_key[1:] != pair_key[:-1]) | (step[1:] != step[:-1] + 1)
    return new


def _entries(result, drone_threshold: float, obstacle_threshold: float) -> ProximityEvents:
    positions = np.asarray(result.positions, dtype=float)
    t_count, n = positions.shape[:2]
    obstacles = result.scenario.obstacles

    step, i, j, sep = close_pairs(positions, drone_threshold)
    key = i * n + j
    order = np.lexsort((step, key))
    step, i, j, sep, key = step[order], i[order], j[order], sep[order], key[order]
    new = _rising_edges(step, key)
    drone_rows = (step[new], i[new], j[new], sep[new])

    o_steps, o_drones, o_cyl, o_clear = [], [], [], []
    if obstacles and n:
        chunk = _steps_per_chunk(n, len(obstacles))
        previous = np.zeros((n, len(obstacles)), dtype=bool)
        for start in range(0, t_count, chunk):
            clearance = cylinder_clearance(positions[start : start + chunk], obstacles)
            inside = clearance < obstacle_threshold
            before = np.concatenate([previous[None], inside[:-1]])
            s, d, c = np.nonzero(inside & ~before)
            o_steps.append(s + start)
            o_drones.append(d)
            o_cyl.append(c)
            o_clear.append(clearance[s, d, c])
            previous = inside[-1]
    if o_steps:
        obstacle_rows = tuple(np.concatenate(x) for x in (o_steps, o_drones, o_cyl, o_clear))
    else:
        obstacle_rows = (np.empty(0, np.int64),) * 3 + (np.empty(0),)

    steps = np.concatenate([drone_rows[0], obstacle_rows[0]]).astype(np.int64)
    drone = np.concatenate([drone_rows[1], obstacle_rows[1]]).astype(np.int64)
    other = np.concatenate([drone_rows[2], obstacle_rows[2]]).astype(np.int64)
    with_obstacle = np.arange(len(steps)) >= len(drone_rows[0])
    distance = np.concatenate([drone_rows[3], obstacle_rows[3]])
    at = positions[steps, drone] if len(steps) else np.empty((0, 3))
    mate = np.where(with_obstacle, drone, other)
    position = 0.5 * (at + positions[steps, mate]) if len(steps) else at
    order = np.lexsort((other, drone, steps))
    return ProximityEvents(
        step=steps[order],
        time=np.asarray(result.times, dtype=float)[steps[order]],
        drone=drone[order],
        other=other[order],
        with_obstacle=with_obstacle[order],
        position=position[order],
        distance=distance[order],
    )


def _threshold(result, name: str) -> float:
    return float(result.scenario.parameters()[name])


def find_conflicts(result) -> ProximityEvents:
    """The conflict entries of ``result`` (a :class:`fsapio.SimResult`): separation <
    ``metrics.conflict_distance`` or clearance < ``metrics.obstacle_conflict_distance``.
    With ``record_every = 1`` there are ``result.metrics["conflicts"]`` of them."""
    return _entries(
        result,
        _threshold(result, "metrics.conflict_distance"),
        _threshold(result, "metrics.obstacle_conflict_distance"),
    )


def find_collisions(result) -> ProximityEvents:
    """The collision entries of ``result``: separation < 2 ``metrics.body_radius`` or
    clearance < ``metrics.body_radius``; ``result.metrics["collisions"]`` of them with
    ``record_every = 1``."""
    body = _threshold(result, "metrics.body_radius")
    return _entries(result, 2.0 * body, body)
