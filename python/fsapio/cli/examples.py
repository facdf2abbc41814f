"""``fsapio examples DIR``: writes the example files that ship with the package — two
scenario files, a sweep file and a synthetic flight log — so that the tour's commands
run from an installed wheel, with no source checkout.

``DIR`` gets the layout the tour uses::

    DIR/scenarios/paper.toml       # written by `fsapio show paper`
    DIR/scenarios/custom.toml      # a hand-written V formation and two crossers
    DIR/sweep.toml                 # a parameter sweep of the paper scenario
    DIR/flight-logs/crossing.csv   # a synthetic log for `fsapio score`

``DIR`` appears whole or not at all (``fsapio._result_dir``, with its
``manifest.json``) and a folder that already holds files is refused without
``--overwrite``.
"""

from __future__ import annotations

import argparse
import shutil
from importlib import resources
from importlib.abc import Traversable
from pathlib import Path
from typing import Any

from fsapio._result_dir import result_folder

#: The shipped files, relative to ``DIR`` (and to the package's ``_examples`` folder).
EXAMPLE_FILES: tuple[str, ...] = (
    "scenarios/paper.toml",
    "scenarios/custom.toml",
    "sweep.toml",
    "flight-logs/crossing.csv",
)


def example_file(name: str) -> Traversable:
    """The shipped example ``name`` (one of ``EXAMPLE_FILES``)."""
    if name not in EXAMPLE_FILES:
        raise ValueError(f"name: no example {name!r}; the examples are {', '.join(EXAMPLE_FILES)}")
    return resources.files("fsapio").joinpath("_examples", *name.split("/"))


def register(subparsers: Any) -> None:
    """Adds ``examples``."""
    parser = subparsers.add_parser(
        "examples",
        help="write the example scenario, sweep and flight-log files into a folder",
        description="Write the example files that ship with fsapio into DIR: "
        + ", ".join(f"DIR/{name}" for name in EXAMPLE_FILES)
        + ". DIR appears whole or not at all; a folder holding files is refused "
        "without --overwrite.",
    )
    parser.add_argument("out", metavar="DIR", help="the folder to write")
    parser.add_argument(
        "--overwrite", action="store_true", help="replace DIR if it already holds files"
    )
    parser.set_defaults(func=handle_examples)


def handle_examples(args: argparse.Namespace) -> int:
    """Runs ``fsapio examples``."""
    out = Path(args.out)
    with result_folder(out, {"command": "examples"}, args.overwrite, "DIR") as folder:
        for name in EXAMPLE_FILES:
            target = folder.joinpath(*name.split("/"))
            target.parent.mkdir(parents=True, exist_ok=True)
            with example_file(name).open("rb") as source, target.open("wb") as sink:
                shutil.copyfileobj(source, sink)
    for name in EXAMPLE_FILES:
        print(out / name)
    return 0
