"""Recorded trajectories read from CSV: the input of ``fsapio score``.

The layout is the one ``fsapio run`` writes (``trajectory.csv``): a header line naming
the columns, then one row per drone per timestamp. Columns, in any order:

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
* the log must be synchronous: the drones present at a timestamp share its exact
  ``t`` value. A drone absent at some timestamps (it disappeared and reappeared, or
  rows are missing) is scored only where present: the indicators of a timestamp are
  computed among the drones present at it;
* a duplicate ``(t, id)`` row identical to an earlier one is dropped (counted); one
  that differs is a ConfigError (which to trust cannot be decided);
* a row with an empty, NaN or infinite number, or an empty ``id``, is skipped
  (counted, and ``fsapio score`` prints the count on standard error); a cell that is
  not a number at all is a ConfigError naming the line and column; blank lines are
  ignored.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fsapio._fsapio import ConfigError

REQUIRED_COLUMNS: tuple[str, ...] = ("t", "id", "x", "y", "z")
VELOCITY_COLUMNS: tuple[str, ...] = ("vx", "vy", "vz")
IGNORED_COLUMNS: tuple[str, ...] = ("score", "zone")
KNOWN_COLUMNS: tuple[str, ...] = REQUIRED_COLUMNS + VELOCITY_COLUMNS + IGNORED_COLUMNS


@dataclass(frozen=True)
class FlightLog:
    """A synchronous log of N drones at T timestamps.

    ``times`` (T,) strictly increasing, s; ``ids`` the N drone ids; ``positions`` and
    ``velocities`` (T, N, 3), NaN where a drone is absent; ``present`` (T, N) bool;
    ``derived_velocities`` whether velocities came from finite differences;
    ``skipped_rows`` rows dropped for an empty or non-finite number; ``duplicate_rows``
    identical repeated rows dropped; ``source`` the file name.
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
    for i in range(positions.shape[1]):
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


def read_flight_log(path: str | os.PathLike[str]) -> FlightLog:
    """Reads a log (see the module docs for the layout and the faults handled)."""
    source = str(path)
    try:
        handle = open(path, newline="", encoding="utf-8")
    except OSError as error:
        raise ConfigError(source, None, error.strerror or str(error)) from None
    with handle:
        try:
            rows = list(csv.reader(handle))
        except (csv.Error, UnicodeDecodeError) as error:
            raise ConfigError(source, None, f"not a readable CSV file ({error})") from None
    if not rows:
        raise ConfigError(source, None, "empty file; expected a header line naming the columns")
    header = [name.strip() for name in rows[0]]
    for name in header:
        if name not in KNOWN_COLUMNS:
            raise ConfigError(
                source,
                f"column {name!r}",
                f"unknown column; expected {', '.join(KNOWN_COLUMNS)}",
            )
    if len(set(header)) != len(header):
        twice = next(name for name in header if header.count(name) > 1)
        raise ConfigError(source, f"column {twice!r}", "appears twice in the header")
    missing = [name for name in REQUIRED_COLUMNS if name not in header]
    if missing:
        raise ConfigError(
            source,
            f"column {missing[0]!r}",
            f"missing; the header must name {', '.join(REQUIRED_COLUMNS)}",
        )
    velocity_given = [name for name in VELOCITY_COLUMNS if name in header]
    if velocity_given and len(velocity_given) != 3:
        absent = next(name for name in VELOCITY_COLUMNS if name not in header)
        raise ConfigError(source, f"column {absent!r}", "missing; give vx, vy, vz or none of them")
    numeric = ["t", "x", "y", "z", *velocity_given]
    where = {name: header.index(name) for name in header}
    records: dict[tuple[float, str], tuple[int, tuple[float, ...]]] = {}
    skipped = duplicates = 0
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise ConfigError(
                source, f"line {line}", f"has {len(row)} cells; the header names {len(header)}"
            )
        values = []
        for name in numeric:
            try:
                values.append(_number(row[where[name]]))
            except ValueError:
                raise ConfigError(
                    source, f"line {line}, column {name!r}", f"not a number: {row[where[name]]!r}"
                ) from None
        drone = row[where["id"]].strip()
        if any(v is None for v in values) or not drone:
            skipped += 1
            continue
        key = (values[0], drone)
        data = tuple(values[1:])
        if key in records:
            first_line, first = records[key]
            if first != data:
                raise ConfigError(
                    source,
                    f"line {line}",
                    f"duplicate row for t = {key[0]!r}, id = {drone!r} that differs from "
                    f"line {first_line}",
                )
            duplicates += 1
            continue
        records[key] = (line, data)
    if not records:
        raise ConfigError(source, None, "no usable rows (every row is empty or has NaN cells)")
    times = np.array(sorted({t for t, _ in records}), dtype=float)
    ids = _id_order({drone for _, drone in records})
    time_index = {t: k for k, t in enumerate(times.tolist())}
    drone_index = {drone: i for i, drone in enumerate(ids)}
    shape = (len(times), len(ids), 3)
    positions = np.full(shape, np.nan)
    velocities = np.full(shape, np.nan)
    present = np.zeros(shape[:2], dtype=bool)
    for (t, drone), (_, data) in records.items():
        k, i = time_index[t], drone_index[drone]
        positions[k, i] = data[:3]
        if velocity_given:
            velocities[k, i] = data[3:6]
        present[k, i] = True
    if not velocity_given:
        velocities = derive_velocities(times, positions, present)
    return FlightLog(
        times=times,
        ids=tuple(ids),
        positions=positions,
        velocities=velocities,
        present=present,
        derived_velocities=not velocity_given,
        skipped_rows=skipped,
        duplicate_rows=duplicates,
        source=source,
    )
