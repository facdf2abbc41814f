"""Scenario files: a [`Scenario`][fsapio.Scenario] described in TOML instead of code.

The format is documented in ``docs/scenario-format.md``; parsing and validation live in
Rust (``fsapio-core``'s ``scenario/file/``), so a Rust embedder reads the same files.
Every problem in a file raises [`fsapio.ConfigError`][fsapio.ConfigError] naming the file, the key
(a dotted path with 0-based indices, e.g. ``drones[2].position``) and the problem.
[`dumps_scenario`][fsapio.scenario_file.dumps_scenario] writes every field, floats
shortest-round-trip, so ``loads_scenario(dumps_scenario(s)) == s`` exactly.

[`load_scenario`][fsapio.scenario_file.load_scenario] and
[`dumps_scenario`][fsapio.scenario_file.dumps_scenario] are
[`Scenario.load`][fsapio.Scenario.load] and [`Scenario.to_toml`][fsapio.Scenario.to_toml]
under the names of a file module.
"""

from __future__ import annotations

import os

from fsapio import _fsapio
from fsapio.scenario import Scenario

__all__ = ["dumps_scenario", "load_scenario", "loads_scenario"]


def loads_scenario(text: str, source: str = "<string>") -> Scenario:
    """The scenario described by the TOML ``text``.

    Parameters
    ----------
    text
        A scenario file's text.
    source
        Names it in errors.

    Returns
    -------
    Scenario
        The scenario.

    Raises
    ------
    ConfigError
        A problem in the text, naming ``source`` and the key.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str; got {type(text).__name__}")
    return Scenario._wrap(_fsapio.scenario_from_toml(text, str(source)))


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Reads a scenario file.

    Parameters
    ----------
    path
        The TOML file.

    Returns
    -------
    Scenario
        The scenario it describes.

    Raises
    ------
    ConfigError
        A problem in the file, or a file that cannot be read or decoded (UTF-8).
    """
    return Scenario.load(path)


def dumps_scenario(scenario: Scenario) -> str:
    """``scenario`` as a scenario file (TOML): every parameter with its unit as a comment,
    every drone, group and cylinder.

    Parameters
    ----------
    scenario
        The scenario.

    Returns
    -------
    str
        The TOML text ([`load_scenario`][fsapio.scenario_file.load_scenario] reads it back).

    Examples
    --------
    >>> import fsapio
    >>> from fsapio.scenario_file import dumps_scenario, loads_scenario
    >>> scenario = fsapio.Scenario.named("paper")
    >>> loads_scenario(dumps_scenario(scenario)) == scenario
    True
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    return scenario.to_toml()
