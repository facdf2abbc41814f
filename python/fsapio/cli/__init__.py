"""The ``fsapio`` command line: ``run``, ``compare``, ``score``, ``scenarios``, ``show``,
``sweep``, ``examples``.

Each command lives in its own module of this package, which exposes
``register(subparsers)``; the parser it adds sets ``func=handler`` with
``handler(args) -> int`` (the exit status). A new command is one more module name in
``COMMAND_MODULES``.

Exit status: 0 on success; 2 for a bad argument, a bad value or a bad input file (one
line ``fsapio: error: ...`` on standard error, no traceback); 130 after Ctrl-C (SIGINT)
and 143 after SIGTERM, with one line naming the signal (a result folder is written
whole or not at all, ``fsapio._result_dir``); 1 for an unexpected internal error
(``FSAPIO_DEBUG=1`` shows its traceback).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from fsapio._fsapio import ConfigError, __version__
from fsapio.cli import _signals

#: The modules of ``fsapio.cli`` that add a command, in ``--help`` order.
COMMAND_MODULES: tuple[str, ...] = ("run", "compare", "score", "scenarios", "sweep", "examples")


class UsageError(Exception):
    """A bad command line (raised instead of argparse's print-usage-and-exit)."""


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors become ``UsageError`` (one line, exit 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        command = self.prog.removeprefix("fsapio").strip()
        hint = f"fsapio {command} --help" if command else "fsapio --help"
        raise UsageError(f"{message} (see {hint})")


def build_parser() -> Parser:
    """The parser of every command."""
    parser = Parser(
        prog="fsapio",
        description="Safety-assessment-driven collision avoidance for drone formations "
        "(FSA-PIO): simulate scenarios, compare controllers, score recorded flights.",
        epilog="SCENARIO is a built-in name (fsapio scenarios) or a scenario file "
        "(TOML, docs/scenario-format.md). Exit status: 0 ok, 2 bad input, 130 interrupted.",
    )
    parser.add_argument("--version", action="version", version=f"fsapio {__version__}")
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND", parser_class=Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(f"fsapio.cli.{name}").register(subparsers)
    return parser


def _fail(message: str, status: int) -> int:
    print(f"fsapio: {message}", file=sys.stderr)
    return status


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line (``argv`` without the program name; default
    ``sys.argv[1:]``) and returns the exit status. Without ``argv`` (the ``fsapio``
    program) a signal after the command's end is ignored: the process is exiting."""
    try:
        parser = build_parser()  # imports every command: Ctrl-C may land here
        args = parser.parse_args(argv)
    except KeyboardInterrupt as error:
        return _interrupted(error)
    except UsageError as error:
        return _fail(f"error: {error}", 2)
    except SystemExit as done:  # --help, --version
        return int(done.code or 0)
    if not hasattr(args, "func"):
        parser.print_help(sys.stderr)
        return 2
    try:
        with _signals.handled(final=argv is None):
            return _run(args)
    except KeyboardInterrupt as error:  # a signal between the command's end and here
        return _interrupted(error)


def _interrupted(error: BaseException | None = None) -> int:
    return _fail(
        f"interrupted by {_signals.name(error)}; no partial result folder is left",
        _signals.exit_status(error),
    )


def _run(args: argparse.Namespace) -> int:
    try:
        return int(args.func(args))
    except KeyboardInterrupt as error:
        return _interrupted(error)
    except UsageError as error:
        return _fail(f"error: {error}", 2)
    except BrokenPipeError:  # e.g. `fsapio show forest | head`: the reader left
        # Point stdout at /dev/null so that the interpreter's final flush stays quiet.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except (ConfigError, ValueError, TypeError, OSError, ModuleNotFoundError) as error:
        if _signals.received() is not None:
            return _interrupted()
        if os.environ.get("FSAPIO_DEBUG"):
            raise
        return _fail(f"error: {_one_line(error)}", 2)
    except Exception as error:
        if _signals.received() is not None:
            return _interrupted()
        if os.environ.get("FSAPIO_DEBUG"):
            raise
        return _internal_error(error)
    except BaseException as error:
        # pyo3's PanicException derives from BaseException; after a signal it is the
        # interrupt surfacing inside a native call (see fsapio.cli._signals).
        if isinstance(error, (SystemExit, GeneratorExit)):
            raise
        if _signals.received() is not None:
            return _interrupted()
        if os.environ.get("FSAPIO_DEBUG"):
            raise
        return _internal_error(error)


def _internal_error(error: BaseException) -> int:
    return _fail(
        f"internal error: {type(error).__name__}: {_one_line(error)} "
        "(please report it; FSAPIO_DEBUG=1 shows the traceback)",
        1,
    )


def _one_line(error: BaseException) -> str:
    if isinstance(error, OSError) and error.filename is not None and error.strerror:
        return f"{error.filename}: {error.strerror}"
    return " ".join(str(error).split()) or type(error).__name__
