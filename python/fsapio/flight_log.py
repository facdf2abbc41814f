"""Recorded trajectories read from CSV or Parquet: the input of ``fsapio score``.

The layout is the one ``fsapio run`` writes (``trajectory.csv``): a header line naming
the columns, then one row per drone per timestamp (UTF-8, with or without a byte-order
mark; LF or CRLF line ends). A Parquet file (recognised by its ``PAR1`` magic bytes)
holds the same columns, numeric or text; its errors name data rows (``row 1`` is the
first) instead of lines. Columns, in any order:

* ``t`` (s), ``id`` (any text; ids that are all integers are ordered numerically,
  otherwise as text), ``x``, ``y``, ``z`` (m) — required;
* ``vx``, ``vy``, ``vz`` (m/s) — optional, all three or none. Without them the
  velocities are derived from the positions, drone by drone, by finite differences in
  time (:func:`numpy.gradient`: second-order central differences between samples,
  first-order one-sided differences at the first and last sample of each run of
  consecutive timestamps where the drone is present; 0 for a lone sample);
* ``score``, ``zone`` — accepted (``run`` writes them) and ignored.

Any other column, a missing required one, or a row with the wrong number of cells is
a :class:`~fsapio.ConfigError`. Faults handled, and how:

* rows out of time order are sorted (stable, by ``t``);
* clocks that disagree slightly: rows are matched into *frames* (the instants at which
  the drones are scored together) within ``time_tolerance`` seconds — see
  :func:`match_timestamps`. The default is :data:`TOLERANCE_FRACTION` (a quarter) of
  the log's own sampling interval; ``time_tolerance=0`` asks for exact equality. A row
  that shares its frame with no other drone (its drone's clock is off by more than the
  tolerance, or the others are absent) is scored as if that drone flew alone — degree
  0, no neighbours — so the readers count such rows and warn
  (:class:`UnmatchedRowsWarning`; ``fsapio score`` prints the count);
* a drone absent at some frames (it disappeared and reappeared, or rows are missing)
  is scored only where present: the indicators of a frame are computed among the
  drones present at it;
* a duplicate ``(t, id)`` row identical to an earlier one is dropped (counted); one
  that differs is a ConfigError (which to trust cannot be decided);
* a row with an empty, NaN or infinite number, or an empty ``id``, is skipped
  (counted, and ``fsapio score`` prints the count on standard error); a cell that is
  not a number at all is a ConfigError naming the line and column; blank lines are
  ignored.

The file is read in blocks of :data:`BLOCK_BYTES` (``pyarrow.csv.open_csv``, Parquet
row batches) and each block is reduced to NumPy arrays at once, so the memory held is
the result plus one block, not the text. Cells that Arrow's number parser rejects but
Python's ``float`` accepts (``1_000``, non-ASCII digits), and every error, go to an
exact line-by-line reader (:func:`read_flight_log_python`, also streamed), which
decides the result or the message: the two readers give the same arrays and the same
errors.
"""

from __future__ import annotations

import csv
import math
import os
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fsapio._fsapio import COORDINATE_LIMIT, ConfigError
from fsapio._uninterrupted import uninterrupted

REQUIRED_COLUMNS: tuple[str, ...] = ("t", "id", "x", "y", "z")
VELOCITY_COLUMNS: tuple[str, ...] = ("vx", "vy", "vz")
IGNORED_COLUMNS: tuple[str, ...] = ("score", "zone")
KNOWN_COLUMNS: tuple[str, ...] = REQUIRED_COLUMNS + VELOCITY_COLUMNS + IGNORED_COLUMNS

#: Bytes of CSV text parsed per block (rows per Parquet batch: this divided by 64).
BLOCK_BYTES = 1 << 23

#: The default ``time_tolerance`` as a fraction of the log's sampling interval (the
#: smallest, over the drones, of the median interval between a drone's consecutive
#: rows). A quarter: an offset clock is matched up to a quarter of a step, while two
#: consecutive samples of one drone (a step apart) can never fall into one frame, and a
#: row half-way between two frames (ambiguous) is never forced into either.
TOLERANCE_FRACTION = 0.25


class UnmatchedRowsWarning(UserWarning):
    """Rows of a multi-drone flight log that share their frame with no other drone
    (within ``time_tolerance``): each is scored as if its drone flew alone (degree 0,
    score of an isolated drone). Usually a drone whose clock is offset by more than the
    tolerance; the message gives the count, the drones and the tolerance."""


@dataclass(frozen=True)
class FlightLog:
    """A log of N drones at T frames (instants matched within ``time_tolerance``).

    ``times`` (T,) strictly increasing, s; ``ids`` the N drone ids; ``positions`` and
    ``velocities`` (T, N, 3), NaN where a drone is absent; ``present`` (T, N) bool;
    ``derived_velocities`` whether velocities came from finite differences;
    ``skipped_rows`` rows dropped for an empty or non-finite number; ``duplicate_rows``
    identical repeated rows dropped; ``source`` the file name; ``time_tolerance`` the
    tolerance the rows were matched into frames with (s); ``aligned_rows`` the rows
    whose own ``t`` differed from their frame's (and was replaced by it);
    ``unmatched_rows`` the rows that share their frame with no other drone (always 0
    for a single drone).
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


def _number(text: str) -> float | None:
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


def derive_velocities(
    times: NDArray[np.float64], positions: NDArray[np.float64], present: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """Velocities (T, N, 3) from positions by :func:`numpy.gradient` over each run of
    consecutive present timestamps of each drone (see the module docs); NaN where
    absent."""
    velocities = np.full_like(positions, np.nan)
    always = present.all(axis=0)
    if len(times) > 1 and always.any():
        # drones present throughout: one call over all of them (the same arithmetic
        # element by element as the per-drone loop below)
        velocities[:, always] = np.gradient(positions[:, always], times, axis=0, edge_order=1)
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
    """The log's sampling interval, s: the smallest, over the drones, of the median
    positive interval between one drone's consecutive rows (``t`` the rows' times,
    ``drone`` their drone codes). A drone's own rows are spaced by its logging period
    whatever its clock's offset, so the offset does not bias this; the median ignores a
    few lost or jittered rows, and the smallest drone keeps a fast-logging drone's
    consecutive samples out of one frame. None when no drone has two distinct times."""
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


def _checked_tolerance(time_tolerance: float | None) -> float | None:
    """``time_tolerance`` as a float (None stays None); a clear error otherwise."""
    if time_tolerance is None:
        return None
    if isinstance(time_tolerance, bool) or not isinstance(time_tolerance, (int, float)):
        raise TypeError(
            f"time_tolerance must be a number of seconds or None; got {time_tolerance!r}"
        )
    tolerance = float(time_tolerance)
    if not (math.isfinite(tolerance) and tolerance >= 0.0):
        raise ValueError(
            f"time_tolerance must be a finite number of seconds >= 0; got {time_tolerance!r}"
        )
    return tolerance


def match_timestamps(
    t: NDArray[np.float64], drone: NDArray[np.intp], time_tolerance: float | None = None
) -> tuple[NDArray[np.float64], NDArray[np.intp], float]:
    """Groups rows into frames: ``(times, frame_of_row, tolerance)``.

    ``t`` (rows,) the rows' timestamps, s; ``drone`` their drone codes (for the default
    tolerance only). The distinct timestamps are taken in increasing order and each
    frame gathers those within ``tolerance`` of its earliest one (so a frame spans at
    most ``tolerance`` s); its time is the timestamp most of its rows carry (the
    earliest on a tie), so an exactly synchronous log keeps its times unchanged and a
    drone with an offset clock takes the others' times. Positions are not moved: a row
    matched to a frame δ s from its own time is off by |v|·δ (1.5 cm for 1 ms at
    15 m/s).

    ``time_tolerance``: s, finite and ≥ 0 (0: exact equality, the behaviour of earlier
    versions); None: :data:`TOLERANCE_FRACTION` × :func:`sampling_interval` (0 when the
    interval is unknown: no drone has two timestamps)."""
    checked = _checked_tolerance(time_tolerance)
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


def _check_header(source: str, header: list[str], where: str = "column") -> list[str]:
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


def _open_text(path: str | os.PathLike[str], source: str) -> Any:
    try:
        return open(path, newline="", encoding="utf-8-sig")
    except OSError as error:
        raise ConfigError(source, None, error.strerror or str(error)) from None


def _assemble(
    source: str,
    t: NDArray[np.float64],
    drone: NDArray[np.intp],
    names: list[str],
    data: NDArray[np.float64],
    lines: NDArray[np.int64] | None,
    velocity_given: bool,
    skipped: int,
    row_word: str = "line",
    time_tolerance: float | None = None,
) -> FlightLog:
    """The log from its usable rows in file order: times ``t``, drone codes ``drone``
    into ``names``, ``data`` (rows, 3 or 6) and each row's line number (None: row
    numbers are the 1-based positions); rows matched into frames within
    ``time_tolerance`` (:func:`match_timestamps`)."""
    if len(t) == 0:
        raise ConfigError(source, None, "no usable rows (every row is empty or has NaN cells)")
    number = (lambda r: int(lines[r])) if lines is not None else (lambda r: r + 1)
    beyond = np.abs(data) > COORDINATE_LIMIT
    if beyond.any():
        # named here by line and column, not later as "positions has … at row 0"
        row, column = (int(k) for k in np.argwhere(beyond)[0])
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
    drone_index = rank[drone]
    key = time_index.astype(np.int64) * len(ids) + drone_index
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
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
    shape = (len(times), len(ids), 3)
    positions = np.full(shape, np.nan)
    velocities = np.full(shape, np.nan)
    present = np.zeros(shape[:2], dtype=bool)
    at_time, of_drone = time_index[order], drone_index[order]
    positions[at_time, of_drone] = data[order, :3]
    if velocity_given:
        velocities[at_time, of_drone] = data[order, 3:6]
    present[at_time, of_drone] = True
    if not velocity_given:
        velocities = derive_velocities(times, positions, present)
    kept_t = t[order]
    alone = present.sum(axis=1) == 1
    return FlightLog(
        times=times.astype(float),
        ids=tuple(ids),
        positions=positions,
        velocities=velocities,
        present=present,
        derived_velocities=not velocity_given,
        skipped_rows=skipped,
        duplicate_rows=duplicates,
        source=source,
        time_tolerance=tolerance,
        aligned_rows=int((kept_t != times[at_time]).sum()),
        unmatched_rows=int(alone.sum()) if len(ids) > 1 else 0,
    )


def warn_unmatched(log: FlightLog, stacklevel: int = 2) -> None:
    """Issues the :class:`UnmatchedRowsWarning` of ``log`` (nothing when every row
    shares its frame with another drone)."""
    if log.unmatched_rows:
        warnings.warn(unmatched_message(log), UnmatchedRowsWarning, stacklevel=stacklevel + 1)


def unmatched_message(log: FlightLog) -> str:
    """The sentence that reports ``log.unmatched_rows``: count, drones, tolerance."""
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


class _Rows:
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

    def finish(
        self,
        source: str,
        velocity_given: bool,
        with_lines: bool,
        row_word: str,
        time_tolerance: float | None,
    ) -> FlightLog:
        def joined(parts: list[NDArray[Any]], dtype: Any, shape: tuple[int, ...]) -> NDArray[Any]:
            return np.concatenate(parts) if parts else np.empty(shape, dtype=dtype)

        return _assemble(
            source,
            joined(self.t, float, (0,)),
            joined(self.drone, np.intp, (0,)),
            list(self.codes),
            joined(self.data, float, (0, self.width)),
            joined(self.lines, np.int64, (0,)) if with_lines else None,
            velocity_given,
            self.skipped,
            row_word,
            time_tolerance,
        )


def read_flight_log_python(
    path: str | os.PathLike[str], time_tolerance: float | None = None
) -> FlightLog:
    """Reads a log line by line with :mod:`csv` (see the module docs): the exact
    reference for every cell Python's ``float`` accepts, and the source of every error
    message (line and column). Slower than :func:`read_flight_log`, same result (and the
    same ``time_tolerance`` and :class:`UnmatchedRowsWarning`)."""
    log = _read_python(path, _checked_tolerance(time_tolerance))
    warn_unmatched(log)
    return log


def _read_python(path: str | os.PathLike[str], time_tolerance: float | None) -> FlightLog:
    source = str(path)
    handle = _open_text(path, source)
    with handle:
        try:
            reader = csv.reader(handle)
            header_row = next(reader, None)
            if header_row is None:
                raise ConfigError(
                    source, None, "empty file; expected a header line naming the columns"
                )
            header = [name.strip() for name in header_row]
            velocity_given = _check_header(source, header)
            numeric = ["t", "x", "y", "z", *velocity_given]
            columns = [header.index(name) for name in numeric]
            id_column = header.index("id")
            rows = _Rows(len(numeric) - 1)
            t: list[float] = []
            data: list[tuple[float, ...]] = []
            drones: list[int] = []
            lines: list[int] = []
            for line, row in enumerate(reader, start=2):
                if not row or all(not cell.strip() for cell in row):
                    continue
                if len(row) != len(header):
                    raise ConfigError(
                        source,
                        f"line {line}",
                        f"has {len(row)} cells; the header names {len(header)}",
                    )
                values = []
                for name, column in zip(numeric, columns, strict=True):
                    try:
                        values.append(_number(row[column]))
                    except ValueError:
                        raise ConfigError(
                            source,
                            f"line {line}, column {name!r}",
                            f"not a number: {row[column]!r}",
                        ) from None
                drone = row[id_column].strip()
                if any(v is None for v in values) or not drone:
                    rows.skipped += 1
                    continue
                t.append(values[0])  # type: ignore[arg-type]
                data.append(tuple(values[1:]))  # type: ignore[arg-type]
                drones.append(rows.codes.setdefault(drone, len(rows.codes)))
                lines.append(line)
        except (csv.Error, UnicodeDecodeError) as error:
            raise ConfigError(source, None, f"not a readable CSV file ({error})") from None
    if t:
        rows.t.append(np.array(t, dtype=float))
        rows.data.append(np.array(data, dtype=float).reshape(len(t), rows.width))
        rows.drone.append(np.array(drones, dtype=np.intp))
        rows.lines.append(np.array(lines, dtype=np.int64))
    return rows.finish(source, bool(velocity_given), True, "line", time_tolerance)


class _Fallback(Exception):
    """The fast reader met something only the exact reader can settle."""


def _is_parquet(path: str | os.PathLike[str]) -> bool:
    try:
        with open(path, "rb") as handle:
            return handle.read(4) == b"PAR1"
    except OSError:
        return False


def read_flight_log(path: str | os.PathLike[str], time_tolerance: float | None = None) -> FlightLog:
    """Reads a CSV or Parquet log in blocks (see the module docs for the layout, the
    faults handled and the memory held).

    ``time_tolerance``: s; rows whose timestamps lie this close are one frame
    (:func:`match_timestamps`); None (default): a quarter of the log's sampling interval;
    0: exact equality. Rows that share their frame with no other drone are counted in
    ``unmatched_rows`` and reported by an :class:`UnmatchedRowsWarning`."""
    log = _read(path, _checked_tolerance(time_tolerance))
    warn_unmatched(log)
    return log


def _read(path: str | os.PathLike[str], time_tolerance: float | None) -> FlightLog:
    source = str(path)
    if _is_parquet(path):
        return _read_parquet(path, source, time_tolerance)
    handle = _open_text(path, source)
    with handle:
        try:
            header_row = next(csv.reader(handle), None)
        except (csv.Error, UnicodeDecodeError) as error:
            raise ConfigError(source, None, f"not a readable CSV file ({error})") from None
    if header_row is None:
        raise ConfigError(source, None, "empty file; expected a header line naming the columns")
    header = [name.strip() for name in header_row]
    velocity_given = _check_header(source, header)
    try:
        return _read_csv_arrow(path, source, header, velocity_given, time_tolerance)
    except _Fallback:
        return _read_python(path, time_tolerance)


def _block_rows(
    rows: _Rows,
    columns: dict[str, Any],
    numeric: list[str],
    others: list[str],
) -> None:
    """Adds one block's usable rows to ``rows``: ``columns`` Arrow arrays by name
    (numeric ones float64, ``id`` and ``others`` text)."""
    import pyarrow.compute as pc

    values = np.column_stack(
        [columns[name].to_numpy(zero_copy_only=False) for name in numeric]
    ).astype(float, copy=False)
    ids = pc.utf8_trim_whitespace(columns["id"].fill_null(""))
    encoded = pc.dictionary_encode(ids)
    names = encoded.dictionary.to_pylist()
    codes = encoded.indices.to_numpy(zero_copy_only=False).astype(np.intp, copy=False)
    empty_id = np.array([n == "" for n in names] or [False], dtype=bool)[codes]
    finite = np.isfinite(values).all(axis=1)  # null cells arrive as NaN
    usable = finite & ~empty_id
    unusable = ~usable
    if unusable.any():
        # blank rows (every cell empty) are ignored, the others counted as skipped
        blank = np.isnan(values).all(axis=1) & empty_id
        for name in others:
            text = pc.utf8_trim_whitespace(columns[name].fill_null(""))
            blank &= pc.equal(text, "").to_numpy(zero_copy_only=False)
        rows.skipped += int((unusable & ~blank).sum())
    mapping = rows.code(names, np.unique(codes[usable]))
    rows.t.append(values[usable, 0].copy())
    rows.data.append(values[usable, 1:].copy())
    rows.drone.append(mapping[codes[usable]])


def _read_csv_arrow(
    path: str | os.PathLike[str],
    source: str,
    header: list[str],
    velocity_given: list[str],
    time_tolerance: float | None,
) -> FlightLog:
    with uninterrupted():  # see fsapio._uninterrupted
        import pyarrow as pa
        import pyarrow.compute  # imported here, used by _block_rows
        import pyarrow.csv as pacsv

    numeric = ["t", "x", "y", "z", *velocity_given]
    others = [name for name in header if name not in numeric and name != "id"]
    types = {name: pa.float64() for name in numeric}
    types.update({name: pa.string() for name in ["id", *others]})
    try:
        reader = pacsv.open_csv(
            path,
            read_options=pacsv.ReadOptions(
                column_names=header, skip_rows=1, block_size=BLOCK_BYTES, use_threads=True
            ),
            parse_options=pacsv.ParseOptions(newlines_in_values=False),
            convert_options=pacsv.ConvertOptions(
                column_types=types,
                null_values=[""],
                strings_can_be_null=False,
                quoted_strings_can_be_null=False,
            ),
        )
    except (pa.ArrowInvalid, pa.ArrowNotImplementedError, UnicodeDecodeError):
        raise _Fallback from None
    rows = _Rows(len(numeric) - 1)
    with reader:
        while True:
            try:
                batch = reader.read_next_batch()
            except StopIteration:
                break
            except (pa.ArrowInvalid, pa.ArrowNotImplementedError, UnicodeDecodeError):
                raise _Fallback from None
            columns = {name: batch.column(k) for k, name in enumerate(batch.schema.names)}
            _block_rows(rows, columns, numeric, others)
    try:
        return rows.finish(source, bool(velocity_given), False, "line", time_tolerance)
    except ConfigError:
        # Line numbers of blank lines are not known to Arrow: the exact reader names them.
        raise _Fallback from None


def _read_parquet(
    path: str | os.PathLike[str], source: str, time_tolerance: float | None
) -> FlightLog:
    with uninterrupted():  # see fsapio._uninterrupted
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

    try:
        file = pq.ParquetFile(path)
    except (OSError, pa.ArrowException) as error:
        raise ConfigError(source, None, f"not a readable Parquet file ({error})") from None
    header = list(file.schema_arrow.names)
    velocity_given = _check_header(source, header)
    numeric = ["t", "x", "y", "z", *velocity_given]
    others = [name for name in header if name not in numeric and name != "id"]
    rows = _Rows(len(numeric) - 1)
    seen = 0
    for batch in file.iter_batches(batch_size=max(BLOCK_BYTES // 64, 1)):
        columns: dict[str, Any] = {}
        for k, name in enumerate(batch.schema.names):
            column = batch.column(k)
            if name in numeric:
                column = _parquet_number(source, name, column, seen)
            else:
                column = pc.cast(column, pa.string())
            columns[name] = column
        _block_rows(rows, columns, numeric, others)
        seen += batch.num_rows
    return rows.finish(source, bool(velocity_given), False, "row", time_tolerance)


def _parquet_number(source: str, name: str, column: Any, seen: int) -> Any:
    """A Parquet column as float64: numbers cast, text parsed like a CSV cell."""
    import pyarrow as pa
    import pyarrow.compute as pc

    if pa.types.is_integer(column.type) or pa.types.is_floating(column.type):
        return pc.cast(column, pa.float64())
    if pa.types.is_string(column.type) or pa.types.is_large_string(column.type):
        parsed = []
        for offset, cell in enumerate(column.to_pylist()):
            try:
                parsed.append(_number(cell or ""))
            except ValueError:
                raise ConfigError(
                    source, f"row {seen + offset + 1}, column {name!r}", f"not a number: {cell!r}"
                ) from None
        return pa.array([math.nan if v is None else v for v in parsed], type=pa.float64())
    raise ConfigError(
        source, f"column {name!r}", f"expected numbers; the file stores {column.type}"
    )
