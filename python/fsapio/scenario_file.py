"""Scenario files: a [`Scenario`][fsapio.Scenario] described in TOML instead of code.

The format is documented in ``docs/scenario-format.md``; parsing and validation live in
Rust (``fsapio-core``'s ``scenario/file/``), so a Rust embedder reads the same files.
Every problem in a file raises [`fsapio.ConfigError`][fsapio.ConfigError] naming the file, the key
(a dotted path with 0-based indices, e.g. ``drones[2].position``) and the problem.
[`dumps_scenario`][fsapio.scenario_file.dumps_scenario] writes every field, floats
shortest-round-trip, so ``loads_scenario(dumps_scenario(s)) == s`` exactly.

The functions are defined beside [`Scenario`][fsapio.Scenario] (``Scenario.load`` and
``Scenario.to_toml`` call them); this module is their documented home.
"""

from fsapio.scenario import dumps_scenario, load_scenario, loads_scenario

__all__ = ["dumps_scenario", "load_scenario", "loads_scenario"]
