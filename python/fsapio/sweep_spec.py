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
    swarm.n = [5, 10]

    # ... or instead of [grid], explicit points:
    # [[points]]
    # apf.k_r = 10.0

Names are dotted: a scenario parameter (:data:`fsapio.PARAMETER_NAMES` and the named
choices :data:`fsapio.CHOICE_NAMES`, applied with
:meth:`Scenario.with_parameters`) or a construction option of a built-in scenario
(:data:`SCENARIO_OPTIONS`). Every problem is a :class:`fsapio.ConfigError` naming the
file and the key, e.g. ``sweep.toml: grid.apf.k_x: unknown parameter (known: ...)``.
"""

from __future__ import annotations

import hashlib
import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

from fsapio._config_error import ConfigError
from fsapio.scenario import CHOICE_NAMES, PARAMETER_NAMES, Scenario

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: Version of the normalised spec (``sweep.json``) and of the run ids derived from it.
SPEC_FORMAT = "fsapio.sweep/1"


@dataclass(frozen=True)
class _Option:
    keyword: str | None  # the constructor's keyword; None for a derived option
    kind: type  # int or float
    scenarios: tuple[str, ...]
    minimum: float  # smallest allowed value (inclusive unless strict)
    strict: bool
    doc: str


#: Construction options of the built-in scenarios, by dotted name: they change the
#: geometry (so they are given to :meth:`Scenario.named`), not a parameter.
SCENARIO_OPTIONS: dict[str, _Option] = {
    "swarm.n": _Option(
        "n", int, ("antipodal", "crossing", "forest", "corridor"), 1, False, "number of drones"
    ),
    "swarm.radius": _Option("radius", float, ("antipodal",), 0, True, "circle radius, m"),
    "swarm.noise": _Option("noise", float, ("antipodal",), 0, False, "start jitter scale"),
    "world.perturbation": _Option(
        "perturbation",
        float,
        ("paper", "crossing", "corridor"),
        0,
        False,
        "scale of the Monte-Carlo geometry shifts (0: nominal)",
    ),
    "world.gap": _Option("gap", float, ("corridor",), 0, True, "corridor width, m"),
    "world.n_obstacles": _Option("n_obstacles", int, ("forest",), 0, False, "cylinders"),
    "world.obstacle_density": _Option(
        None, float, ("forest",), 0, False, "cylinders per km² of the obstacle field"
    ),
}


def forest_area_km2(n: int) -> float:
    """Area of the forest scenario's obstacle field for ``n`` drones, km²: cylinders
    are drawn in x ∈ [300, 1700] m, |y| ≤ 20 n + 200 m (``scenario.rs``)."""
    return 1.4 * 2.0 * (20.0 * n + 200.0) / 1000.0


@lru_cache(maxsize=1)
def metric_names() -> tuple[str, ...]:
    """Every metric a run reports (the keys of ``SimResult.metrics``), sorted."""
    from fsapio.simulation import simulate

    probe = Scenario.antipodal(2, 10.0).with_parameters({"sim.duration": 0.2})
    return tuple(sorted(simulate(probe, "apf", record_every=10**6).metrics))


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
    """A validated sweep (build it with :meth:`from_dict` or :func:`load_sweep`).

    ``points`` holds only the swept names (``swept``); ``fixed`` the values shared by
    every run; ``metrics`` the kept metric names; ``plot`` those the summary plots;
    ``frame`` is ``"point"`` (one frozen safety frame per grid point, fitted on a
    plain-APF run of its nominal geometry, as :func:`fsapio.compare` does) or
    ``"run"`` (each run calibrated on its own scenario, :func:`fsapio.simulate`'s
    default)."""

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
        cls, data: Mapping[str, Any], file: str = "<sweep>", base_dir: Path | None = None
    ) -> SweepSpec:
        """Validates the content of a sweep file (as parsed TOML, or the same shape in
        Python); relative scenario paths are resolved against ``base_dir``."""
        from fsapio._sweep_validation import Validator

        return Validator(str(file), base_dir or Path.cwd()).spec(data)

    # ------------------------------------------------------------------- expansion
    @property
    def builtin(self) -> bool:
        """Whether the scenario is a built-in name (not a file)."""
        return self.scenario_data is None

    def runs(self) -> list[Run]:
        """Every run, in order: points, then controllers, then seeds."""
        out = []
        for p, point in enumerate(self.points):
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
        ``("data", scenario.to_dict())`` (workers need not see the scenario file)."""
        if self.scenario_data is None:
            return ("builtin", self.scenario)
        return ("data", self.scenario_data)

    def scenario_identity(self) -> str:
        """The scenario's name, or a hash of a scenario file's content."""
        return self._scenario_identity

    @cached_property
    def _scenario_identity(self) -> str:
        if self.scenario_data is None:
            return self.scenario
        return "file:" + _digest(self.scenario_data)

    def run_id(self, values: Mapping[str, Any], controller: str, seed: int) -> str:
        """The stable id of one run (16 hex digits)."""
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
        """The normalised spec (JSON-ready); its hash identifies the sweep."""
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
        """A hash of :meth:`to_dict`: equal for two files that describe the same sweep
        (comments, layout and key order do not matter)."""
        return _digest(self.to_dict())

    def columns(self) -> list[tuple[str, str]]:
        """The result columns and their types (``"str"``, ``"int"``, ``"float"``,
        ``"bool"``), in order."""
        values = {**self.fixed, **(self.points[0] if self.points else {})}
        cols = [("run_id", "str"), ("point", "int"), ("controller", "str"), ("seed", "int")]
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


def load_sweep(path: str | Path) -> SweepSpec:
    """Reads and validates a sweep file (TOML)."""
    path = Path(path)
    label = str(path)
    try:
        with open(path, "rb") as handle:
            data = tomllib.load(handle)
    except FileNotFoundError:
        raise ConfigError(label, None, "no such file") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(label, None, f"invalid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ConfigError(label, None, f"not UTF-8 text: {err}") from None
    return SweepSpec.from_dict(data, label, path.resolve().parent)


# ------------------------------------------------------------------------ scenarios
def build_scenario(
    ref: tuple[str, Any], values: Mapping[str, Any], seed: int, nominal: bool = False
) -> Scenario:
    """The scenario of one run: a built-in one built with ``seed`` and the values'
    construction options (``nominal``: perturbations off, as :func:`fsapio.compare`
    fits its frame), or the scenario file's; then the values' parameters applied."""
    from fsapio.comparison import _NOMINAL

    kind, what = ref
    parameters = {k: v for k, v in values.items() if k in PARAMETER_NAMES or k in CHOICE_NAMES}
    if kind == "builtin":
        options: dict[str, Any] = {}
        for name, value in values.items():
            option = SCENARIO_OPTIONS.get(name)
            if option is None:
                continue
            if option.keyword is None:  # world.obstacle_density
                n = int(values.get("swarm.n", 10))
                options["n_obstacles"] = round(value * forest_area_km2(n))
            else:
                options[option.keyword] = value
        if nominal:
            options.update(_NOMINAL.get(what, {}))
        scenario = Scenario.named(what, seed=seed, **options)
    else:
        scenario = Scenario.from_dict(what)
    return scenario.with_parameters(parameters) if parameters else scenario


def describe_options() -> list[tuple[str, str, Sequence[str]]]:
    """(dotted name, meaning, scenarios) of every construction option, for the docs."""
    return [(name, o.doc, o.scenarios) for name, o in SCENARIO_OPTIONS.items()]
