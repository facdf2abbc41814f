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
  time (``numpy.gradient``: second-order central differences between samples,
  first-order one-sided differences at the first and last sample of each run of
  consecutive timestamps where the drone is present; 0 for a lone sample);
* ``score``, ``zone`` — accepted (``run`` writes them) and ignored.

Any other column, a missing required one, or a row with the wrong number of cells is
a [`ConfigError`][fsapio.ConfigError]. Faults handled, and how:

* rows out of time order are sorted (stable, by ``t``);
* clocks that disagree slightly: rows are matched into *frames* (the instants at which
  the drones are scored together) within ``time_tolerance`` seconds — see
  [`match_timestamps`][fsapio.flight_log.match_timestamps]. The default is ``TOLERANCE_FRACTION`` (a
  quarter) of the log's own sampling interval; ``time_tolerance=0`` asks for exact equality. A row
  that shares its frame with no other drone (its drone's clock is off by more than the tolerance, or
  the others are absent) is scored as if that drone flew alone — degree 0, no neighbours — so the
  readers count such rows and warn
  ([`UnmatchedRowsWarning`][fsapio.flight_log.UnmatchedRowsWarning]; ``fsapio score`` prints the
  count);
* a drone absent at some frames (it disappeared and reappeared, or rows are missing)
  is scored only where present: the indicators of a frame are computed among the
  drones present at it;
* a duplicate ``(t, id)`` row identical to an earlier one is dropped (counted); one
  that differs is a ConfigError (which to trust cannot be decided);
* a row with an empty, NaN or infinite number, or an empty ``id``, is skipped
  (counted, and ``fsapio score`` prints the count on standard error); a cell that is
  not a number at all is a ConfigError naming the line and column; blank lines are
  ignored.

The file is read in blocks of ``BLOCK_BYTES`` (``pyarrow.csv.open_csv``, Parquet
row batches) and each block is reduced to NumPy arrays at once, so the memory held is
the result plus one block, not the text. Cells that Arrow's number parser rejects but
Python's ``float`` accepts (``1_000``, non-ASCII digits), and every error, go to an
exact line-by-line reader ([`read_flight_log_python`][fsapio.flight_log.read_flight_log_python],
also streamed), which decides the result or the message: the two readers give the same arrays and
the same errors.

The package's modules, by concept: ``log`` (the layout, and the
[`FlightLog`][fsapio.flight_log.FlightLog] assembled from rows), ``clocks`` (the sampling interval,
frames, derived velocities), ``text`` (the exact reader) and ``arrow`` (the block reader).
"""

from __future__ import annotations

from fsapio.flight_log.arrow import BLOCK_BYTES, read_flight_log
from fsapio.flight_log.clocks import (
    TOLERANCE_FRACTION,
    derive_velocities,
    match_timestamps,
    sampling_interval,
)
from fsapio.flight_log.log import (
    IGNORED_COLUMNS,
    KNOWN_COLUMNS,
    REQUIRED_COLUMNS,
    VELOCITY_COLUMNS,
    FlightLog,
    UnmatchedRowsWarning,
    unmatched_message,
    warn_unmatched,
)
from fsapio.flight_log.text import read_flight_log_python

__all__ = [
    "BLOCK_BYTES",
    "IGNORED_COLUMNS",
    "KNOWN_COLUMNS",
    "REQUIRED_COLUMNS",
    "TOLERANCE_FRACTION",
    "VELOCITY_COLUMNS",
    "FlightLog",
    "UnmatchedRowsWarning",
    "derive_velocities",
    "match_timestamps",
    "read_flight_log",
    "read_flight_log_python",
    "sampling_interval",
    "unmatched_message",
    "warn_unmatched",
]
