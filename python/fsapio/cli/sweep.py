"""``fsapio sweep``: run a parameter sweep, locally or on a Dask cluster.

::

    fsapio sweep SWEEP.toml [--scheduler tcp://HOST:8786] [--workers N] [--out DIR]
                 [--format parquet|csv] [--flush-seconds S] [--quiet]
    fsapio sweep --summary DIR

Exit status: 0 every run written; 1 some runs failed (listed in DIR/failures.json;
rerun to retry them); 2 a bad sweep file, an out directory holding another sweep, or
an unreachable scheduler (nothing written); 130 interrupted by Ctrl-C, 143 by SIGTERM
(the finished runs are saved; rerun to resume).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence
from typing import Any

from fsapio.cli import _signals
from fsapio.cli import main as fsapio_main
from fsapio.cli._common import output_folder
from fsapio.sweeps.runner import sweep
from fsapio.sweeps.store import SweepError
from fsapio.sweeps.summary import write_summary


def _add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", nargs="?", metavar="SWEEP.toml", help="the sweep file")
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a Dask scheduler (tcp://host:8786) to submit the runs to; default: this machine",
    )
    parser.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="threads for a local sweep (default: one per core); not with --scheduler",
    )
    parser.add_argument(
        "--out",
        type=output_folder,
        metavar="DIR",
        help="output directory (default: ./<SWEEP>-results); reused to resume",
    )
    parser.add_argument(
        "--format", choices=("parquet", "csv"), default="parquet", help="results format"
    )
    parser.add_argument(
        "--summary",
        metavar="DIR",
        help="only rebuild DIR/summary from the results in DIR (no runs)",
    )
    parser.add_argument(
        "--connect-timeout",
        type=float,
        default=5.0,
        metavar="S",
        help="seconds to wait for the scheduler (default 5)",
    )
    parser.add_argument(
        "--flush-seconds",
        type=float,
        default=10.0,
        metavar="S",
        help="write finished rows to disk at least every S seconds (default 10; 0: every run)",
    )
    parser.add_argument(
        "--interval",
        choices=("bca", "percentile", "t"),
        default="bca",
        help="confidence interval of the summary's means (default bca: BCa bootstrap)",
    )
    parser.add_argument(
        "--baseline",
        metavar="CONTROLLER",
        help="in the summary, pair every other controller with this one seed by seed "
        "(mean difference with its CI, Wilcoxon signed-rank p-value)",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _fail(message: str) -> int:
    print(f"fsapio: error: {message}", file=sys.stderr)
    return 2


def _terminate_as_interrupt() -> Any:
    """SIGTERM (a batch system's time limit, ``kill``) stops the sweep like Ctrl-C: the
    finished rows are flushed first. Returns the previous handler (None off the main
    thread, where handlers cannot be set)."""
    if threading.current_thread() is not threading.main_thread():
        return None
    return signal.signal(signal.SIGTERM, _signals.raise_interrupt)


def handler(args: argparse.Namespace) -> int:
    """Runs ``fsapio sweep`` for parsed ``args``; returns the exit status. A
    [`fsapio.ConfigError`][fsapio.ConfigError] propagates (the entry point prints it, exit 2)."""
    if args.summary is not None:
        if args.spec is not None or args.scheduler is not None:
            return _fail("--summary DIR takes no sweep file and no --scheduler")
        try:
            files = write_summary(args.summary, args.interval, args.baseline)
        except (SweepError, ValueError) as err:
            return _fail(str(err))
        print(f"fsapio: sweep summary: {len(files)} files in {files[0].parent}", file=sys.stderr)
        return 0
    if args.spec is None:
        return _fail("give a sweep file (SWEEP.toml) or --summary DIR")
    if args.scheduler is not None and args.workers is not None:
        return _fail("--workers is for local sweeps; a Dask cluster's size is set where it runs")
    if args.workers is not None and args.workers < 1:
        return _fail(f"--workers must be >= 1; got {args.workers}")
    previous = _terminate_as_interrupt()
    try:
        result = sweep(
            args.spec,
            client=args.scheduler,
            out=args.out,
            workers=args.workers,
            format=args.format,
            quiet=args.quiet,
            connect_timeout=args.connect_timeout,
            flush_seconds=args.flush_seconds,
            interval=args.interval,
            baseline=args.baseline,
        )
    except SweepError as err:
        return _fail(str(err))
    except KeyboardInterrupt:
        print(
            "fsapio: sweep interrupted; the finished runs are saved: rerun the same "
            "command to resume",
            file=sys.stderr,
        )
        return _signals.exit_status()
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    print(
        f"fsapio: sweep: {len(result.rows)} of {result.total} runs in {result.out} "
        f"({result.skipped} already there, {result.ran} run now, "
        f"{len(result.failures)} failed) in {result.wall_time:.1f} s",
        file=sys.stderr,
    )
    if result.failures:
        first = result.failures[0]
        print(
            f"fsapio: {len(result.failures)} runs failed (see {result.out / 'failures.json'}); "
            f"first: {first['controller']} seed {first['seed']}: {first['error']}",
            file=sys.stderr,
        )
        return 1
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Adds the ``sweep`` command to the ``fsapio`` parser."""
    parser = subparsers.add_parser(
        "sweep",
        help="run a parameter sweep (locally or on a Dask cluster)",
        description=__doc__.split("::")[0].strip(),
    )
    _add_arguments(parser)
    parser.set_defaults(func=handler)


def main(argv: Sequence[str] | None = None) -> int:
    """``fsapio sweep ARGS`` (``argv`` without the command name; default
    ``sys.argv[1:]``): the exit status, errors handled as by ``fsapio.cli.main``."""
    return fsapio_main(["sweep", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
