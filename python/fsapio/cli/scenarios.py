"""``fsapio scenarios`` (the built-in scenarios, one line each) and ``fsapio show``
(a scenario with every parameter resolved, as a scenario file on standard output)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from fsapio.cli._common import add_scenario_argument, resolve_scenario, seed_int
from fsapio.scenario import SCENARIO_NAMES, Scenario

#: One line per built-in scenario (geometry in fsapio-core's scenario/builtin.rs).
DESCRIPTIONS: dict[str, str] = {
    "paper": "the paper's case: a V of 5 through two gates and a splitting cylinder, "
    "3 drones head-on (8 drones, 5 cylinders, 200 s)",
    "antipodal": "10 drones on a 200 m circle fly to the opposite points (the ORCA benchmark)",
    "crossing": "two V formations of 5 meet head-on, 10 m lateral offset",
    "forest": "10 drones abreast cross 40 random cylinders (260 s)",
    "corridor": "a V of 5 through a 200 m corridor between two rows of cylinders",
}


def register(subparsers: Any) -> None:
    """Adds ``scenarios`` and ``show``."""
    listing = subparsers.add_parser(
        "scenarios",
        help="list the built-in scenarios",
        description="List the built-in scenarios, one line each: name, drones, "
        "cylinders, description.",
    )
    listing.set_defaults(func=handle_scenarios)
    show = subparsers.add_parser(
        "show",
        help="print a scenario's resolved parameters as a scenario file (TOML)",
        description="Print a scenario with every parameter resolved, as a scenario file: "
        "`fsapio show paper > my.toml` then `fsapio run my.toml` reproduces "
        "`fsapio run paper` exactly.",
    )
    add_scenario_argument(show)
    show.add_argument(
        "--seed",
        type=seed_int,
        default=0,
        metavar="S",
        help="the built-in scenario's Monte-Carlo instance (default 0)",
    )
    show.set_defaults(func=handle_show)


def handle_scenarios(args: argparse.Namespace) -> int:
    """Runs ``fsapio scenarios``."""
    width = max(len(name) for name in SCENARIO_NAMES)
    for name in SCENARIO_NAMES:
        s = Scenario.named(name)
        counts = f"{s.n_drones:>3} drones {len(s.obstacles):>3} cylinders"
        print(f"{name:<{width}}  {counts}  {DESCRIPTIONS.get(name, '')}".rstrip())
    return 0


def handle_show(args: argparse.Namespace) -> int:
    """Runs ``fsapio show``."""
    scenario, _ = resolve_scenario(args.scenario, args.seed)
    sys.stdout.write(scenario.to_toml())
    sys.stdout.flush()
    return 0
