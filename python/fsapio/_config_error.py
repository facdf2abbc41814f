"""The one error type of hand-written input files (scenario TOML, sweep TOML, flight
logs): it names the file, the key and the problem, so that the command line can print
it on one line and exit with status 2."""

from __future__ import annotations


class ConfigError(ValueError):
    """A problem in an input file. ``str(err)`` is ``"FILE: KEY: PROBLEM"`` (``KEY`` is a
    dotted path such as ``drones.positions[2]``, or omitted when the problem concerns the
    whole file)."""

    def __init__(self, file: str, key: str | None, problem: str) -> None:
        self.file = str(file)
        self.key = key
        self.problem = problem
        where = f"{self.file}: {key}" if key else self.file
        super().__init__(f"{where}: {problem}")
