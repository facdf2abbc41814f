"""``fsapio compare``: several controllers on the same Monte-Carlo instances.

The numbers are exactly those of :func:`fsapio.compare` (instance k built with seed
``S + k`` for a built-in scenario; a scenario file flown as is with controller seeds
``S + k``; every run scored in one frame fitted on a plain-APF run of the nominal
geometry). The runs go to Rust in chunks, so the progress bar moves and Ctrl-C stops
within a chunk. Writes ``table.md``, ``table.csv``, ``table.json`` and
``comparison.png`` into ``--out`` (default ``out/<scenario>-compare-seed<S>``).
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from fsapio._progress import progress
from fsapio.cli._common import (
    add_format_argument,
    add_scenario_argument,
    non_negative_int,
    plots_module,
    positive_int,
    resolve_scenario,
    slug,
    write_text,
)
from fsapio.comparison import Comparison, compare
from fsapio.runs import CONTROLLER_NAMES, calibrated_frame
from fsapio.scenario import NOMINAL_OPTIONS, Scenario
from fsapio.statistics import INTERVAL_METHODS

DEFAULT_CONTROLLERS: tuple[str, ...] = ("apf", "pso", "pio", "fsa-pio")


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
        epilog="Files written: table.md, table.csv, table.json, comparison.png (or .svg).",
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
        "--seed", type=non_negative_int, default=0, metavar="S", help="first seed (default 0)"
    )
    parser.add_argument(
        "--out", type=Path, metavar="DIR", help="default out/<scenario>-compare-seed<S>"
    )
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
) -> Comparison:
    """:func:`fsapio.compare` in chunks of runs, with a progress bar; same numbers."""
    if spec in NOMINAL_OPTIONS:
        nominal: Scenario = Scenario.named(spec, seed=seed, **NOMINAL_OPTIONS[spec])
        target: Scenario | str = spec
    else:
        scenario, built_in = resolve_scenario(spec, seed)
        nominal, target = scenario, (spec if built_in else scenario)
    frame = calibrated_frame(nominal)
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
    name = target if isinstance(target, str) else target.name
    return Comparison(name, runs, seed, per_run, interval=interval, baseline=baseline)


def handle(args: argparse.Namespace) -> int:
    """Runs ``fsapio compare``."""
    if args.baseline is not None and args.baseline not in args.controllers:
        print(
            f"fsapio compare: error: --baseline {args.baseline!r} must be one of "
            f"--controllers {','.join(args.controllers)}",
            file=sys.stderr,
        )
        return 2
    comparison = run_comparison(
        args.scenario,
        args.controllers,
        args.runs,
        args.seed,
        args.quiet,
        interval=args.interval,
        baseline=args.baseline,
    )
    out = args.out or Path("out") / f"{slug(comparison.scenario)}-compare-seed{args.seed}"
    out.mkdir(parents=True, exist_ok=True)
    written = [
        write_text(out / "table.md", comparison.to_markdown()),
        comparison.to_csv(out / "table.csv"),
        write_text(out / "table.json", comparison.to_json() + "\n"),
    ]
    if not args.no_figures:
        chart = out / f"comparison.{args.format}"
        written.append(plots_module().save_comparison_figure(comparison, chart))
    if not args.quiet:
        print(
            f"{comparison.scenario}: {args.runs} runs each, seeds {args.seed}–"
            f"{args.seed + args.runs - 1}, mean [{comparison.interval_label}]\n"
        )
        print(comparison.to_markdown())
        print(f"wrote {len(written)} files to {out}/: {', '.join(p.name for p in written)}")
    return 0
