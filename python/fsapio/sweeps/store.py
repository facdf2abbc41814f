"""A sweep's output directory: results streamed to disk as runs finish, and resumed.

Layout of ``DIR``::

    sweep.json        what the sweep is (normalised spec, its digest, the columns)
    sweep.toml        a copy of the sweep file, when there was one
    parts/part-*.parquet (or .csv)   the rows, one small file per flushed batch
    results.parquet (or .csv)        every row in run order, rewritten at each end
    failures.json     the runs that raised, from the last session (absent if none)
    summary/          summary.md, summary.csv, plots/*.png (``fsapio.sweeps.summary``)

Every file is written under a temporary name, flushed to disk and renamed
(``fsapio._atomic``): a kill leaves either a whole part or none, never a corrupt
one. A row is written once: a session skips the run ids already present in
``parts/``, within a session every run is collected once, and a part's name is a hash
of its run ids (rewriting a batch after an interrupt replaces it); readers also keep
only the first copy of a run id. The parts are the
record; ``results.*`` is a convenience copy. ``DIR/.lock`` (``filelock``, any OS) keeps two
sweeps from writing into one directory at the same time.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import json
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from fsapio._atomic import atomic_open, atomic_path
from fsapio._fsapio import FsapioError
from fsapio._uninterrupted import uninterrupted

FORMATS = ("parquet", "csv")
_META = "sweep.json"
_PARTS = "parts"


class SweepError(FsapioError):
    """A sweep that cannot start or continue: its output directory belongs to another
    sweep or is in use, the scheduler is unreachable, a dependency is missing. The
    command line prints it on one line and exits with status 2."""


def _require_pyarrow() -> Any:
    try:
        with uninterrupted():  # see fsapio._uninterrupted
            import pyarrow  # noqa: F401
            import pyarrow.parquet as pq
    except ImportError:
        raise SweepError(
            "Parquet results need pyarrow: pip install 'fsapio[dask]' (or use the csv format)"
        ) from None
    return pq


def _parse(kind: str, text: str) -> Any:
    if kind in ("int", "uint"):
        return int(text)
    if kind == "float":
        return float(text)
    if kind == "bool":
        return text == "True"
    return text


def _fresh(out: Path) -> bool:
    """An empty directory, or one a sweep created and was stopped in before it wrote
    ``sweep.json`` (a lock file and an empty ``parts``)."""
    if not out.is_dir():
        return False
    for entry in out.iterdir():
        if entry.name == ".lock":
            continue
        if entry.name == _PARTS and entry.is_dir() and not any(entry.iterdir()):
            continue
        return False
    return True


class ResultStore:
    """The output directory of one sweep, opened for writing (see the module docs)."""

    def __init__(self, out: Path, meta: dict[str, Any], fmt: str) -> None:
        self.out = out
        self.meta = meta
        self.format = fmt
        self.columns: list[tuple[str, str]] = [tuple(c) for c in meta["columns"]]
        self._lock: Any = None

    # ------------------------------------------------------------------ opening
    @classmethod
    def open(
        cls, out: str | os.PathLike[str], meta: dict[str, Any], fmt: str, source: Path | None
    ) -> ResultStore:
        """Creates ``out`` (or checks that it holds this same sweep) and locks it.
        ``meta`` is what ``sweep.json`` must hold; ``source`` the sweep file to copy."""
        if fmt not in FORMATS:
            raise SweepError(f"unknown results format {fmt!r} (known: {', '.join(FORMATS)})")
        if fmt == "parquet":
            _require_pyarrow()
        out = Path(out)
        existing = read_meta(out, missing_ok=True)
        if existing is None and out.exists() and not _fresh(out):
            raise SweepError(
                f"{out}: exists and is not a sweep's output directory (no {_META}); "
                "give another --out"
            )
        if existing is not None and existing["digest"] != meta["digest"]:
            raise SweepError(
                f"{out}: holds the results of a different sweep ({existing.get('source')}, "
                f"digest {existing['digest']}; this one is {meta['digest']}): give another "
                "--out, or delete the directory to start over"
            )
        store = cls(out, existing or meta, fmt)
        out.mkdir(parents=True, exist_ok=True)
        store._acquire_lock()
        (out / _PARTS).mkdir(exist_ok=True)
        if existing is None:
            with atomic_open(out / _META) as handle:
                json.dump(meta, handle, indent=2, sort_keys=True)
            if source is not None:
                with atomic_open(out / "sweep.toml", "wb") as handle:
                    handle.write(source.read_bytes())
        return store

    def _acquire_lock(self) -> None:
        """Takes ``DIR/.lock`` without waiting (``filelock.FileLock``: ``flock`` on
        POSIX, ``msvcrt.locking`` on Windows); a held lock is a [`SweepError`][fsapio.SweepError].
        """
        from filelock import FileLock, Timeout

        lock = FileLock(self.out / ".lock", timeout=0, thread_local=False, is_singleton=False)
        try:
            lock.acquire()
        except Timeout:
            raise SweepError(f"{self.out}: another sweep is writing into it right now") from None
        self._lock = lock

    def close(self) -> None:
        """Releases the directory's lock."""
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    # ----------------------------------------------------------------- reading
    def done_ids(self) -> set[str]:
        """The run ids already written."""
        return {row["run_id"] for row in read_parts(self.out, self.columns, ("run_id",))}

    # ----------------------------------------------------------------- writing
    def write_part(self, rows: Sequence[Mapping[str, Any]]) -> Path | None:
        """Writes ``rows`` as one part file (atomically) and returns its path. The name
        is a hash of the rows' run ids, so writing the same rows twice (a flush retried
        after an interrupt) replaces the part instead of duplicating its rows."""
        if not rows:
            return None
        digest = hashlib.sha256("\n".join(r["run_id"] for r in rows).encode()).hexdigest()
        path = self.out / _PARTS / f"part-{digest[:20]}.{self.format}"
        write_rows(path, rows, self.columns, self.format)
        return path


def write_rows(
    path: Path, rows: Sequence[Mapping[str, Any]], columns: Sequence[tuple[str, str]], fmt: str
) -> None:
    """Writes ``rows`` (dicts with every column) to ``path`` as Parquet or CSV, under a
    temporary name, synced to disk, then renamed."""
    if fmt == "parquet":
        pq = _require_pyarrow()
        import pyarrow as pa

        types = {
            "str": pa.string(),
            "int": pa.int64(),
            "uint": pa.uint64(),
            "float": pa.float64(),
            "bool": pa.bool_(),
        }
        schema = pa.schema([(name, types[kind]) for name, kind in columns])
        table = pa.table({name: [row[name] for row in rows] for name, _ in columns}, schema=schema)
        with atomic_path(path) as tmp:
            pq.write_table(table, tmp)
            with open(tmp, "rb+") as handle:
                os.fsync(handle.fileno())
        return
    with atomic_open(path) as handle:
        writer = csv.writer(handle)
        writer.writerow([name for name, _ in columns])
        for row in rows:
            writer.writerow(
                [repr(row[name]) if kind == "float" else row[name] for name, kind in columns]
            )


def read_meta(out: str | os.PathLike[str], missing_ok: bool = False) -> dict[str, Any] | None:
    """The content of ``DIR/sweep.json``."""
    path = Path(out) / _META
    if not path.is_file():
        if missing_ok:
            return None
        raise SweepError(f"{out}: not a sweep's output directory (no {_META})")
    return json.loads(path.read_text(encoding="utf-8"))


def _part_files(out: Path) -> list[Path]:
    parts = out / _PARTS
    if not parts.is_dir():
        return []
    return sorted(
        p
        for p in parts.iterdir()
        if p.name.startswith("part-") and p.suffix in (".parquet", ".csv")
    )


def read_parts(
    out: str | os.PathLike[str],
    columns: Sequence[tuple[str, str]],
    only: Iterable[str] | None = None,
) -> list[dict[str, Any]]:
    """Every row of ``DIR/parts`` (Parquet and CSV parts alike), first copy of a run id
    only, restricted to the ``only`` columns when given."""
    wanted = list(only) if only is not None else [name for name, _ in columns]
    kinds = dict(columns)
    rows: list[dict[str, Any]] = []
    seen: set[str] = set()
    for path in _part_files(Path(out)):
        if path.suffix == ".parquet":
            pq = _require_pyarrow()
            part = pq.read_table(path, columns=wanted).to_pylist()
        else:
            with open(path, newline="", encoding="utf-8") as handle:
                part = [
                    {name: _parse(kinds[name], record[name]) for name in wanted}
                    for record in csv.DictReader(handle)
                ]
        for row in part:
            if row["run_id"] not in seen:
                seen.add(row["run_id"])
                rows.append(row)
    return rows


def load_results(out: str | os.PathLike[str]) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """``(meta, rows)`` of a sweep's output directory: ``sweep.json`` and every row
    written so far, in run order."""
    meta = read_meta(out)
    assert meta is not None
    columns = [tuple(c) for c in meta["columns"]]
    controllers = {c: k for k, c in enumerate(meta["spec"]["controllers"])}
    seeds = {s: k for k, s in enumerate(meta["spec"]["seeds"])}
    rows = read_parts(out, columns)
    rows.sort(key=lambda r: (r["point"], controllers[r["controller"]], seeds[r["seed"]]))
    return meta, rows


def write_failures(out: Path, failures: Sequence[Mapping[str, Any]]) -> None:
    """``DIR/failures.json`` with this session's failed runs, or no file if none."""
    path = out / "failures.json"
    if not failures:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()
        return
    with atomic_open(path) as handle:
        json.dump(list(failures), handle, indent=2)
