"""fsapio vs a vectorised NumPy implementation of the ``fsa-apf`` pipeline.

* The paper scenario (``fsapio.Scenario.paper()``, 8 drones × 4 000 steps), whole run:
  every controller of ``fsapio.CONTROLLER_NAMES`` (``orca`` only when the optional
  ``pyrvo`` is installed) and the NumPy pipeline of ``tests/support/numpy_pipeline.py``, side by
  side. Every run gets the same frozen safety frame (fitted once by fsapio's calibration,
  a plain-APF run; the NumPy pipeline cannot calibrate and is handed the frame), so the
  timed work is the same pipeline; the column "incl. calibration" adds fsapio's
  calibration run, as ``fsapio.simulate(scenario, controller)`` does by default.
* Bigger swarms (``--n``, default 200 and 1 000): the antipodal circle at constant
  density (30 m between neighbours, start jitter ±2 m, as in ``bench_simulator.py``),
  ``--steps`` steps (default 20) from the start, frame fitted on the start rows; fsapio's
  ``fsa-apf`` vs the NumPy pipeline, whose drone–drone repulsion runs in blocks of rows
  (``--chunk-rows``) and whose indicators are the dense NxN reference of
  ``tests/support/reference.py`` (~130 bytes per pair, O(N³) clustering product).

What is not the same work: fsapio also computes the run's metrics at every step
(``metrics.rs``: conflicts, clearances, SwarmLab's swarm metrics every 10 steps, among
them the dense O(N³) algebraic connectivity for N ≤ 500), which the NumPy pipeline skips;
the ratios therefore favour NumPy, most at N = 200, where λ₂ is a large part of fsapio's
step (fsapio's throughput per drone is lower at N = 200 than at N = 1 000 because of it).
The NumPy pipeline computes each step's pair geometry twice (in the reference indicators
and in the repulsion); a fused implementation could save part of that.

Every NumPy run is checked against fsapio's (max |Δp| over the recorded states, printed
in the table) before its time is reported. The ratio is NumPy fsa-apf time ÷ the row's
fsapio time: on the ``fsa-apf`` rows it compares the same pipeline; on the other rows it
puts the other controllers' cost beside it. Times are the best of ``--repeats`` runs
(fewer when one run of an implementation exceeds ``--budget`` seconds). The machine
(platform, CPU count, NumPy, load average before and after) heads the table; ``--out
FILE`` writes the Markdown.

Run: ``.venv/bin/python benchmarks/bench_pipeline.py [--repeats 3] [--n 200 1000]
[--steps 20] [--out FILE]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
from pathlib import Path

import numpy as np
from timing import WORST, measured

import fsapio

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root: tests.support
from tests.support.numpy_pipeline import NumpyPipeline  # after the sys.path entry above

AGREEMENT_ATOL = 1e-6  # m; a NumPy run further than this from fsapio's is an error


def best_of(repeats: int, budget: float, call):
    """(best Timing by CPU time, last result) of up to ``repeats`` calls, stopping once
    ``budget`` seconds of wall time are spent (at least one call)."""
    best, result, spent = WORST, None, 0.0
    for _ in range(repeats):
        timing, result = measured(call)
        best, spent = best.best(timing), spent + timing.wall
        if spent > budget:
            break
    return best, result


def has_pyrvo() -> bool:
    try:
        import pyrvo  # noqa: F401
    except ImportError:
        return False
    return True


def load() -> str:
    one, five, fifteen = os.getloadavg()
    return f"{one:.2f}, {five:.2f}, {fifteen:.2f}"


def check(run, result, label: str) -> float:
    """max |Δp| between the NumPy and fsapio recordings; fails loudly beyond the bound."""
    if run.positions.shape != result.positions.shape:
        raise SystemExit(f"{label}: shapes differ {run.positions.shape} {result.positions.shape}")
    error = float(np.abs(run.positions - result.positions).max())
    if not error <= AGREEMENT_ATOL:
        raise SystemExit(f"{label}: the NumPy pipeline is {error:.3g} m from fsapio")
    return error


def row(cells) -> str:
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--budget", type=float, default=10.0, help="s per measurement")
    parser.add_argument("--n", type=int, nargs="*", default=[200, 1000], help="antipodal sizes")
    parser.add_argument("--steps", type=int, default=20, help="steps of the antipodal runs")
    parser.add_argument("--chunk-rows", type=int, default=512)
    parser.add_argument("--out", type=Path, help="write the Markdown table to this file")
    parser.add_argument(
        "--controllers", nargs="+", help="fsapio's controllers on the paper run (default: all)"
    )
    args = parser.parse_args()

    load_before = load()
    lines = [
        "# fsapio vs a vectorised NumPy fsa-apf pipeline",
        "",
        f"- machine: {platform.platform()} ({platform.machine()}), {os.cpu_count()} CPUs",
        f"- python {platform.python_version()}, numpy {np.__version__}, "
        f"fsapio {fsapio.__version__}",
        f"- best of {args.repeats} (budget {args.budget:g} s per measurement); "
        f"load average (1, 5, 15 min) before: {load_before}",
        "",
    ]
    header = [
        "scenario",
        "N",
        "steps",
        "implementation",
        "s (cpu)",
        "incl. calibration s",
        "agent-steps/s",
        "NumPy fsa-apf ÷ row (CPU)",
        "max abs Δp vs fsapio, m",
    ]
    table = [row(header), row(["---"] * 3 + [":--"] + ["--:"] * 5)]

    # ------------------------------------------------------------- the paper scenario
    # the NumPy pipeline implements the paper's field and the paper's 8 (10) columns
    paper = fsapio.Scenario.paper().with_parameters(
        {"apf.field": "paper", "safety.columns": "paper"}
    )
    parameters = paper.parameters()
    steps = round(parameters["sim.duration"] / parameters["sim.dt"])
    n = paper.n_drones
    frame = fsapio.simulate(paper, "apf", record_every=steps).safety_model
    pipeline = NumpyPipeline(paper, frame, chunk_rows=args.chunk_rows)
    numpy_time, run = best_of(args.repeats, args.budget, pipeline.run)
    reference = fsapio.simulate(paper, "fsa-apf", safety_model=frame)
    error = check(run, reference, "paper")
    controllers = [c for c in fsapio.CONTROLLER_NAMES if c != "orca" or has_pyrvo()]
    if args.controllers:
        controllers = [c for c in controllers if c in args.controllers]
    for controller in controllers:
        given, _ = best_of(
            args.repeats,
            args.budget,
            lambda c=controller: fsapio.simulate(paper, c, safety_model=frame),
        )
        full, _ = best_of(args.repeats, args.budget, lambda c=controller: fsapio.simulate(paper, c))
        name = f"fsapio {controller}"
        table.append(
            row(
                [
                    "paper",
                    str(n),
                    str(steps),
                    f"**{name}**" if controller == "fsa-apf" else name,
                    f"{given.wall:.4f} ({given.cpu:.4f})",
                    f"{full.wall:.4f}",
                    f"{n * steps / given.wall:.3g}",
                    f"{numpy_time.cpu / given.cpu:.3g}",
                    "",
                ]
            )
        )
    table.append(
        row(
            [
                "paper",
                str(n),
                str(steps),
                "**NumPy fsa-apf**",
                f"{numpy_time.wall:.4f} ({numpy_time.cpu:.4f})",
                "",
                f"{n * steps / numpy_time.wall:.3g}",
                "1",
                f"{error:.2g}",
            ]
        )
    )

    # ------------------------------------------------------------- bigger swarms
    for size in args.n:
        scenario = fsapio.Scenario.antipodal(n=size, radius=30.0 * size / (2 * math.pi), noise=4.0)
        dt = scenario.parameters()["sim.dt"]
        scenario = scenario.with_parameters(
            {"sim.duration": args.steps * dt, "apf.field": "paper", "safety.columns": "paper"}
        )
        model = fsapio.SafetyModel.fit(
            fsapio.indicators(scenario.positions, scenario.velocities).matrix()
        )
        given, result = best_of(
            args.repeats,
            args.budget,
            lambda s=scenario, m=model: fsapio.simulate(
                s, "fsa-apf", record_every=args.steps, safety_model=m
            ),
        )
        pipeline = NumpyPipeline(scenario, model, chunk_rows=args.chunk_rows)
        numpy_time, run = best_of(
            args.repeats, args.budget, lambda p=pipeline: p.run(record_every=args.steps)
        )
        error = check(run, result, f"antipodal N = {size}")
        work = size * args.steps
        for name, seconds, ratio, difference in (
            ("**fsapio fsa-apf**", given, f"{numpy_time.cpu / given.cpu:.3g}", ""),
            ("**NumPy fsa-apf**", numpy_time, "1", f"{error:.2g}"),
        ):
            table.append(
                row(
                    [
                        "antipodal",
                        str(size),
                        str(args.steps),
                        name,
                        f"{seconds.wall:.4f} ({seconds.cpu:.4f})",
                        "",
                        f"{work / seconds.wall:.3g}",
                        ratio,
                        difference,
                    ]
                )
            )

    lines += table
    lines += ["", f"load average after: {load()}", ""]
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
