"""The clocks of a flight log: its sampling interval, the matching of rows into frames
within ``time_tolerance`` (drones whose clocks disagree slightly), and the velocities
derived over time where the log has none."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fsapio._fsapio import InvalidArgumentError

TOLERANCE_FRACTION = 0.25
"""The default ``time_tolerance`` as a fraction of the log's sampling interval (the smallest, over
the drones, of the median interval between a drone's consecutive rows). A quarter: an offset
clock is matched up to a quarter of a step, while two consecutive samples of one drone (a step
apart) can never fall into one frame, and a row half-way between two frames (ambiguous) is never
forced into either."""


def derive_velocities(
    times: NDArray[np.float64], positions: NDArray[np.float64], present: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """Velocities from positions by ``numpy.gradient`` over each run of consecutive present
    timestamps of each drone (see the module docs).

    Parameters
    ----------
    times
        (T,) strictly increasing, s.
    positions
        (T, N, 3), m.
    present
        (T, N) bool.

    Returns
    -------
    numpy.ndarray
        (T, N, 3), m/s; NaN where absent.
    """
    velocities = np.full_like(positions, np.nan)
    always = present.all(axis=0)
    if len(times) > 1 and always.any():
        # drones present throughout: one call per axis over all of them (the same
        # arithmetic element by element as the per-drone loop below; an axis at a time
        # keeps the temporaries to a third of the grid)
        every = bool(always.all())
        for axis in range(3):
            column = positions[:, :, axis] if every else positions[:, always, axis]
            gradient = np.gradient(column, times, axis=0, edge_order=1)
            if every:
                velocities[:, :, axis] = gradient
            else:
                velocities[:, always, axis] = gradient
            del column, gradient
    for i in np.flatnonzero(~always if len(times) > 1 else np.ones_like(always)):
        mask = present[:, i].astype(np.int8)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], mask, [0]])))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            if stop - start == 1:
                velocities[start, i] = 0.0
            else:
                velocities[start:stop, i] = np.gradient(
                    positions[start:stop, i], times[start:stop], axis=0, edge_order=1
                )
    return velocities


def sampling_interval(t: NDArray[np.float64], drone: NDArray[np.intp]) -> float | None:
    """The log's sampling interval, s: the smallest, over the drones, of the median positive
    interval between one drone's consecutive rows.

    A drone's own rows are spaced by its logging period whatever its clock's offset, so the
    offset does not bias this; the median ignores a few lost or jittered rows, and the
    smallest drone keeps a fast-logging drone's consecutive samples out of one frame.

    Parameters
    ----------
    t
        (rows,) the rows' times, s.
    drone
        (rows,) their drone codes.

    Returns
    -------
    float or None
        s; None when no drone has two distinct times.
    """
    order = np.lexsort((t, drone))
    ts, ds = t[order], drone[order]
    same = ds[1:] == ds[:-1]
    gaps = np.diff(ts)
    keep = same & (gaps > 0)
    if not keep.any():
        return None
    owners, gaps = ds[1:][keep], gaps[keep]
    # owners are sorted (rows sorted by drone): split into each drone's gaps
    starts = np.flatnonzero(np.concatenate([[True], owners[1:] != owners[:-1]]))
    return float(min(np.median(part) for part in np.split(gaps, starts[1:])))


def checked_tolerance(time_tolerance: float | None) -> float | None:
    """``time_tolerance`` as a float (None stays None); a clear error otherwise."""
    if time_tolerance is None:
        return None
    if isinstance(time_tolerance, bool) or not isinstance(time_tolerance, (int, float)):
        raise TypeError(
            f"time_tolerance must be a number of seconds or None; got {time_tolerance!r}"
        )
    tolerance = float(time_tolerance)
    if not (math.isfinite(tolerance) and tolerance >= 0.0):
        raise InvalidArgumentError(
            f"time_tolerance must be a finite number of seconds >= 0; got {time_tolerance!r}"
        )
    return tolerance


def match_timestamps(
    t: NDArray[np.float64], drone: NDArray[np.intp], time_tolerance: float | None = None
) -> tuple[NDArray[np.float64], NDArray[np.intp], float]:
    """Groups rows into frames.

    The distinct timestamps are taken in increasing order and each frame gathers those
    within ``tolerance`` of its earliest one (so a frame spans at most ``tolerance`` s); its
    time is the timestamp most of its rows carry (the earliest on a tie), so an exactly
    synchronous log keeps its times unchanged and a drone with an offset clock takes the
    others' times. Positions are not moved: a row matched to a frame δ s from its own time
    is off by |v|·δ (1.5 cm for 1 ms at 15 m/s).

    Parameters
    ----------
    t
        (rows,) the rows' timestamps, s.
    drone
        (rows,) their drone codes (for the default tolerance only).
    time_tolerance
        s, finite and ≥ 0 (0: exact equality, the behaviour of earlier versions); None:
        ``TOLERANCE_FRACTION`` × [`sampling_interval`][fsapio.flight_log.sampling_interval]
        (0 when the interval is unknown: no drone has two timestamps).

    Returns
    -------
    tuple
        ``(times, frame_of_row, tolerance)``: the (T,) frame times, s, the (rows,) frame of
        each row and the tolerance used, s.
    """
    checked = checked_tolerance(time_tolerance)
    if checked is None:
        interval = sampling_interval(t, drone)
        tolerance = 0.0 if interval is None else TOLERANCE_FRACTION * interval
    else:
        tolerance = checked
    unique, inverse, counts = np.unique(t, return_inverse=True, return_counts=True)
    frame = np.arange(len(unique), dtype=np.intp)
    if tolerance > 0.0 and len(unique) > 1:
        # Greedy in time order. A gap wider than the tolerance always starts a frame;
        # only within a run of close timestamps (rare) is the span walked one by one.
        breaks = np.concatenate([[True], np.diff(unique) > tolerance])
        frame = np.cumsum(breaks) - 1
        run_starts = np.flatnonzero(breaks)
        run_ends = np.append(run_starts[1:], len(unique))
        if (unique[run_ends - 1] - unique[run_starts] > tolerance).any():
            frame = np.empty(len(unique), dtype=np.intp)
            number, first = -1, -math.inf
            for k, u in enumerate(unique.tolist()):
                if u - first > tolerance:
                    number, first = number + 1, u
                frame[k] = number
    n_frames = int(frame[-1]) + 1 if len(frame) else 0
    # each frame's time: the timestamp with the most rows, the earliest on a tie
    best = np.lexsort((unique, -counts, frame))
    first_of_frame = best[np.concatenate([[True], frame[best][1:] != frame[best][:-1]])]
    times = unique[first_of_frame]
    assert len(times) == n_frames
    return times, frame[inverse].astype(np.intp), tolerance
