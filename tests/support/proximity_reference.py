"""The independent NumPy reference of :mod:`fsapio.metrics` (whose functions
the core now computes, ``metrics/proximity.rs``): separations, obstacle clearances, and
the conflict and collision entries, re-derived here with NumPy only.

Definitions (docs/method.md §6): separation the Euclidean drone–drone distance, m; clearance
the signed distance from a drone to a cylinder's surface (the cylinder spans 0 ≤ z ≤
height; negative inside), m; a *conflict* is a pair's entry (rising edge) into
separation < ``conflict_distance`` or clearance < ``obstacle_conflict_distance``; a
*collision* an entry into separation < 2 ``body_radius`` or clearance < ``body_radius``
(one radius for every drone). The first step counts as an entry for every pair already
inside. Close pairs come from a uniform grid over (step, cell) keys above
:data:`BRUTE_FORCE_MAX_DRONES` drones, so the reference scales to big runs (the
benchmark ``benchmarks/bench_proximity.py`` times it against the core).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise, product
from types import SimpleNamespace

import numpy as np
from numpy.typing import NDArray

from fsapio.obstacles import Cylinder

#: Up to this many drones, separations are computed for every pair (brute force).
BRUTE_FORCE_MAX_DRONES = 64

# Elements per chunk of work (about 32 MB of float64 intermediates).
_CHUNK_ELEMENTS = 4_000_000
# Steps whose separations seed the grid cells of a long run.
_SEEDING_STEPS = 32
# Candidate pairs expanded at once by the grid.
_BATCH_CANDIDATES = 2_000_000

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


def _grid_batches(positions: NDArray, distance: float | NDArray):
    """Yields (step, i, j, separation) batches of every pair closer than ``distance``
    (a number, or one per step): a uniform grid of cell ``distance`` keyed by
    (step, cell), candidates from adjacent cells only, expanded at most
    :data:`_BATCH_CANDIDATES` at a time.

    Keys are ordered (step, x cell, y cell, z cell), so the three cells stacked along z
    in one (x, y) column are one contiguous key range: five ranges (the drone's own
    column upward, and four neighbouring columns) cover each adjacent pair once."""
    t_count, n, _ = positions.shape
    per_step = np.broadcast_to(np.asarray(distance, dtype=float), (t_count,))
    chunk = _steps_per_chunk(n, 16)
    for start in range(0, t_count, chunk):
        block = positions[start : start + chunk]
        steps = block.shape[0]
        points = block.reshape(-1, 3)
        cell_size = np.repeat(per_step[start : start + chunk], n)
        cells = np.floor(points / cell_size[:, None])
        cells -= cells.min(axis=0) - 1  # every cell index ≥ 1: offsets of ±1 never wrap
        dims = cells.max(axis=0) + 2
        if float(np.prod(dims)) * steps > 2.0**62:  # keys would overflow int64
            yield from _brute_force_pairs_chunked(block, per_step[start : start + chunk], start)
            continue
        cells = cells.astype(np.int64)
        dims = dims.astype(np.int64)
        step_of = np.repeat(np.arange(steps, dtype=np.int64), n)
        key = ((step_of * dims[0] + cells[:, 0]) * dims[1] + cells[:, 1]) * dims[2] + cells[:, 2]
        order = np.argsort(key, kind="stable")
        sorted_key = key[order]
        sorted_points = points[order]
        limit = cell_size[order]
        for dx, dy in _HALF_COLUMNS:
            shift = (dx * dims[1] + dy) * dims[2]
            own_column = (dx, dy) == (0, 0)
            low = np.searchsorted(sorted_key, sorted_key + shift - (0 if own_column else 1))
            high = np.searchsorted(sorted_key, sorted_key + shift + 1, "right")
            counts = high - low
            cumulative = np.cumsum(counts)
            if cumulative[-1] == 0:
                continue
            cuts = np.searchsorted(
                cumulative, np.arange(_BATCH_CANDIDATES, cumulative[-1], _BATCH_CANDIDATES)
            )
            edges = np.unique(np.concatenate([[0], cuts, [len(counts)]]))
            for first, last in pairwise(edges):
                c = counts[first:last]
                total = int(c.sum())
                if total == 0:
                    continue
                a = np.repeat(np.arange(first, last), c)
                b = np.repeat(low[first:last] - np.cumsum(c) + c, c) + np.arange(total)
                if own_column:  # the own cell: each pair once; the cell above: all
                    keep = b > a
                    a, b = a[keep], b[keep]
                sep = np.linalg.norm(sorted_points[a] - sorted_points[b], axis=-1)
                close = sep < limit[a]
                a, b, sep = order[a[close]], order[b[close]], sep[close]
                i, j = a % n, b % n
                yield a // n + start, np.minimum(i, j), np.maximum(i, j), sep


def _mean_spacing(positions: NDArray) -> NDArray:
    """(T,) spacing s at which the drones' bounding box holds N cells of side s (each
    side at least s): about the nearest-neighbour distance of a uniform swarm, whether
    it fills a volume, a plane or a line."""
    n = positions.shape[1]
    extent = np.ptp(positions, axis=1)  # (T, 3)
    longest = np.maximum(extent.max(axis=1), 1e-9)
    low, high = np.log(longest / n), np.log(longest)  # count(low) ≥ n ≥ count(high)
    for _ in range(40):
        middle = 0.5 * (low + high)
        side = np.exp(middle)[:, None]
        count = np.prod(np.maximum(extent, side) / side, axis=1)
        low, high = np.where(count > n, middle, low), np.where(count > n, high, middle)
    return np.exp(high)


def _cell_load(positions: NDArray, cell_size: NDArray) -> NDArray:
    """(T,) mean over drones of how many drones share its cell (cell ``cell_size``)."""
    t_count, n, _ = positions.shape
    load = np.zeros(t_count)
    chunk = _steps_per_chunk(n, 4)
    for start in range(0, t_count, chunk):
        block = positions[start : start + chunk]
        cells = np.floor(block / cell_size[start : start + chunk, None, None])
        cells -= cells.min(axis=1, keepdims=True)
        dims = cells.reshape(-1, 3).max(axis=0) + 1
        if float(np.prod(dims)) * len(block) > 2.0**62:
            continue  # too spread to crowd
        cells = cells.astype(np.int64)
        dims = dims.astype(np.int64)
        step_of = np.repeat(np.arange(len(block), dtype=np.int64), n)
        flat = cells.reshape(-1, 3)
        key = np.sort(
            ((step_of * dims[0] + flat[:, 0]) * dims[1] + flat[:, 1]) * dims[2] + flat[:, 2]
        )
        first = np.flatnonzero(np.diff(key, prepend=-1))
        counts = np.diff(np.append(first, len(key))).astype(float)
        step_of_cell = key[first] // (dims[0] * dims[1] * dims[2])
        load[start : start + len(block)] = (
            np.bincount(step_of_cell, weights=counts**2, minlength=len(block)) / n
        )
    return load


def _brute_force_pairs_chunked(block: NDArray, distance: NDArray, start: int):
    """Fallback for coordinates too spread for int64 grid keys: one row at a time, O(N)
    memory."""
    out = []
    for s, frame in enumerate(block):
        for i in range(len(frame) - 1):
            sep = np.linalg.norm(frame[i + 1 :] - frame[i], axis=-1)
            (j,) = np.nonzero(sep < distance[s])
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
        else list(_grid_batches(positions, float(distance)))
    )
    if not parts:
        return empty, empty, empty, np.empty(0)
    step, i, j, sep = (np.concatenate(column) for column in zip(*parts, strict=True))
    order = np.lexsort((j, i, step))
    return step[order].astype(np.int64), i[order], j[order], sep[order]


def min_separation_per_step(positions: NDArray[np.float64], start_distance: float = 15.0):
    """(T,) smallest drone–drone separation at each step, m (inf with fewer than two
    drones). Exact; above :data:`BRUTE_FORCE_MAX_DRONES` drones a grid with a cell per
    step sized from the swarm's spread, so time and memory follow the density, not
    N². ``start_distance`` (m) caps the first cell at 64 times itself."""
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
    # Cells of 1.25 times the separation interpolated from a sample of steps (short
    # runs: 2 s / N^(1/3), s the mean spacing, about the closest pair of N uniform
    # drones), halved where drones crowd into few cells (a
    # swarm converging on a point), then doubled for the steps whose nearest pair is
    # beyond the cell: each grid pass is exact for the steps it resolves.
    cell = np.minimum(2.0 * _mean_spacing(positions) / np.cbrt(n), float(start_distance) * 64.0)
    if t_count > 4 * _SEEDING_STEPS:  # separations change smoothly: seed from a sample
        sample = np.unique(np.linspace(0, t_count - 1, _SEEDING_STEPS).round().astype(int))
        seeded = min_separation_per_step(positions[sample], start_distance)
        cell = np.maximum(1.25 * np.interp(np.arange(t_count), sample, seeded), 1e-6)
    for _ in range(40):
        crowded = _cell_load(positions, cell) > 32.0
        if not crowded.any():
            break
        cell[crowded] *= 0.5
    pending = np.arange(t_count)
    while len(pending):
        found = np.full(len(pending), np.inf)
        for step, _, _, sep in _grid_batches(positions[pending], cell[pending]):
            np.minimum.at(found, step, sep)
        resolved = np.isfinite(found)
        best[pending[resolved]] = found[resolved]
        pending = pending[~resolved]
        cell[pending] *= 2.0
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


def _drone_entries(pairs, n: int, threshold: float):
    """Rising edges among the close pairs ``(step, i, j, sep)`` below ``threshold``."""
    step, i, j, sep = pairs
    below = sep < threshold
    step, i, j, sep = step[below], i[below], j[below], sep[below]
    key = i * n + j
    order = np.lexsort((step, key))
    step, i, j, sep, key = step[order], i[order], j[order], sep[order], key[order]
    new = _rising_edges(step, key)
    return step[new], i[new], j[new], sep[new]


def _obstacle_entries(positions: NDArray, obstacles: list[Cylinder], thresholds: list[float]):
    """Per threshold, the rising edges (step, drone, cylinder, clearance) of clearance <
    threshold; the clearances are computed once, in chunks of steps."""
    t_count, n = positions.shape[:2]
    found: list[list[list[NDArray]]] = [[[], [], [], []] for _ in thresholds]
    if obstacles and n:
        chunk = _steps_per_chunk(n, len(obstacles))
        previous = [np.zeros((n, len(obstacles)), dtype=bool) for _ in thresholds]
        for start in range(0, t_count, chunk):
            clearance = cylinder_clearance(positions[start : start + chunk], obstacles)
            for k, threshold in enumerate(thresholds):
                inside = clearance < threshold
                before = np.concatenate([previous[k][None], inside[:-1]])
                s, d, c = np.nonzero(inside & ~before)
                for column, values in zip(
                    found[k], (s + start, d, c, clearance[s, d, c]), strict=True
                ):
                    column.append(values)
                previous[k] = inside[-1]
    empty = (np.empty(0, np.int64),) * 3 + (np.empty(0),)
    return [tuple(np.concatenate(c) for c in f) if f[0] else empty for f in found]


def _events(result, drone_rows, obstacle_rows) -> ProximityEvents:
    positions = result.positions
    steps = np.concatenate([drone_rows[0], obstacle_rows[0]]).astype(np.int64)
    drone = np.concatenate([drone_rows[1], obstacle_rows[1]]).astype(np.int64)
    other = np.concatenate([drone_rows[2], obstacle_rows[2]]).astype(np.int64)
    with_obstacle = np.arange(len(steps)) >= len(drone_rows[0])
    distance = np.concatenate([drone_rows[3], obstacle_rows[3]]).astype(float)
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


def _entries(result, thresholds: list[tuple[float, float]]) -> list[ProximityEvents]:
    """One :class:`ProximityEvents` per (drone–drone, drone–cylinder) threshold pair,
    from one search for close pairs and one pass of clearances."""
    positions = np.asarray(result.positions, dtype=float)
    n = positions.shape[1]
    pairs = close_pairs(positions, max(d for d, _ in thresholds))
    obstacle_rows = _obstacle_entries(
        positions, result.scenario.obstacles, [o for _, o in thresholds]
    )
    return [
        _events(result, _drone_entries(pairs, n, d), rows)
        for (d, _), rows in zip(thresholds, obstacle_rows, strict=True)
    ]


def _threshold(result, name: str) -> float:
    return float(result.scenario.parameters()[name])


def _conflict_thresholds(result) -> tuple[float, float]:
    return (
        _threshold(result, "metrics.conflict_distance"),
        _threshold(result, "metrics.obstacle_conflict_distance"),
    )


def _collision_thresholds(result) -> tuple[float, float]:
    body = _threshold(result, "metrics.body_radius")
    return 2.0 * body, body


def entries(
    positions: NDArray[np.float64],
    obstacles: list[Cylinder],
    thresholds: list[tuple[float, float]],
) -> list[ProximityEvents]:
    """:func:`_entries` on bare positions (T, N, 3) m: one :class:`ProximityEvents`
    per (drone–drone, drone–cylinder) threshold pair; times are the step indices."""
    positions = np.asarray(positions, dtype=float)
    run = SimpleNamespace(
        positions=positions,
        times=np.arange(positions.shape[0], dtype=float),
        scenario=SimpleNamespace(obstacles=obstacles),
    )
    return _entries(run, thresholds)


def find_conflicts(result) -> ProximityEvents:
    """The conflict entries of ``result`` (a :class:`fsapio.SimResult`): separation <
    ``metrics.conflict_distance`` or clearance < ``metrics.obstacle_conflict_distance``.
    With ``record_every = 1`` there are ``result.metrics["conflicts"]`` of them."""
    return _entries(result, [_conflict_thresholds(result)])[0]


def find_collisions(result) -> ProximityEvents:
    """The collision entries of ``result``: separation < 2 ``metrics.body_radius`` or
    clearance < ``metrics.body_radius``; ``result.metrics["collisions"]`` of them with
    ``record_every = 1``."""
    return _entries(result, [_collision_thresholds(result)])[0]


def find_conflicts_and_collisions(result) -> tuple[ProximityEvents, ProximityEvents]:
    """:func:`find_conflicts` and :func:`find_collisions` from one search (what the top
    view draws)."""
    conflicts, collisions = _entries(
        result, [_conflict_thresholds(result), _collision_thresholds(result)]
    )
    return conflicts, collisions
