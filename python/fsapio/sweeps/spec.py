"""Sweep files: what a parameter sweep runs, read from TOML and validated.

A sweep is every combination of (grid point, controller, seed); each such *run* flies
one simulation and keeps its metrics. The file (``docs/sweeps.md``)::

    scenario = "paper"              # a built-in name, or a scenario .toml (relative path)
    controllers = ["apf", "fsa-apf"]
    seeds = 5                       # seeds 0..4, or an explicit list [0, 7, 9]
    metrics = ["conflicts", "min_separation"]   # default: every metric
    plot = ["conflicts"]            # metrics plotted by the summary

    [fixed]                         # the same value in every run
    sim.duration = 60.0

    [grid]                          # the Cartesian product of these lists ...
    apf.k_r = [10.0, 15.0, 20.0]
    apf.field = ["paper"]           # a named choice (fsapio.CHOICE_NAMES): strings
    optimiser.cost = ["ranked", "score"]  # a named choice (fsapio.CHOICE_NAMES): strings
    swarm.n = [5, 10]

    # ... or instead of [grid], explicit points:
    # [[points]]
    # apf.k_r = 10.0

Names are dotted: a scenario parameter ([`fsapio.PARAMETER_NAMES`][fsapio.PARAMETER_NAMES] and the
named choices [`fsapio.CHOICE_NAMES`][fsapio.CHOICE_NAMES], applied with
[`Scenario.with_parameters`][fsapio.Scenario.with_parameters]) or a construction option of a
built-in scenario (``SCENARIO_OPTIONS``). Every problem is a
[`fsapio.ConfigError`][fsapio.ConfigError] naming the file and the key, e.g. ``sweep.toml:
grid.apf.k_x: unknown parameter (known: ...)``.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

from fsapio.sweeps.load import read_sweep_file, validate_sweep

#: Version of the normalised spec (``sweep.json``) and of the run ids derived from it.
SPEC_FORMAT = "fsapio.sweep/1"


@dataclass(frozen=True)
class Run:
    """One run of a sweep: ``values`` (fixed and swept, by dotted name) at grid point
    ``point``, flown by ``controller`` with ``seed``. ``run_id`` is stable: a hash of
    the scenario, the values, the controller, the seed and the frame mode."""

    run_id: str
    index: int
    point: int
    controller: str
    seed: int
    values: dict[str, Any]


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep (build it with [`from_dict`][fsapio.SweepSpec.from_dict] or
    [`load_sweep`][fsapio.load_sweep]).

    Parameters
    ----------
    scenario
        A built-in scenario name or a scenario file.
    controllers
        The controllers flown.
    seeds
        The seeds flown at every point.
    fixed
        The values shared by every run.
    swept
        The swept names.
    points
        The grid points; each holds only the swept names.
    metrics
        The kept metric names.
    plot
        The metrics the summary plots.
    frame
        ``"point"`` (one frozen safety frame per grid point, the default frame of its
        nominal geometry, as [`fsapio.compare`][fsapio.compare] picks it) or ``"run"`` (each run's
        own default frame, as [`fsapio.simulate`][fsapio.simulate] picks it).
    description
        Free text.
    file
        The sweep file's name (in errors).
    scenario_data
        For a scenario file: the loaded scenario's ``to_dict()`` (shipped to workers).
    """

    scenario: str
    controllers: tuple[str, ...]
    seeds: tuple[int, ...]
    fixed: dict[str, Any]
    swept: tuple[str, ...]
    points: tuple[dict[str, Any], ...]
    metrics: tuple[str, ...]
    plot: tuple[str, ...]
    frame: str = "point"
    description: str = ""
    file: str = "<sweep>"
    #: For a scenario file: the loaded scenario's ``to_dict()`` (shipped to workers).
    scenario_data: dict[str, Any] | None = field(default=None, compare=False, repr=False)

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_dict(
        cls,
        data: Mapping[str, Any],
        file: str = "<sweep>",
        base_dir: Path | None = None,
        quiet: bool = True,
    ) -> SweepSpec:
        """Validates the content of a sweep file (as parsed TOML, or the same shape in Python).

        A sweep is at most ``fsapio._limits.MAX_SWEEP_RUNS`` runs (checked before the grid is
        expanded).

        Parameters
        ----------
        data
            The file's content.
        file
            Names it in errors.
        base_dir
            Relative scenario paths are resolved against it.
        quiet
            ``False`` shows a progress bar while the points of a large grid are checked (each
            point's scenario is built once).

        Returns
        -------
        SweepSpec
            The validated sweep.

        Raises
        ------
        ConfigError
            A problem in ``data``, naming ``file`` and the key.
        """
        return cls(**validate_sweep(data, str(file), base_dir or Path.cwd(), quiet))

    # ------------------------------------------------------------------- expansion
    @property
    def builtin(self) -> bool:
        """Whether the scenario is a built-in name (not a file)."""
        return self.scenario_data is None

    def runs(self, bar: Any = None) -> list[Run]:
        """Every run, in order: points, then controllers, then seeds.

        Parameters
        ----------
        bar
            A progress bar advanced once per point, or None.

        Returns
        -------
        list of Run
            The runs.
        """
        out: list[Run] = []
        for p, point in enumerate(self.points):
            if bar is not None:
                bar.update()
            values = {**self.fixed, **point}
            for controller in self.controllers:
                for seed in self.seeds:
                    out.append(
                        Run(
                            self.run_id(values, controller, seed),
                            len(out),
                            p,
                            controller,
                            seed,
                            values,
                        )
                    )
        return out

    def scenario_ref(self) -> tuple[str, Any]:
        """What a worker needs to rebuild the scenario: ``("builtin", name)`` or
        ``("data", scenario.to_dict())`` (workers need not see the scenario file).

        Returns
        -------
        tuple
            ``(kind, value)``.
        """
        if self.scenario_data is None:
            return ("builtin", self.scenario)
        return ("data", self.scenario_data)

    def scenario_identity(self) -> str:
        """The scenario's name, or a hash of a scenario file's content.

        Returns
        -------
        str
            The name or the hash.
        """
        return self._scenario_identity

    @cached_property
    def _scenario_identity(self) -> str:
        if self.scenario_data is None:
            return self.scenario
        return "file:" + _digest(self.scenario_data)

    def run_id(self, values: Mapping[str, Any], controller: str, seed: int) -> str:
        """The stable id of one run (16 hex digits).

        Parameters
        ----------
        values
            The point's swept values.
        controller
            The controller.
        seed
            The seed.

        Returns
        -------
        str
            The id.
        """
        return _digest(
            {
                "format": SPEC_FORMAT,
                "scenario": self.scenario_identity(),
                "values": dict(values),
                "controller": controller,
                "seed": seed,
                "frame": self.frame,
            }
        )

    def to_dict(self) -> dict[str, Any]:
        """The normalised spec (JSON-ready); its hash identifies the sweep.

        Returns
        -------
        dict
            JSON-ready data.
        """
        return {
            "format": SPEC_FORMAT,
            "scenario": self.scenario,
            "scenario_identity": self.scenario_identity(),
            "controllers": list(self.controllers),
            "seeds": list(self.seeds),
            "fixed": dict(self.fixed),
            "swept": list(self.swept),
            "points": [dict(p) for p in self.points],
            "metrics": list(self.metrics),
            "plot": list(self.plot),
            "frame": self.frame,
        }

    def digest(self) -> str:
        """A hash of [`to_dict`][fsapio.SweepSpec.to_dict]: equal for two files that describe the
        same sweep (comments, layout and key order do not matter).

        Returns
        -------
        str
            Hex digits.
        """
        return _digest(self.to_dict())

    def columns(self) -> list[tuple[str, str]]:
        """The result columns and their types (``"str"``, ``"int"``, ``"uint"``,
        ``"float"``, ``"bool"``), in order. ``seed`` is ``"uint"`` (unsigned 64-bit,
        as the seeds of the native core) when a seed is beyond 2**63 - 1, which a
        signed 64-bit Parquet column cannot hold.

        Returns
        -------
        list of tuple
            ``(name, type)`` pairs.
        """
        values = {**self.fixed, **(self.points[0] if self.points else {})}
        seed_kind = "uint" if max(self.seeds, default=0) > 2**63 - 1 else "int"
        cols = [("run_id", "str"), ("point", "int"), ("controller", "str"), ("seed", seed_kind)]
        for name in [*self.fixed, *self.swept]:
            value = values[name]
            kind = (
                "str"
                if isinstance(value, str)
                else "bool"
                if isinstance(value, bool)
                else "int"
                if isinstance(value, int)
                else "float"
            )
            cols.append((name, kind))
        cols += [(m, "float") for m in self.metrics]
        cols += [("wall_time", "float"), ("worker", "str")]
        return cols

    def __len__(self) -> int:
        return len(self.points) * len(self.controllers) * len(self.seeds)


def _digest(data: Any) -> str:
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def load_sweep(path: str | os.PathLike[str], quiet: bool = True) -> SweepSpec:
    """Reads and validates a sweep file (TOML; a UTF-8 byte-order mark at its start, as
    spreadsheet programs and Windows editors write, is accepted as in scenario files).

    Parameters
    ----------
    path
        The file.
    quiet
        As for [`SweepSpec.from_dict`][fsapio.SweepSpec.from_dict].

    Returns
    -------
    SweepSpec
        The validated sweep.

    Raises
    ------
    ConfigError
        A problem in the file, naming the key.
    """
    data, label, base_dir = read_sweep_file(path)
    return SweepSpec.from_dict(data, label, base_dir, quiet)
