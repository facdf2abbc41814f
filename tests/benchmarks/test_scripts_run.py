"""The benchmark scripts of ``benchmarks/`` still run against the library, in their
smallest configuration: a change of the library's defaults (the rows' columns, a frame's
layout) once broke four of them without any test noticing. These check that each exits
0 and prints its table; the numbers are not looked at (speed is measured by ``make
bench``, never asserted)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def run(script: str, *args: str, timeout: float = 300) -> str:
    """The output of ``benchmarks/script args``; fails with its stderr if it fails."""
    done = subprocess.run(
        [sys.executable, str(BENCHMARKS / script), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
    assert done.returncode == 0, f"{script} {' '.join(args)} failed:\n{done.stderr[-3000:]}"
    return done.stdout


def test_the_swarm_worker_times_fsapio_in_wall_and_cpu_time() -> None:
    import json

    out = json.loads(
        run("bench_swarm.py", "--worker", "crossing", "300", "fsa-apf").splitlines()[-1]
    )
    assert set(out["fsa-apf"]) == {"wall", "cpu"}
    assert out["fsa-apf"]["wall"] > 0 and out["fsa-apf"]["cpu"] > 0


def test_the_pipeline_benchmark_agrees_with_its_numpy_reference() -> None:
    out = run(
        "bench_pipeline.py",
        *("--repeats", "1", "--budget", "0.1", "--n", "40", "--steps", "2"),
        *("--controllers", "fsa-apf"),
    )
    assert "**NumPy fsa-apf**" in out and "antipodal | 40 | 2" in out


def test_the_pio_benchmark_agrees_with_its_numpy_reference() -> None:
    out = run("bench_pio.py", "--quick", "--repeats", "1")
    assert "cost agrees: yes" in out


def test_the_compare_benchmark_runs() -> None:
    out = run("bench_compare.py", "--runs", "2", "--repeats", "1", "--controllers", "fsa-apf")
    assert "| fsa-apf |" in out


def test_the_safety_benchmark_agrees_with_its_numpy_reference() -> None:
    out = run("bench_safety.py", "--quick", "--repeats", "1")
    assert "agree: no" not in out and "agree: yes" in out
