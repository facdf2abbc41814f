"""Runs every benchmark once and writes ``benchmarks/RESULTS.md`` (``make bench``).

Each benchmark runs in its own process, its output streamed to the terminal and kept;
RESULTS.md gets the machine, the load before and after, and per benchmark its command,
its wall time and its output (the Rust criterion benches reduced to their ``time:``
lines). Benchmarks compare side by side within one run and print ratios: on a shared
machine absolute times are noise, the ratios within a row are the result.

Run: .venv/bin/python benchmarks/results.py [--out benchmarks/RESULTS.md] [--cargo cargo]
     [--only NAME ...]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import fsapio
from fsapio._atomic import atomic_open

HERE = Path(__file__).resolve().parent
CRITERION_BENCHES = ["--bench", "safety", "--bench", "simulator", "--bench", "pio"]
CRITERION_ARGS = ["--", "--warm-up-time", "1", "--measurement-time", "3"]


def benchmarks(cargo: str, swarm_table: Path) -> list[tuple[str, str, list[str]]]:
    """(name, title, command) of every benchmark, in the order they run."""
    py = [sys.executable]

    def example(name: str, *args: str) -> list[str]:
        """The command that runs the core's example ``name`` (release build) with ``args``."""
        run = [cargo, "run", "--release", "--locked", "-q", "-p", "fsapio-core"]
        return [*run, "--example", name, *(["--", *args] if args else [])]

    return [
        (
            "criterion",
            "Rust kernels (criterion: indicators and score, one simulator step, one PIO call)",
            [cargo, "bench", "-p", "fsapio-core", "--locked", *CRITERION_BENCHES, *CRITERION_ARGS],
        ),
        (
            "safety",
            "Indicators + PCA score of a snapshot: fsapio vs the NumPy reference",
            [*py, str(HERE / "bench_safety.py")],
        ),
        (
            "simulator",
            "Simulator throughput: the paper run per controller, antipodal swarms",
            [*py, str(HERE / "bench_simulator.py")],
        ),
        (
            "pipeline",
            "The whole fsa-apf run: fsapio vs a vectorised NumPy pipeline",
            [*py, str(HERE / "bench_pipeline.py")],
        ),
        (
            "pio",
            "One PIO refinement: fsapio vs a vectorised NumPy PIO",
            [*py, str(HERE / "bench_pio.py")],
        ),
        (
            "swarm",
            "Big swarms: fsapio vs ORCA (pyrvo), scaling, threads, memory",
            [*py, str(HERE / "bench_swarm.py"), "--out", str(swarm_table)],
        ),
        (
            "world-step",
            "A 10 000-drone step with every effect of docs/method.md §7 on vs the ideal step "
            "(cbf, interleaved, CPU-time ratio)",
            example("world_step"),
        ),
        (
            "roofline",
            "The fsa-apf agent-step against its roofline (operations and bytes from the "
            "method's formulas, this core's rates measured in the same run; 10 000 drones, "
            "1 thread, CPU time)",
            example("swarm_step", "roofline"),
        ),
        (
            "compare",
            "A 40-run compare of the paper scenario: 1 vs 2 threads",
            [*py, str(HERE / "bench_compare.py")],
        ),
        (
            "flight-log",
            "fsapio score of a 1 M-row log (1 000 drones, ~110 neighbours each) vs a bare "
            "pyarrow read + write; the readers",
            [*py, str(HERE / "bench_flight_log.py")],
        ),
        (
            "flight-log-sparse",
            "fsapio score of a 1 M-row log (1 000 drones, ~0.1 neighbours each) vs a bare "
            "pyarrow read + write",
            [*py, str(HERE / "bench_flight_log.py"), "--side", "10000", "--only", "score"],
        ),
        (
            "sweep",
            "A 40-run sweep of the paper scenario (pio, ≈0.4 s a run): Dask workers vs local",
            [*py, str(HERE / "bench_sweep.py"), "--controller", "pio"],
        ),
    ]


def run(command: list[str]) -> tuple[int, str, float]:
    """Runs ``command``, echoing its output; ``(status, output, seconds)``."""
    start = time.perf_counter()
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1
    )
    lines = []
    assert process.stdout is not None
    for line in process.stdout:
        sys.stdout.write(line)
        lines.append(line)
    return process.wait(), "".join(lines), time.perf_counter() - start


def criterion_summary(output: str) -> str:
    """One line per benchmark: its name and criterion's ``time: [low estimate high]``.

    Criterion prints ``name  time: [...]``, or the name alone on a line when it is long
    and the ``time:`` line indented below it."""
    kept, previous = [], ""
    for line in output.splitlines():
        if "time:" in line:
            if line[:1].isspace():
                kept.append(f"{previous}  {line.strip()}")
            else:
                kept.append(" ".join(line.split(maxsplit=1)))
        elif line.strip() and not line[:1].isspace():
            previous = line.strip()
    return "\n".join(kept)


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE / "RESULTS.md")
    parser.add_argument("--cargo", default="cargo")
    parser.add_argument("--only", nargs="+", help="run only these (criterion, safety, …)")
    args = parser.parse_args()
    sections, failed = [], []
    load_before = load()
    started = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        swarm_table = Path(tmp) / "swarm.md"
        for name, title, command in benchmarks(args.cargo, swarm_table):
            if args.only and name not in args.only:
                continue
            print(f"\n=== {name}: {' '.join(command)}", flush=True)
            status, output, seconds = run(command)
            if status != 0:
                failed.append(name)
            if name == "criterion":
                body = f"```\n{criterion_summary(output)}\n```"
            elif name == "swarm" and swarm_table.exists():
                body = swarm_table.read_text()
            else:
                body = f"```\n{output.rstrip()}\n```"
            shown = " ".join(Path(c).name if c == sys.executable else c for c in command)
            shown = shown.replace(str(HERE.parent) + "/", "")
            verdict = "" if status == 0 else f" — **failed (exit {status})**"
            sections.append(
                f"## {title}\n\n`{shown}` — {seconds:.0f} s{verdict}\n\n{body.strip()}\n"
            )
    total = time.perf_counter() - started
    header = (
        "# Benchmark results (`make bench`, written by benchmarks/results.py)\n\n"
        f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} CPUs; python {platform.python_version()}, numpy "
        f"{np.__version__}, fsapio {fsapio.__version__}\n\n"
        f"load average (1, 5, 15 min): {load_before} before, {load()} after; "
        f"total {total / 60:.1f} min\n\n"
        "Shared machine: absolute times are noise; compare within a table (the ratios).\n"
    )
    with atomic_open(args.out, "w") as file:
        file.write("\n".join([header, *sections]))
    print(f"\nwrote {args.out} ({total / 60:.1f} min)" + (f"; failed: {failed}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
