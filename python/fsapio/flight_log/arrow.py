"""The block flight-log reader: CSV through ``pyarrow.csv.open_csv`` and Parquet row
batches, each block reduced to NumPy arrays at once (memory: the result plus one
block). What Arrow cannot settle goes to the exact reader (``fsapio.flight_log.text``)."""

from __future__ import annotations

import csv
import math
import os
from typing import Any

import numpy as np

from fsapio._fsapio import ConfigError
from fsapio._uninterrupted import uninterrupted
from fsapio.flight_log.clocks import checked_tolerance
from fsapio.flight_log.log import (
    FlightLog,
    Rows,
    check_header,
    open_text,
    parse_cell,
    warn_unmatched,
)
from fsapio.flight_log.text import read_lines

BLOCK_BYTES = 1 << 23
"""Bytes of CSV text parsed per block (rows per Parquet batch: this divided by 64)."""


class _Fallback(Exception):
    """The fast reader met something only the exact reader can settle."""


def _is_parquet(path: str | os.PathLike[str]) -> bool:
    try:
        with open(path, "rb") as handle:
            return handle.read(4) == b"PAR1"
    except OSError:
        return False


def read_flight_log(path: str | os.PathLike[str], time_tolerance: float | None = None) -> FlightLog:
    """Reads a CSV or Parquet log in blocks (see the module docs for the layout, the faults
    handled and the memory held).

    Parameters
    ----------
    path
        The ``.csv`` or ``.parquet`` file.
    time_tolerance
        s: rows whose timestamps lie this close are one frame
        ([`match_timestamps`][fsapio.flight_log.match_timestamps]); None (default): a quarter
        of the log's sampling interval; 0: exact equality.

    Returns
    -------
    FlightLog
        The log.

    Raises
    ------
    ConfigError
        A problem in the file (a missing column, a bad cell, inconsistent rows), naming the
        file, the row and the column.

    Warns
    -----
    UnmatchedRowsWarning
        Rows that share their frame with no other drone (counted in ``unmatched_rows``).
    """
    try:
        log = _read(path, checked_tolerance(time_tolerance))
    finally:
        _release_arrow_memory()
    warn_unmatched(log)
    return log


def _release_arrow_memory() -> None:
    """Returns the memory Arrow's pool kept from the blocks to the system (its
    allocator holds freed pages for reuse: some 90 MB after a 1 M-row log), so that
    what comes after the read can have it."""
    import sys

    if "pyarrow" in sys.modules:
        sys.modules["pyarrow"].default_memory_pool().release_unused()


def _read(path: str | os.PathLike[str], time_tolerance: float | None) -> FlightLog:
    source = str(path)
    if _is_parquet(path):
        return _read_parquet(path, source, time_tolerance)
    handle = open_text(path, source)
    with handle:
        try:
            header_row = next(csv.reader(handle), None)
        except (csv.Error, UnicodeDecodeError) as error:
            raise ConfigError(source, None, f"not a readable CSV file ({error})") from None
    if header_row is None:
        raise ConfigError(source, None, "empty file; expected a header line naming the columns")
    header = [name.strip() for name in header_row]
    velocity_given = check_header(source, header)
    try:
        return _read_csv_arrow(path, source, header, velocity_given, time_tolerance)
    except _Fallback:
        return read_lines(path, time_tolerance)


def _block_rows(
    rows: Rows,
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
    rows = Rows(len(numeric) - 1)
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
    velocity_given = check_header(source, header)
    numeric = ["t", "x", "y", "z", *velocity_given]
    others = [name for name in header if name not in numeric and name != "id"]
    rows = Rows(len(numeric) - 1)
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
                parsed.append(parse_cell(cell or ""))
            except ValueError:
                raise ConfigError(
                    source, f"row {seen + offset + 1}, column {name!r}", f"not a number: {cell!r}"
                ) from None
        return pa.array([math.nan if v is None else v for v in parsed], type=pa.float64())
    raise ConfigError(
        source, f"column {name!r}", f"expected numbers; the file stores {column.type}"
    )
