"""``fsapio compare``: several controllers on the same Monte-Carlo instances.

The numbers are exactly those of [`fsapio.compare`][fsapio.compare] (instance k built with seed
``S + k`` for a built-in scenario; a scenario file flown as is with controller seeds
``S + k``; every run scored in one frame fitted on plain-APF flights of the nominal
geometry, which the output names). The runs go to Rust in chunks, so the progress bar
moves and Ctrl-C stops within a chunk. Prints
[`fsapio.Comparison.to_text`][fsapio.Comparison.to_text] (at most 100 columns) and writes
``table.md``, ``table.csv``, ``table.json``, ``safety_model.json`` (the frame), ``comparison.png``
and ``manifest.json`` (scenario, controllers, runs, seed, interval, baseline, frame) into ``--out``
(default ``out/<scenario>-compare-seed<S>``), whole or not at all.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from fsapio._limits import MAX_COMPARE_RUNS
from fsapio._progress import progress
from fsapio._result_dir import MANIFEST_NAME, check_out, result_folder
from fsapio.cli import UsageError
from fsapio.cli._common import (
    MAX_SEED,
    add_format_argument,
    add_out_arguments,
    add_scenario_argument,
    plots_module,
    positive_int,
    resolve_scenario,
    seed_int,
    slug,
    write_text,
)
from fsapio.comparison import Comparison, compare, frame_of
from fsapio.runs import CONTROLLER_NAMES, default_frame
from fsapio.safety import SafetyModel
from fsapio.scenario import NOMINAL_OPTIONS, SCENARIO_NAMES, Scenario
from fsapio.statistics import INTERVAL_METHODS

DEFAULT_CONTROLLERS: tuple[str, ...] = ("apf", "pso", "pio", "fsa-pio")

#: The widest line ``compare`` prints (characters).
TERMINAL_WIDTH = 100


def controller_list(text: str) -> tuple[str, ...]:
    """argparse type: comma-separated, distinct, known controller names."""
    names = tuple(name.strip() for name in text.split(",") if name.strip())
    unknown = [name for name in names if name not in CONTROLLER_NAMES]
    if unknown:
        raise argparse.ArgumentTypeError(
            f"unknown controller {unknown[0]!r}; the controllers are {', '.join(CONTROLLER_NAMES)}"
        )
    if not names or len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"expected distinct controller names; got {text!r}")
    return names


def register(subparsers: Any) -> None:
    """Adds ``compare``."""
    parser = subparsers.add_parser(
        "compare",
        help="compare controllers over Monte-Carlo runs (the paper's Table 3)",
        description="Fly every controller on the same Monte-Carlo instances and tabulate "
        "the mean and 95%% confidence interval of every metric (fsapio.compare); with "
        "--baseline, paired tests against one controller.",
        epilog="Files written: table.md, table.csv, table.json, safety_model.json, "
        "comparison.png (or .svg).",
    )
    add_scenario_argument(parser)
    parser.add_argument(
        "--controllers",
        type=controller_list,
        default=DEFAULT_CONTROLLERS,
        metavar="A,B,C",
        help=f"comma-separated (default {','.join(DEFAULT_CONTROLLERS)})",
    )
    parser.add_argument(
        "--runs", type=positive_int, default=20, metavar="N", help="runs each (default 20)"
    )
    parser.add_argument(
        "--seed", type=seed_int, default=0, metavar="S", help="first seed (default 0)"
    )
    add_out_arguments(parser, "out/<scenario>-compare-seed<S>")
    parser.add_argument(
        "--interval",
        choices=INTERVAL_METHODS,
        default="bca",
        help="confidence interval of the means: BCa bootstrap (default), percentile "
        "bootstrap or Student t",
    )
    parser.add_argument(
        "--baseline",
        metavar="CONTROLLER",
        help="pair every other controller with this one on the shared seeds: mean "
        "difference with its CI and the Wilcoxon signed-rank p-value",
    )
    add_format_argument(parser)
    parser.add_argument("--no-figures", action="store_true", help="tables only")
    parser.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    parser.set_defaults(func=handle)


def run_comparison(
    spec: str,
    controllers: tuple[str, ...],
    runs: int,
    seed: int,
    quiet: bool,
    interval: str = "bca",
    baseline: str | None = None,
) -> tuple[Comparison, SafetyModel]:
    """[`fsapio.compare`][fsapio.compare] in chunks of runs, with a progress bar; same numbers.
    Returns the comparison and the frame it was scored in."""
    if spec in NOMINAL_OPTIONS:
        nominal: Scenario = Scenario.named(spec, seed=seed, **NOMINAL_OPTIONS[spec])
        target: Scenario | str = spec
    else:
        scenario, built_in = resolve_scenario(spec, seed)
        nominal, target = scenario, (spec if built_in else scenario)
    frame = default_frame(nominal)
    name = target if isinstance(target, str) else target.name
    described = frame_of(frame, nominal, name, seed, given=False)
    chunk = 2 * (os.cpu_count() or 1)
    per_run: dict[str, list[dict[str, float]]] = {c: [] for c in controllers}
    with progress(len(controllers) * runs, "compare", quiet) as bar:
        for controller in controllers:
            for first in range(0, runs, chunk):
                count = min(chunk, runs - first)
                part = compare(
                    target, (controller,), runs=count, seed=seed + first, safety_model=frame
                )
                per_run[controller] += part.per_run[controller]
                bar.update(count)
    return Comparison(
        name, runs, seed, per_run, interval=interval, baseline=baseline, frame=described
    ), frame


def handle(args: argparse.Namespace) -> int:
    """Runs ``fsapio compare``."""
    if args.baseline is not None and args.baseline not in args.controllers:
        raise UsageError(
            f"--baseline {args.baseline!r} must be one of "
            f"--controllers {','.join(args.controllers)}"
        )
    if args.runs * len(args.controllers) > MAX_COMPARE_RUNS:
        raise UsageError(
            f"--runs {args.runs} with {len(args.controllers)} controllers is "
            f"{args.runs * len(args.controllers)} runs, beyond the limit of "
            f"{MAX_COMPARE_RUNS} in one comparison; give fewer --runs (and run the rest "
            "with a later --seed)"
        )
    if args.seed + args.runs - 1 > MAX_SEED:
        raise UsageError(
            f"--seed {args.seed} with --runs {args.runs}: run k uses seed S + k, and the "
            f"last, {args.seed + args.runs - 1}, is beyond 2**64 - 1 = {MAX_SEED}"
        )
    if args.out is None:  # the name Comparison.scenario will have
        name = (
            args.scenario
            if args.scenario in SCENARIO_NAMES
            else resolve_scenario(args.scenario, args.seed)[0].name
        )
        out = Path("out") / f"{slug(name)}-compare-seed{args.seed}"
    else:
        out = args.out
    check_out(out, args.overwrite)  # before the runs, not after them
    comparison, frame = run_comparison(
        args.scenario,
        args.controllers,
        args.runs,
        args.seed,
        args.quiet,
        interval=args.interval,
        baseline=args.baseline,
    )
    identity = {
        "scenario": comparison.scenario,
        "controllers": list(args.controllers),
        "runs": args.runs,
        "seed": args.seed,
        "interval": args.interval,
        "baseline": args.baseline,
        "frame": comparison.frame,
    }
    with result_folder(out, identity, args.overwrite) as folder:
        written = [
            write_text(folder / "table.md", comparison.to_markdown()),
            comparison.to_csv(folder / "table.csv"),
            write_text(folder / "table.json", comparison.to_json() + "\n"),
            write_text(folder / "safety_model.json", frame.to_json() + "\n"),
        ]
        if not args.no_figures:
            chart = folder / f"comparison.{args.format}"
            written.append(plots_module().save_comparison_figure(comparison, chart))
    written.append(Path(MANIFEST_NAME))
    if not args.quiet:
        print(comparison.to_text(TERMINAL_WIDTH))
        print(f"wrote {len(written)} files to {out}/: {', '.join(p.name for p in written)}")
    return 0
