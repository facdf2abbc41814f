"""What the commands share: SCENARIO resolution, argument types, output files."""

from __future__ import annotations

import argparse
import json
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from fsapio._atomic import atomic_open
from fsapio._fsapio import InvalidArgumentError
from fsapio._limits import MAX_SEED
from fsapio._uninterrupted import uninterrupted
from fsapio.runs import CONTROLLER_NAMES
from fsapio.scenario import SCENARIO_NAMES, Scenario
from fsapio.scenario_file import load_scenario

#: The figure formats of ``--format``.
FIGURE_FORMATS: tuple[str, ...] = ("png", "svg")


def non_negative_int(text: str) -> int:
    """argparse type: a whole number ≥ 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= 0; got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0; got {value}")
    return value


def seed_int(text: str) -> int:
    """argparse type: a seed, a whole number in [0, 2**64 - 1]."""
    value = non_negative_int(text)
    if value > MAX_SEED:
        raise argparse.ArgumentTypeError(
            f"must be in [0, 2**64 - 1 = {MAX_SEED}] (seeds are unsigned 64-bit); got {value}"
        )
    return value


def output_folder(text: str) -> Path:
    """argparse type: the name of a result folder (not empty, not the current directory,
    not a parent ``..`` or the root, which a replacing rename must never move)."""
    if not text.strip() or Path(text).name in ("", ".", ".."):
        raise argparse.ArgumentTypeError(
            f"expected a folder name; got {text!r} (the current directory is never a result folder)"
        )
    return Path(text)


def add_out_arguments(parser: argparse.ArgumentParser, default: str) -> None:
    """``--out DIR`` and ``--overwrite``."""
    parser.add_argument(
        "--out",
        type=output_folder,
        metavar="DIR",
        help=f"output folder (default {default}); written whole or not at all",
    )
    parser.add_argument(
        "--overwrite",
        action="store_true",
        help="replace DIR when it already holds files (default: refuse)",
    )


def positive_int(text: str) -> int:
    """argparse type: a whole number ≥ 1."""
    value = non_negative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1; got {value}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number; got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be finite and > 0; got {text}")
    return value


def controller_name(text: str) -> str:
    """argparse type: one of [`fsapio.CONTROLLER_NAMES`][fsapio.CONTROLLER_NAMES]."""
    if text not in CONTROLLER_NAMES:
        raise argparse.ArgumentTypeError(
            f"unknown controller {text!r}; the controllers are {', '.join(CONTROLLER_NAMES)}"
        )
    return text


def figure_format(text: str) -> str:
    """argparse type: ``png`` or ``svg``."""
    if text not in FIGURE_FORMATS:
        raise argparse.ArgumentTypeError(f"expected png or svg; got {text!r}")
    return text


def add_format_argument(parser: argparse.ArgumentParser) -> None:
    """``--format png|svg``."""
    parser.add_argument(
        "--format",
        type=figure_format,
        default="png",
        metavar="png|svg",
        help="figure format (default png)",
    )


def add_scenario_argument(parser: argparse.ArgumentParser) -> None:
    """The positional SCENARIO."""
    parser.add_argument(
        "scenario",
        metavar="SCENARIO",
        help=f"a built-in scenario ({', '.join(SCENARIO_NAMES)}) or a scenario file (.toml)",
    )


def resolve_scenario(spec: str, seed: int) -> tuple[Scenario, bool]:
    """``(scenario, built_in)``: a built-in name is built with ``seed`` (its Monte-Carlo
    instance); anything else is read as a scenario file (whose geometry is fixed)."""
    if spec in SCENARIO_NAMES:
        return Scenario.named(spec, seed=seed), True
    path = Path(spec)
    if not path.exists() and path.suffix.lower() != ".toml":
        raise InvalidArgumentError(
            f"unknown scenario {spec!r}: neither a built-in ({', '.join(SCENARIO_NAMES)}) "
            "nor an existing file"
        )
    return load_scenario(path), False


def slug(text: str) -> str:
    """``text`` made safe as a file name (letters, digits, ``.``, ``_``, ``-``)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._") or "scenario"


def json_ready(value: Any) -> Any:
    """Non-finite floats become ``null`` (JSON has no NaN or infinity)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value


def write_json(path: Path, data: Any) -> Path:
    """Writes ``data`` as indented JSON, atomically (floats round-trip exactly)."""
    with atomic_open(path) as handle:
        handle.write(json.dumps(json_ready(data), indent=2, allow_nan=False) + "\n")
    return path


def write_text(path: Path, text: str) -> Path:
    """Writes ``text`` atomically."""
    with atomic_open(path) as handle:
        handle.write(text)
    return path


def format_value(value: float) -> str:
    """A metric for the terminal: 4 significant digits, integers as integers."""
    if not math.isfinite(value):
        return str(value)
    if value == int(value) and abs(value) < 1e12:
        return str(int(value))
    return f"{value:.4g}"


def plots_module() -> Any:
    """``fsapio.figures.plots``, imported only when figures are written (matplotlib is slow
    to import)."""
    with uninterrupted():  # see fsapio._uninterrupted: a cut import can abort at exit
        import fsapio.figures.plots

    return fsapio.figures.plots
