"""Flight logs: ``fsapio score`` against a bare pyarrow read + write, and the readers.

Writes a synthetic log of ``--drones`` × ``--steps`` rows (default 1 000 × 1 000 =
1 M rows, ~33 MB: t,id,x,y,z in mm-rounded metres, velocities derived by the
readers; ``--velocities`` adds vx,vy,vz at full precision as ``fsapio run`` writes
them, ~125 MB; rows shuffled within each timestamp; the drones fly in a cube of side
``--side`` m, 1 000 by default, where a drone has ~110 others within the perception
radius of 300 m, and 10 000 gives ~0.1) once into ``--dir``.

**score**: ``fsapio score LOG --no-figures --quiet`` (in-process, ``fsapio.cli.main``)
against the least the same I/O can cost: ``pyarrow.csv.read_csv`` of the log, then
``pyarrow.csv.write_csv`` of a table shaped like ``scores.csv`` (t, id, score, zone
and the 8 indicators, one row per logged row; the numbers random). Each in a fresh
subprocess, the two interleaved ``--repeats`` times (so a change of the machine's load
hits both); reported: best wall time, its CPU time (user + system of every thread,
``time.process_time``), and the peak resident memory of the work (``VmHWM`` after
resetting it minus ``VmRSS`` before: the interpreter, NumPy and pyarrow imported
beforehand in both are not counted; Linux), with the ratios score / bare. The row
"of which evaluate" is the time inside :func:`fsapio.evaluate` (the native
indicators: the part that grows with the neighbours a drone has, which the bare
read + write does not do).

**readers**: each reader in a fresh subprocess per repeat: the old reader
(``csv.reader`` into a list, a dict of rows: kept below verbatim as it was before the
block reader), the exact streamed line reader
(``fsapio.flight_log.read_flight_log_python``, the fallback) and the block reader
(``fsapio.flight_log.read_flight_log``); best-of wall time and peak memory as above;
the readers' arrays are checked equal (a digest).

Run: .venv/bin/python benchmarks/bench_flight_log.py [--drones 1000 --steps 1000]
     [--side 1000] [--repeats 3] [--only score readers]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import numpy as np

from fsapio import ConfigError
from fsapio.flight_log import (
    KNOWN_COLUMNS,
    REQUIRED_COLUMNS,
    VELOCITY_COLUMNS,
    FlightLog,
    derive_velocities,
)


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


def old_read_flight_log(path: str | os.PathLike[str]) -> FlightLog:
    """The reader of fsapio 0.x before the block reader, verbatim: csv.reader, a dict of rows."""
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


_WORKER = textwrap.dedent(
    """
    import json, sys, time
    import numpy as np
    import pyarrow, pyarrow.csv, pyarrow.compute  # imported before the baseline
    sys.path.insert(0, sys.argv[3])
    import bench_flight_log
    from fsapio import flight_log

    def rss(field):
        for line in open("/proc/self/status"):
            if line.startswith(field):
                return int(line.split()[1]) * 1024
        raise RuntimeError(field)

    reader = {
        "old": bench_flight_log.old_read_flight_log,
        "line": flight_log.read_flight_log_python,
        "block": flight_log.read_flight_log,
    }[sys.argv[2]]
    # Reset the high-water mark so the peak is this read's (Linux >= 4.0).
    open("/proc/self/clear_refs", "w").write("5")
    before = rss("VmRSS:")
    start = time.perf_counter()
    log = reader(sys.argv[1])
    seconds = time.perf_counter() - start
    peak = rss("VmHWM:")
    digest = [float(np.nansum(log.positions)), float(np.nansum(log.velocities)),
              int(log.present.sum()), len(log.ids), len(log.times)]
    print(json.dumps({"seconds": seconds, "peak": peak - before, "digest": digest}))
    """
)


_SCORE_WORKER = textwrap.dedent(
    """
    import json, sys, time
    import numpy as np
    import pyarrow as pa, pyarrow.csv, pyarrow.compute  # imported before the baseline
    import fsapio, fsapio.cli, fsapio.cli.score, fsapio.flight_log

    def rss(field):
        for line in open("/proc/self/status"):
            if line.startswith(field):
                return int(line.split()[1]) * 1024
        raise RuntimeError(field)

    log, out, which = sys.argv[1], sys.argv[2], sys.argv[3]
    inside = [0.0]
    if which == "score":
        evaluate = fsapio.cli.score.evaluate

        def timed(*args, **kwargs):
            start = time.perf_counter()
            try:
                return evaluate(*args, **kwargs)
            finally:
                inside[0] += time.perf_counter() - start

        fsapio.cli.score.evaluate = timed
    open("/proc/self/clear_refs", "w").write("5")
    before = rss("VmRSS:")
    start, cpu = time.perf_counter(), time.process_time()
    if which == "score":
        status = fsapio.cli.main(["score", log, "--out", out, "--no-figures", "--quiet"])
        assert status == 0, status
    else:
        table = pyarrow.csv.read_csv(log)
        n = table.num_rows
        rng = np.random.default_rng(0)
        zone = pa.DictionaryArray.from_arrays(
            pa.array(rng.integers(0, 3, n, dtype=np.int8)),
            pa.array(["safe", "alert", "high-risk"]),
        )
        columns = {"t": table["t"], "id": table["id"], "score": rng.random(n), "zone": zone}
        columns.update({f"indicator{k}": rng.random(n) for k in range(8)})
        pyarrow.csv.write_csv(pa.table(columns), out + ".csv")
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu
    peak = rss("VmHWM:")
    print(json.dumps({"seconds": seconds, "cpu": cpu, "peak": peak - before,
                      "evaluate": inside[0]}))
    """
)


def measure_score(path: Path, which: str, out: Path) -> dict[str, float]:
    """One ``score`` or ``bare`` measurement in a fresh process (its output removed)."""
    shutil.rmtree(out, ignore_errors=True)
    done = subprocess.run(
        [sys.executable, "-c", _SCORE_WORKER, str(path), str(out), which],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise SystemExit(f"{which} failed:\n{done.stderr}")
    shutil.rmtree(out, ignore_errors=True)
    Path(str(out) + ".csv").unlink(missing_ok=True)
    return json.loads(done.stdout)


def score_table(path: Path, repeats: int, directory: Path) -> None:
    """``fsapio score`` against the bare pyarrow read + write, interleaved."""
    runs: dict[str, list[dict[str, float]]] = {"bare": [], "score": []}
    for _ in range(repeats):
        for which in ("bare", "score"):
            runs[which].append(measure_score(path, which, directory / f"out-{which}"))
    best = {which: min(r, key=lambda m: m["seconds"]) for which, r in runs.items()}
    peak = {which: max(m["peak"] for m in r) for which, r in runs.items()}
    bare, score = best["bare"], best["score"]
    print(
        f"\n## fsapio score vs a bare pyarrow read + write (interleaved, best of {repeats}; "
        f"load {' '.join(f'{x:.2f}' for x in os.getloadavg())})\n"
    )
    print("| | wall (s) | CPU (s) | peak memory (MB) | wall ratio | CPU ratio | memory ratio |")
    print("|---|---|---|---|---|---|---|")
    print(
        f"| pyarrow read_csv + write_csv | {bare['seconds']:.2f} | {bare['cpu']:.2f} | "
        f"{peak['bare'] / 1e6:.0f} | 1 | 1 | 1 |"
    )
    print(
        f"| fsapio score --no-figures | {score['seconds']:.2f} | {score['cpu']:.2f} | "
        f"{peak['score'] / 1e6:.0f} | {score['seconds'] / bare['seconds']:.2f}x | "
        f"{score['cpu'] / bare['cpu']:.2f}x | {peak['score'] / peak['bare']:.2f}x |"
    )
    rest = score["seconds"] - score["evaluate"]
    print(
        f"| of which evaluate (native indicators) | {score['evaluate']:.2f} | | | "
        f"{score['evaluate'] / bare['seconds']:.2f}x | | |"
    )
    print(f"| of which the rest (read, frame, write) | {rest:.2f} | | | "
          f"{rest / bare['seconds']:.2f}x | | |")  # fmt: skip


def write_log(
    path: Path, drones: int, steps: int, velocities: bool, seed: int = 0, side: float = 1000.0
) -> None:
    """The synthetic log: straight lines with noise, rows shuffled per timestamp."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(-side / 2, side / 2, (drones, 3))
    velocity = rng.uniform(-5.0, 5.0, (drones, 3))
    with open(path, "w", newline="") as handle:
        handle.write("t,id,x,y,z" + (",vx,vy,vz\n" if velocities else "\n"))
        for k in range(steps):
            t = 0.1 * k
            p = start + velocity * t + rng.normal(0.0, 0.01, (drones, 3))
            order = rng.permutation(drones)
            columns = [np.full(drones, t), order, p[order]]
            fmt = ["%.10g", "%d"] + ["%.3f"] * 3
            if velocities:
                columns.append(velocity[order])
                fmt = ["%.10g", "%d"] + ["%.17g"] * 6
            np.savetxt(handle, np.column_stack(columns), fmt=fmt, delimiter=",")


def measure(path: Path, reader: str) -> dict[str, float]:
    done = subprocess.run(
        [sys.executable, "-c", _WORKER, str(path), reader, str(Path(__file__).parent)],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drones", type=int, default=1000)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--velocities", action="store_true", help="write vx,vy,vz too")
    parser.add_argument("--side", type=float, default=1000.0, help="the cube flown in, m")
    parser.add_argument("--readers", nargs="+", default=["old", "line", "block"])
    parser.add_argument("--only", nargs="+", choices=["score", "readers"])
    parser.add_argument("--dir", type=Path, default=None, help="where the log is written")
    args = parser.parse_args()
    directory = args.dir or Path(tempfile.mkdtemp(prefix="fsapio-bench-"))
    directory.mkdir(parents=True, exist_ok=True)
    kind = "v" if args.velocities else "p"
    path = directory / f"log-{args.drones}x{args.steps}{kind}-{args.side:g}m.csv"
    if not path.exists():
        write_log(path, args.drones, args.steps, args.velocities, side=args.side)
    size = path.stat().st_size
    rows = args.drones * args.steps
    print(
        f"# Flight log: {rows:,} rows, {size / 1e6:.1f} MB, {args.drones} drones in a "
        f"{args.side:g} m cube ({platform.machine()}, {os.cpu_count()} CPUs, "
        f"python {platform.python_version()})"
    )
    if not args.only or "score" in args.only:
        score_table(path, args.repeats, directory)
    if args.only and "readers" not in args.only:
        return
    print(f"\n## The readers (best of {args.repeats})\n")
    results = {}
    for reader in args.readers:
        runs = [measure(path, reader) for _ in range(args.repeats)]
        best = min(runs, key=lambda r: r["seconds"])
        results[reader] = {
            "seconds": best["seconds"],
            "peak": max(r["peak"] for r in runs),
            "digest": best["digest"],
        }
    digests = {json.dumps(r["digest"]) for r in results.values()}
    if len(digests) != 1:
        raise SystemExit(f"the readers disagree: {results}")
    base = results.get("old")
    print("| reader | time (s) | peak memory (MB) | speed-up | memory ratio |")
    print("|---|---|---|---|---|")
    for reader, r in results.items():
        ratio = f"{base['seconds'] / r['seconds']:.1f}x" if base else "-"
        memory = f"{r['peak'] / base['peak']:.2f}" if base else "-"
        print(f"| {reader} | {r['seconds']:.2f} | {r['peak'] / 1e6:.0f} | {ratio} | {memory} |")


if __name__ == "__main__":
    main()
