"""The exact flight-log reader: line by line with ``csv``, streamed. It decides every
cell Python's ``float`` accepts and words every error (line and column); the block
reader (``fsapio.flight_log.arrow``) falls back to it."""

from __future__ import annotations

import csv
import os

import numpy as np

from fsapio._fsapio import ConfigError
from fsapio.flight_log.clocks import checked_tolerance
from fsapio.flight_log.log import (
    FlightLog,
    Rows,
    check_header,
    open_text,
    parse_cell,
    warn_unmatched,
)


def read_flight_log_python(
    path: str | os.PathLike[str], time_tolerance: float | None = None
) -> FlightLog:
    """Reads a log line by line with ``csv`` (see the module docs): the exact reference for
    every cell Python's ``float`` accepts, and the source of every error message (line and
    column).

    Slower than [`read_flight_log`][fsapio.flight_log.read_flight_log], same result (and the
    same ``time_tolerance`` and ``UnmatchedRowsWarning``).

    Parameters
    ----------
    path
        The CSV file.
    time_tolerance
        As for [`read_flight_log`][fsapio.flight_log.read_flight_log].

    Returns
    -------
    FlightLog
        The log.

    Raises
    ------
    ConfigError
        A problem in the file, naming its line and column.
    """
    log = read_lines(path, checked_tolerance(time_tolerance))
    warn_unmatched(log)
    return log


def read_lines(path: str | os.PathLike[str], time_tolerance: float | None) -> FlightLog:
    """The log read line by line (the work of
    [`read_flight_log_python`][fsapio.flight_log.read_flight_log_python]), with ``time_tolerance``
    already checked and no warning issued."""
    source = str(path)
    handle = open_text(path, source)
    with handle:
        try:
            reader = csv.reader(handle)
            header_row = next(reader, None)
            if header_row is None:
                raise ConfigError(
                    source, None, "empty file; expected a header line naming the columns"
                )
            header = [name.strip() for name in header_row]
            velocity_given = check_header(source, header)
            numeric = ["t", "x", "y", "z", *velocity_given]
            columns = [header.index(name) for name in numeric]
            id_column = header.index("id")
            rows = Rows(len(numeric) - 1)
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
                        values.append(parse_cell(row[column]))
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
