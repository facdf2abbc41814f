"""``fsapio run``: simulate one scenario under one controller and write everything.

Writes into ``--out`` (default ``out/<scenario>-<controller>-seed<S>``), whole or not at
all: the files are written into a partial sibling folder that is renamed to ``--out``
once complete (``fsapio._result_dir``); a folder that already holds files is refused
unless ``--overwrite`` is given:

* ``manifest.json`` — the scenario, controller and seed that made every file of the
  folder, and each file's size and SHA-256;

* ``metrics.json`` — ``{"scenario", "controller", "seed", "metrics": {...}}``
  (non-finite metrics as ``null``);
* ``trajectory.npz`` — the whole run ([`fsapio.SimResult.save`][fsapio.SimResult.save], read back by
  [`fsapio.load`][fsapio.load]);
* ``trajectory.csv`` — one row per drone per recorded step:
  ``t,id,x,y,z,vx,vy,vz,score,zone`` (floats shortest-round-trip, ``zone`` one of
  ``safe``, ``alert``, ``high-risk``) — the layout ``fsapio score`` reads;
* ``safety_model.json`` — the frozen frame the scores are in (``fsapio score --model``);
* ``scenario.toml`` — the scenario as flown (``fsapio run DIR/scenario.toml --seed S``
  reproduces the run);
* the figures of [`fsapio.figures.plots.save_run_figures`][fsapio.figures.save_run_figures], and
  with ``--animate`` ``animation.mp4`` (``ffmpeg`` on PATH) or ``animation.gif``.

``--seed`` seeds the controller; for a built-in scenario it also picks the Monte-Carlo
instance (``Scenario.named(name, seed=S)``), as in ``fsapio compare``. A scenario file's
geometry is fixed.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
from pathlib import Path
from typing import Any

from fsapio._atomic import atomic_open
from fsapio._fsapio import InvalidArgumentError, TooLargeError
from fsapio._progress import progress
from fsapio._result_dir import MANIFEST_NAME, check_out, result_folder
from fsapio.cli._common import (
    add_format_argument,
    add_out_arguments,
    add_scenario_argument,
    controller_name,
    format_value,
    plots_module,
    positive_float,
    resolve_scenario,
    seed_int,
    slug,
    write_json,
    write_text,
)
from fsapio.runs import CONTROLLER_NAMES, SimResult, recorded, simulate
from fsapio.scenario import Scenario

#: Zone codes as written in the CSV files.
ZONE_NAMES: tuple[str, ...] = ("safe", "alert", "high-risk")

#: The metrics printed after a run (all of them are in metrics.json).
SUMMARY_METRICS: tuple[tuple[str, str], ...] = (
    ("conflicts", ""),
    ("collisions", ""),
    ("min_separation", "m"),
    ("min_obstacle_clearance", "m"),
    ("arrived_fraction", ""),
    ("arrival_time", "s"),
    ("formation_error", "m"),
    ("safety_score", ""),
    ("zone_high_risk", ""),
)

DEFAULT_CONTROLLER = "fsa-pio"


def register(subparsers: Any) -> None:
    """Adds ``run``."""
    parser = subparsers.add_parser(
        "run",
        help="simulate a scenario; write metrics, trajectories and figures",
        description="Simulate one scenario under one controller; write the metrics, the "
        "trajectories (npz, csv), the safety frame, the scenario file, the figures and "
        "a manifest naming the run, "
        "and print a short metrics table. --seed seeds the controller and, for a built-in "
        "scenario, picks its Monte-Carlo instance.",
        epilog="Files written: manifest.json, metrics.json, trajectory.npz, trajectory.csv, "
        "safety_model.json, scenario.toml, figures (top_view, view_3d, scores, zones, "
        "separation) and with --animate animation.gif/.mp4.",
    )
    add_scenario_argument(parser)
    parser.add_argument(
        "--controller",
        default=DEFAULT_CONTROLLER,
        type=controller_name,
        metavar="NAME",
        help=f"one of {', '.join(CONTROLLER_NAMES)} (default {DEFAULT_CONTROLLER})",
    )
    parser.add_argument(
        "--seed",
        type=seed_int,
        default=0,
        metavar="S",
        help="controller seed; for a built-in scenario also its Monte-Carlo instance (default 0)",
    )
    parser.add_argument(
        "--duration", type=positive_float, metavar="T", help="override sim.duration, s"
    )
    add_out_arguments(parser, "out/<scenario>-<controller>-seed<S>")
    parser.add_argument("--animate", action="store_true", help="also write an animation")
    add_format_argument(parser)
    parser.add_argument(
        "--no-figures", action="store_true", help="write the data files only (faster)"
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    parser.set_defaults(func=handle)


def write_trajectory_csv(result: SimResult, path: Path) -> Path:
    """``t,id,x,y,z,vx,vy,vz,score,zone``: one row per drone per recorded step."""
    with atomic_open(path) as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["t", "id", "x", "y", "z", "vx", "vy", "vz", "score", "zone"])
        ids = range(recorded(result, "positions").shape[1])
        for t, p, v, s, z in zip(
            result.times.tolist(),
            recorded(result, "positions").tolist(),
            recorded(result, "velocities").tolist(),
            recorded(result, "scores").tolist(),
            recorded(result, "zones").tolist(),
            strict=True,
        ):
            writer.writerows(
                [t, i, *pi, *vi, si, ZONE_NAMES[zi]]
                for i, pi, vi, si, zi in zip(ids, p, v, s, z, strict=True)
            )
    return path


def animation_path(out: Path) -> Path:
    """``animation.mp4`` when ffmpeg is on PATH, else ``animation.gif``."""
    return out / ("animation.mp4" if shutil.which("ffmpeg") else "animation.gif")


def _simulate(scenario: Scenario, args: argparse.Namespace, bar: Any) -> SimResult:
    """The run, its steps (calibration flights included) shown after the stage bar
    ``bar`` when that is shown; a recording beyond [`simulate`][fsapio.simulate]'s memory budget is
    refused with the advice this command can follow (its API advice names
    ``simulate``'s arguments)."""

    def report(done: int, total: int) -> None:
        bar.set_postfix_str(f"step {done}/{total}")

    try:
        return simulate(
            scenario, args.controller, seed=args.seed, progress=False if bar.disable else report
        )
    except ValueError as error:
        text = str(error)
        if not text.startswith("max_recording_bytes:"):
            raise
        size = text.removeprefix("max_recording_bytes:").split(";")[0].strip()
        dt = scenario.parameters()["sim.dt"]
        where = "--duration" if args.duration is not None else "sim.duration"
        raise InvalidArgumentError(
            f"{where} {scenario.parameters()['sim.duration']:g} s: {size}; give a shorter "
            f"--duration, or a larger sim.dt than {dt:g} s in a scenario file "
            f"(fsapio show {args.scenario} > my.toml, edit, fsapio run my.toml)"
        ) from None


def handle(args: argparse.Namespace) -> int:
    """Runs ``fsapio run``."""
    scenario, _ = resolve_scenario(args.scenario, args.seed)
    if args.duration is not None:
        try:
            scenario = scenario.with_parameters({"sim.duration": args.duration})
        except TooLargeError as error:  # the step limit (SIZE_LIMITS["steps"])
            problem = str(error).removeprefix("sim.dt: ").split(";")[0]
            dt = scenario.parameters()["sim.dt"]
            raise TooLargeError(
                f"--duration {args.duration:g} s: {problem}; give a shorter --duration, or a "
                f"larger sim.dt than {dt:g} s in a scenario file (fsapio show {args.scenario} > "
                "my.toml, edit, fsapio run my.toml)"
            ) from None
    out = args.out or Path("out") / f"{slug(scenario.name)}-{args.controller}-seed{args.seed}"
    check_out(out, args.overwrite)  # before the flight, not after it
    identity = {"scenario": scenario.name, "controller": args.controller, "seed": args.seed}
    stages = 3 + (0 if args.no_figures else 1) + (1 if args.animate else 0)
    with (
        progress(stages, f"{scenario.name} · {args.controller}", args.quiet) as bar,
        result_folder(out, identity, args.overwrite) as folder,
    ):
        result = _simulate(scenario, args, bar)
        bar.set_postfix_str("")
        bar.update()
        written = [
            write_json(
                folder / "metrics.json",
                {
                    "scenario": scenario.name,
                    "controller": args.controller,
                    "seed": args.seed,
                    "metrics": result.metrics,
                },
            ),
            result.save(folder / "trajectory.npz"),
            write_text(folder / "safety_model.json", result.safety_model.to_json() + "\n"),
            write_text(folder / "scenario.toml", scenario.to_toml()),
        ]
        bar.update()
        written.append(write_trajectory_csv(result, folder / "trajectory.csv"))
        bar.update()
        if not args.no_figures:
            written += plots_module().save_run_figures(result, folder, fmt=args.format)
            bar.update()
        if args.animate:
            written.append(plots_module().animate(result, animation_path(folder)))
            bar.update()
    if not args.quiet:
        print_summary(result)
        names = ", ".join(p.name for p in [*written, Path(MANIFEST_NAME)])
        print(f"wrote {len(written) + 1} files to {out}/: {names}")
    return 0


def print_summary(result: SimResult) -> None:
    """The short metrics table."""
    n = recorded(result, "scores").shape[1]
    print(
        f"{result.scenario.name} · {result.controller} · seed {result.seed} · "
        f"{n} drones · {format_value(float(result.times[-1]))} s"
    )
    width = max(len(name) for name, _ in SUMMARY_METRICS)
    for name, unit in SUMMARY_METRICS:
        if name in result.metrics:
            value = format_value(float(result.metrics[name]))
            print(f"  {name:<{width}}  {value} {unit}".rstrip())
    sys.stdout.flush()
