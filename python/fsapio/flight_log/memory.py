"""The memory a flight log needs, checked before it is spent: the bytes this process can
still allocate, the rows a file holds (estimated from its first bytes, or a Parquet
file's own count), and the refusal that names the file, the need and the limit.

Scoring holds the whole log at once (the run-level metrics of docs/method.md §6 are
computed over every timestamp in one pass), so its memory grows with the rows; the
limits here turn an out-of-memory death minutes into a run into a message in the first
second: ``LOG: about R rows … need about X GB; Y GB are available``.
"""

from __future__ import annotations

import os
import resource
from pathlib import Path

from fsapio._fsapio import ConfigError

#: Bytes per drone-step held by the grids of a read log at their peak: positions and
#: velocities (T, N, 3) float64, presence (T, N), and the temporaries of the velocity
#: derivation and of the row-to-grid assembly.
GRID_BYTES_PER_CELL = 112

#: Bytes of the text sampled to estimate a CSV file's rows.
SAMPLE_BYTES = 1 << 20


def available_memory() -> int | None:
    """Bytes this process can still allocate: the least of the system's available
    memory (``MemAvailable`` of ``/proc/meminfo``), the address-space limit
    (``RLIMIT_AS``) less the address space in use (``VmSize``), and the cgroup's
    ``memory.max`` less its ``memory.current``; None where none is known (not Linux)."""
    known: list[int] = []
    meminfo = _fields("/proc/meminfo")
    if "MemAvailable" in meminfo:
        known.append(meminfo["MemAvailable"])
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        status = _fields("/proc/self/status")
        known.append(max(soft - status.get("VmSize", 0), 0))
    cgroup = Path("/sys/fs/cgroup")
    try:
        limit = (cgroup / "memory.max").read_text().strip()
        if limit != "max":
            current = int((cgroup / "memory.current").read_text())
            known.append(max(int(limit) - current, 0))
    except (OSError, ValueError):
        pass
    return min(known) if known else None


def _fields(path: str) -> dict[str, int]:
    """``Name: value kB`` lines of a /proc file, in bytes (empty when unreadable)."""
    fields: dict[str, int] = {}
    try:
        with open(path) as handle:
            for line in handle:
                name, _, rest = line.partition(":")
                parts = rest.split()
                if len(parts) == 2 and parts[1] == "kB" and parts[0].isdigit():
                    fields[name] = int(parts[0]) * 1024
    except OSError:
        pass
    return fields


def estimated_rows(path: str | os.PathLike[str]) -> int:
    """The rows of a log: a Parquet file's own count, else the file's size divided by
    the mean length of the lines in its first ``SAMPLE_BYTES`` (at least 1)."""
    with open(path, "rb") as handle:
        sample = handle.read(SAMPLE_BYTES)
        if sample[:4] == b"PAR1":
            import pyarrow.parquet as pq

            try:
                return int(pq.ParquetFile(path).metadata.num_rows)
            except Exception:  # an unreadable file: the reader names the problem
                return 0
    size = os.stat(path).st_size
    lines = sample.count(b"\n")
    if size <= len(sample) or lines == 0:
        return max(lines, 1)
    return max(round(size * lines / len(sample)), 1)


def format_bytes(count: float) -> str:
    """``1.2 GB``, ``340 MB``, ``12 kB`` (decimal units)."""
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if count >= size:
            return f"{count / size:.3g} {unit}"
    return f"{int(count)} B"


def require_memory(source: str, needed: int, what: str, budget: int | None, advice: str) -> None:
    """Refuses ([`ConfigError`][fsapio.ConfigError] naming ``source``) when ``needed`` bytes
    exceed ``budget`` (None: ``available_memory``; unknown: no check)."""
    if budget is None:
        budget = available_memory()
    if budget is not None and needed > budget:
        raise ConfigError(
            source,
            None,
            f"{what} need about {format_bytes(needed)}; {format_bytes(budget)} "
            f"{'are available' if budget else 'is available'} ({advice})",
        )
