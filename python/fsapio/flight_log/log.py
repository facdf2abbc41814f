"""A flight log's layout (its columns) and its assembly from the rows the readers
gather: the [`FlightLog`][fsapio.flight_log.FlightLog], its duplicate and coordinate checks, and the
warning for rows that match no other drone."""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fsapio._fsapio import COORDINATE_LIMIT, ConfigError
from fsapio.flight_log.clocks import derive_velocities, match_timestamps
from fsapio.flight_log.memory import GRID_BYTES_PER_CELL, require_memory

REQUIRED_COLUMNS: tuple[str, ...] = ("t", "id", "x", "y", "z")
"""The columns every log has: time (s), drone id, position (m)."""
VELOCITY_COLUMNS: tuple[str, ...] = ("vx", "vy", "vz")
"""The optional velocity columns, m/s (derived from the positions when absent)."""
IGNORED_COLUMNS: tuple[str, ...] = ("score", "zone")
"""Columns a log may carry and the reader ignores (``fsapio run`` writes them)."""
KNOWN_COLUMNS: tuple[str, ...] = REQUIRED_COLUMNS + VELOCITY_COLUMNS + IGNORED_COLUMNS
"""Every column name a log may have; any other is refused."""


class UnmatchedRowsWarning(UserWarning):
    """Rows of a multi-drone flight log that share their frame with no other drone
    (within ``time_tolerance``): each is scored as if its drone flew alone (degree 0,
    score of an isolated drone). Usually a drone whose clock is offset by more than the
    tolerance; the message gives the count, the drones and the tolerance."""


@dataclass(frozen=True)
class FlightLog:
    """A log of N drones at T frames (instants matched within ``time_tolerance``).

    Parameters
    ----------
    times
        (T,) strictly increasing, s.
    ids
        The N drone ids.
    positions
        (T, N, 3), m; NaN where a drone is absent.
    velocities
        (T, N, 3), m/s; NaN where a drone is absent.
    present
        (T, N) bool.
    derived_velocities
        Whether velocities came from finite differences.
    skipped_rows
        Rows dropped for an empty or non-finite number.
    duplicate_rows
        Identical repeated rows dropped.
    source
        The file name.
    time_tolerance
        The tolerance the rows were matched into frames with, s.
    aligned_rows
        The rows whose own ``t`` differed from their frame's (and was replaced by it).
    unmatched_rows
        The rows that share their frame with no other drone (always 0 for a single drone).
    """

    times: NDArray[np.float64]
    ids: tuple[str, ...]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64]
    present: NDArray[np.bool_]
    derived_velocities: bool
    skipped_rows: int
    duplicate_rows: int
    source: str
    time_tolerance: float = 0.0
    aligned_rows: int = 0
    unmatched_rows: int = 0

    @property
    def complete(self) -> bool:
        """Every drone present at every timestamp."""
        return bool(self.present.all())


def parse_cell(text: str) -> float | None:
    """The cell as a float; None for an empty or non-finite cell; raises ValueError."""
    text = text.strip()
    if not text:
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def _id_order(ids: set[str]) -> list[str]:
    try:
        return sorted(ids, key=int)
    except ValueError:
        return sorted(ids)


def check_header(source: str, header: list[str], where: str = "column") -> list[str]:
    """The velocity columns given; raises the header's ConfigErrors."""
    for name in header:
        if name not in KNOWN_COLUMNS:
            raise ConfigError(
                source,
                f"{where} {name!r}",
                f"unknown column; expected {', '.join(KNOWN_COLUMNS)}",
            )
    if len(set(header)) != len(header):
        twice = next(name for name in header if header.count(name) > 1)
        raise ConfigError(source, f"{where} {twice!r}", "appears twice in the header")
    missing = [name for name in REQUIRED_COLUMNS if name not in header]
    if missing:
        raise ConfigError(
            source,
            f"{where} {missing[0]!r}",
            f"missing; the header must name {', '.join(REQUIRED_COLUMNS)}",
        )
    velocity_given = [name for name in VELOCITY_COLUMNS if name in header]
    if velocity_given and len(velocity_given) != 3:
        absent = next(name for name in VELOCITY_COLUMNS if name not in header)
        raise ConfigError(source, f"{where} {absent!r}", "missing; give vx, vy, vz or none of them")
    return velocity_given


def open_text(path: str | os.PathLike[str], source: str) -> Any:
    """``path`` opened as UTF-8 text (a byte-order mark skipped, line ends kept for
    ``csv``); a [`ConfigError`][fsapio.ConfigError] naming ``source`` when it cannot be."""
    try:
        return open(path, newline="", encoding="utf-8-sig")
    except OSError as error:
        raise ConfigError(source, None, error.strerror or str(error)) from None


def assemble(
    source: str,
    rows: Rows,
    velocity_given: bool,
    row_word: str = "line",
    time_tolerance: float | None = None,
    with_lines: bool = False,
) -> FlightLog:
    """The log from the usable rows gathered in ``rows`` (in file order: times, drone
    codes, data (rows, 3 or 6) and, ``with_lines``, each row's line number; else row
    numbers are the 1-based positions), matched into frames within ``time_tolerance``
    ([`match_timestamps`][fsapio.flight_log.match_timestamps]). ``rows`` is emptied as its arrays
    are placed in the grids, so the peak memory is the grids plus about one copy of the rows."""
    t, drone, data, lines = rows.take(with_lines)
    names = list(rows.codes)
    if len(t) == 0:
        raise ConfigError(source, None, "no usable rows (every row is empty or has NaN cells)")
    number = (lambda r: int(lines[r])) if lines is not None else (lambda r: r + 1)
    beyond = np.flatnonzero(((data > COORDINATE_LIMIT) | (data < -COORDINATE_LIMIT)).any(axis=1))
    if len(beyond):
        # named here by line and column, not later as "positions has … at row 0"
        row = int(beyond[0])
        column = int(np.flatnonzero(np.abs(data[row]) > COORDINATE_LIMIT)[0])
        raise ConfigError(
            source,
            f"{row_word} {number(row)}, column {(['x', 'y', 'z', *VELOCITY_COLUMNS])[column]!r}",
            f"{float(data[row, column])!r} is beyond the coordinate limit "
            f"±{COORDINATE_LIMIT:g} (m, m/s)",
        )
    times, time_index, tolerance = match_timestamps(t, drone, time_tolerance)
    ids = _id_order(set(names))
    rank = np.empty(len(names), dtype=np.intp)
    position = {name: i for i, name in enumerate(ids)}
    for code, name in enumerate(names):
        rank[code] = position[name]
    key = time_index.astype(np.int64) * len(ids) + rank[drone]
    del time_index
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    del key
    repeat = np.flatnonzero(sorted_key[1:] == sorted_key[:-1]) + 1
    duplicates = 0
    if len(repeat):
        # the first row of each key (in file order) is kept; a later one must match it
        first = np.searchsorted(sorted_key, sorted_key[repeat])
        later, earlier = order[repeat], order[first]
        close = np.flatnonzero(t[later] != t[earlier])
        if len(close):
            # two samples of one drone within the tolerance: not a duplicate, a tolerance
            # wider than this drone's logging period
            worst = int(np.argmin(later[close]))
            row, base = int(later[close[worst]]), int(earlier[close[worst]])
            raise ConfigError(
                source,
                f"{row_word} {number(row)}",
                f"drone {names[int(drone[row])]!r} has two rows in one frame (t = "
                f"{float(t[base])!r} at {row_word} {number(base)} and t = {float(t[row])!r}): "
                f"time_tolerance = {tolerance:g} s is not below its logging period; "
                "give a smaller time_tolerance (--time-tolerance; 0 for exact times)",
            )
        differ = np.flatnonzero((data[later] != data[earlier]).any(axis=1))
        if len(differ):
            bad = later[differ]
            worst = int(np.argmin(bad))  # the earliest differing row in the file
            row, base = int(bad[worst]), int(earlier[differ[worst]])
            raise ConfigError(
                source,
                f"{row_word} {number(row)}",
                f"duplicate row for t = {float(t[row])!r}, id = {names[int(drone[row])]!r} "
                f"that differs from {row_word} {number(base)}",
            )
        duplicates = len(repeat)
        keep = np.ones(len(order), dtype=bool)
        keep[repeat] = False
        order = order[keep]
        sorted_key = sorted_key[keep]
        del keep
    del drone
    n_times, n_drones = len(times), len(ids)
    require_memory(
        source,
        n_times * n_drones * GRID_BYTES_PER_CELL,
        f"its {n_times} timestamps × {n_drones} drones (a grid of {n_times * n_drones} "
        f"drone-steps, {len(t)} of them logged)",
        None,
        "split the log by time or by drone, or resample it to fewer timestamps",
    )
    # the rows in grid order: cell sorted_key = timestamp × N + drone
    aligned = int((t[order] != times[sorted_key // n_drones]).sum())
    cells = np.zeros(n_times * n_drones, dtype=bool)
    cells[sorted_key] = True
    complete = len(sorted_key) == n_times * n_drones
    positions = _grid(data, order, sorted_key, slice(0, 3), n_times, n_drones, complete)
    velocities = (
        _grid(data, order, sorted_key, slice(3, 6), n_times, n_drones, complete)
        if velocity_given
        else None
    )
    del data, order, sorted_key, t
    present = cells.reshape(n_times, n_drones)
    if velocities is None:
        velocities = derive_velocities(times, positions, present)
    alone = present.sum(axis=1) == 1
    return FlightLog(
        times=times.astype(float),
        ids=tuple(ids),
        positions=positions,
        velocities=velocities,
        present=present,
        derived_velocities=not velocity_given,
        skipped_rows=rows.skipped,
        duplicate_rows=duplicates,
        source=source,
        time_tolerance=tolerance,
        aligned_rows=aligned,
        unmatched_rows=int(alone.sum()) if n_drones > 1 else 0,
    )


def _grid(
    data: NDArray[np.float64],
    order: NDArray[np.intp],
    cells: NDArray[np.int64],
    columns: slice,
    n_times: int,
    n_drones: int,
    complete: bool,
) -> NDArray[np.float64]:
    """(T, N, 3): ``data[order, columns]`` placed at ``cells``, NaN elsewhere (one
    column at a time, so the temporaries are a third of the grid)."""
    grid = (
        np.empty((n_times * n_drones, 3)) if complete else np.full((n_times * n_drones, 3), np.nan)
    )
    for k, column in enumerate(range(columns.start, columns.stop)):
        if complete:  # cells is then 0, 1, 2, …: the rows in grid order
            grid[:, k] = data[order, column]
        else:
            grid[cells, k] = data[order, column]
    return grid.reshape(n_times, n_drones, 3)


def warn_unmatched(log: FlightLog, stacklevel: int = 2) -> None:
    """Issues the [`UnmatchedRowsWarning`][fsapio.flight_log.UnmatchedRowsWarning] of ``log``
    (nothing when every row shares its frame with another drone).

    Parameters
    ----------
    log
        The log.
    stacklevel
        As for ``warnings.warn``.
    """
    if log.unmatched_rows:
        warnings.warn(unmatched_message(log), UnmatchedRowsWarning, stacklevel=stacklevel + 1)


def unmatched_message(log: FlightLog) -> str:
    """The sentence that reports ``log.unmatched_rows``: count, drones, tolerance.

    Parameters
    ----------
    log
        The log.

    Returns
    -------
    str
        The sentence.
    """
    alone = log.present & (log.present.sum(axis=1) == 1)[:, None]
    per_drone = alone.sum(axis=0)
    worst = np.argsort(-per_drone, kind="stable")[: min(3, int((per_drone > 0).sum()))]
    drones = ", ".join(f"{log.ids[i]!r}: {int(per_drone[i])}" for i in worst.tolist())
    more = ", …" if (per_drone > 0).sum() > 3 else ""
    return (
        f"{log.source}: {log.unmatched_rows} of {int(log.present.sum())} rows match no other "
        f"drone's timestamp within time_tolerance = {log.time_tolerance:g} s (rows by drone: "
        f"{drones}{more}); each is scored as if its drone flew alone (degree 0). If a "
        "drone's clock is offset, give a larger time_tolerance (--time-tolerance)"
    )


class Rows:
    """Usable rows gathered block by block: compact arrays, drone ids coded."""

    def __init__(self, width: int) -> None:
        self.width = width
        self.t: list[NDArray[np.float64]] = []
        self.data: list[NDArray[np.float64]] = []
        self.drone: list[NDArray[np.intp]] = []
        self.lines: list[NDArray[np.int64]] = []
        self.codes: dict[str, int] = {}
        self.skipped = 0

    def code(self, names: list[str], used: NDArray[np.intp]) -> NDArray[np.intp]:
        """Global codes for a block's distinct ``names`` (-1 for those not ``used`` by
        a usable row: the drones of skipped rows are not drones of the log)."""
        mapping = np.full(len(names), -1, dtype=np.intp)
        for k in used.tolist():
            mapping[k] = self.codes.setdefault(names[k], len(self.codes))
        return mapping

    def take(
        self, with_lines: bool
    ) -> tuple[
        NDArray[np.float64], NDArray[np.intp], NDArray[np.float64], NDArray[np.int64] | None
    ]:
        """The gathered arrays joined (``t``, ``drone``, ``data``, ``lines`` or None),
        the blocks released."""

        def joined(parts: list[NDArray[Any]], dtype: Any, shape: tuple[int, ...]) -> NDArray[Any]:
            array = np.concatenate(parts) if parts else np.empty(shape, dtype=dtype)
            parts.clear()
            return array

        t = joined(self.t, float, (0,))
        drone = joined(self.drone, np.intp, (0,))
        data = joined(self.data, float, (0, self.width))
        lines = joined(self.lines, np.int64, (0,)) if with_lines else None
        return t, drone, data, lines

    def finish(
        self,
        source: str,
        velocity_given: bool,
        with_lines: bool,
        row_word: str,
        time_tolerance: float | None,
    ) -> FlightLog:
        return assemble(source, self, velocity_given, row_word, time_tolerance, with_lines)
