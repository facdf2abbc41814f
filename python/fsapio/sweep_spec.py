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
    swarm.n = [5, 10]

    # ... or instead of [grid], explicit points:
    # [[points]]
    # apf.k_r = 10.0

Names are dotted: a scenario parameter (:data:`fsapio.PARAMETER_NAMES`, applied with
:meth:`Scenario.with_parameters`) or a construction option of a built-in scenario
(:data:`SCENARIO_OPTIONS`). Every problem is a :class:`fsapio.ConfigError` naming the
file and the key, e.g. ``sweep.toml: grid.apf.k_x: unknown parameter (known: ...)``.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from fsapio._config_error import ConfigError
from fsapio.scenario import PARAMETER_NAMES, SCENARIO_NAMES, Scenario
from fsapio.simulation import CONTROLLER_NAMES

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

_KEYS = ("scenario", "controllers", "seeds", "metrics", "plot", "frame", "description")
_TABLES = ("fixed", "grid", "points")
_FRAMES = ("point", "run")
_DEFAULT_PLOT = ("conflicts", "min_separation", "arrival_time", "safety_score")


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


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"apf": {"k_r": [..]}}`` (TOML's dotted keys) → ``{"apf.k_r": [..]}``."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(_flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _describe(value: object) -> str:
    return json.dumps(value) if isinstance(value, (str, bool)) else repr(value)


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
        return _Validator(str(file), base_dir or Path.cwd()).spec(data)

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
                "bool" if isinstance(value, bool) else "int" if isinstance(value, int) else "float"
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


class _Validator:
    def __init__(self, file: str, base_dir: Path) -> None:
        self.file = file
        self.base_dir = base_dir
        self._base: Scenario | None = None

    def error(self, key: str | None, problem: str) -> ConfigError:
        return ConfigError(self.file, key, problem)

    def spec(self, data: Mapping[str, Any]) -> SweepSpec:
        if not isinstance(data, Mapping):
            raise self.error(None, "expected a table of keys")
        for key in data:
            if key not in _KEYS + _TABLES:
                raise self.error(str(key), f"unknown key (known: {', '.join(_KEYS + _TABLES)})")
        scenario, scenario_data = self.scenario(data.get("scenario"))
        self.name = scenario if scenario_data is None else None
        self.scenario_data = scenario_data
        controllers = self.controllers(data.get("controllers"))
        seeds = self.seeds(data.get("seeds", 1))
        fixed = self.fixed(data.get("fixed", {}))
        if "grid" in data and "points" in data:
            raise self.error("points", "give either [grid] or [[points]], not both")
        if "points" in data:
            swept, points = self.point_list(data["points"], fixed)
        else:
            swept, points = self.grid(data.get("grid", {}), fixed)
        metrics = self.metrics(data.get("metrics", "all"))
        plot = self.plot(data.get("plot"), metrics, "metrics" in data)
        frame = data.get("frame", "point")
        if frame not in _FRAMES:
            raise self.error(
                "frame", f"expected one of {', '.join(_FRAMES)}; got {_describe(frame)}"
            )
        description = data.get("description", "")
        if not isinstance(description, str):
            raise self.error("description", "expected a string")
        spec = SweepSpec(
            scenario=scenario,
            controllers=controllers,
            seeds=seeds,
            fixed=fixed,
            swept=swept,
            points=points,
            metrics=metrics,
            plot=plot,
            frame=frame,
            description=description,
            file=self.file,
            scenario_data=scenario_data,
        )
        self.check_points(spec, "points" in data)
        return spec

    # -------------------------------------------------------------------- scenario
    def scenario(self, value: object) -> tuple[str, dict[str, Any] | None]:
        known = ", ".join(SCENARIO_NAMES)
        if value is None:
            raise self.error(
                "scenario", f"required: a built-in name ({known}) or a scenario file's path"
            )
        if not isinstance(value, str):
            raise self.error("scenario", f"expected a string; got {_describe(value)}")
        if value in SCENARIO_NAMES:
            return value, None
        path = Path(value)
        if path.suffix != ".toml":
            raise self.error(
                "scenario",
                f"unknown scenario {_describe(value)} (built-in: {known}; "
                "or the path of a scenario .toml file)",
            )
        resolved = path if path.is_absolute() else self.base_dir / path
        if not resolved.is_file():
            raise self.error("scenario", f"no such scenario file: {resolved}")
        try:
            from fsapio.scenario_file import load_scenario  # written separately (issue 6)
        except ImportError:
            raise self.error(
                "scenario", "scenario files need fsapio.scenario_file, missing from this build"
            ) from None
        return value, load_scenario(resolved).to_dict()

    # ------------------------------------------------------------------ simple keys
    def controllers(self, value: object) -> tuple[str, ...]:
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list) or not value:
            raise self.error("controllers", "expected a non-empty list of controller names")
        for k, name in enumerate(value):
            if name not in CONTROLLER_NAMES:
                raise self.error(
                    f"controllers[{k}]",
                    f"unknown controller {_describe(name)} (known: {', '.join(CONTROLLER_NAMES)})",
                )
            if name in value[:k]:
                raise self.error(f"controllers[{k}]", f"{_describe(name)} is listed twice")
        return tuple(value)

    def seeds(self, value: object) -> tuple[int, ...]:
        problem = "expected a positive integer (seeds 0..n-1) or a list of distinct integers >= 0"
        if isinstance(value, int) and not isinstance(value, bool):
            if value < 1:
                raise self.error("seeds", f"{problem}; got {value}")
            return tuple(range(value))
        if not isinstance(value, list) or not value:
            raise self.error("seeds", f"{problem}; got {_describe(value)}")
        for k, seed in enumerate(value):
            if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
                raise self.error(f"seeds[{k}]", f"expected an integer >= 0; got {_describe(seed)}")
            if seed in value[:k]:
                raise self.error(f"seeds[{k}]", f"seed {seed} is listed twice")
        return tuple(value)

    def metrics(self, value: object) -> tuple[str, ...]:
        known = metric_names()
        if value == "all":
            return known
        if not isinstance(value, list) or not value:
            raise self.error("metrics", 'expected "all" or a non-empty list of metric names')
        for k, name in enumerate(value):
            if name not in known:
                raise self.error(
                    f"metrics[{k}]", f"unknown metric {_describe(name)} (known: {', '.join(known)})"
                )
            if name in value[:k]:
                raise self.error(f"metrics[{k}]", f"{_describe(name)} is listed twice")
        return tuple(value)

    def plot(self, value: object, metrics: tuple[str, ...], chosen: bool) -> tuple[str, ...]:
        if value is None:
            return (
                metrics
                if chosen and len(metrics) <= 4
                else tuple(m for m in _DEFAULT_PLOT if m in metrics)
            )
        if not isinstance(value, list):
            raise self.error("plot", "expected a list of kept metric names")
        for k, name in enumerate(value):
            if name not in metrics:
                raise self.error(
                    f"plot[{k}]",
                    f"{_describe(name)} is not a kept metric (kept: {', '.join(metrics)})",
                )
        return tuple(dict.fromkeys(value))

    # ------------------------------------------------------------------ names, values
    def known_names(self) -> str:
        return ", ".join((*PARAMETER_NAMES, *SCENARIO_OPTIONS))

    def check_name(self, name: str, key: str) -> None:
        if name in PARAMETER_NAMES:
            return
        option = SCENARIO_OPTIONS.get(name)
        if option is None:
            raise self.error(key, f"unknown parameter (known: {self.known_names()})")
        if self.name is None:
            raise self.error(
                key,
                "scenario options apply to built-in scenarios only; set it in the scenario file",
            )
        if self.name not in option.scenarios:
            own = [n for n, o in SCENARIO_OPTIONS.items() if self.name in o.scenarios]
            raise self.error(
                key,
                f"the {self.name} scenario has no option {name} "
                f"(its options: {', '.join(own) or 'none'})",
            )

    def value(self, name: str, value: object, key: str) -> Any:
        """Type-checks and normalises one value; checks it alone against the scenario."""
        if name == "safety.per_snapshot":
            if not isinstance(value, bool):
                raise self.error(key, f"expected true or false; got {_describe(value)}")
            normal: Any = value
        elif name == "safety.max_neighbors" or (
            name in SCENARIO_OPTIONS and SCENARIO_OPTIONS[name].kind is int
        ):
            if not _is_number(value) or float(value) != int(value):
                raise self.error(key, f"expected an integer; got {_describe(value)}")
            normal = int(value)
        else:
            if not _is_number(value) or not math.isfinite(value):
                raise self.error(key, f"expected a finite number; got {_describe(value)}")
            normal = float(value)
        option = SCENARIO_OPTIONS.get(name)
        if option is not None:
            low_ok = normal > option.minimum if option.strict else normal >= option.minimum
            if not low_ok:
                relation = ">" if option.strict else ">="
                raise self.error(key, f"must be {relation} {option.minimum:g}; got {normal!r}")
        else:
            try:
                self.base().with_parameters({name: normal})
            except (ValueError, TypeError) as err:
                raise self.error(key, str(err)) from None
        return normal

    def base(self) -> Scenario:
        if self._base is None:
            if self.scenario_data is not None:
                self._base = Scenario.from_dict(self.scenario_data)
            else:
                self._base = Scenario.named(self.name)
        return self._base

    def fixed(self, table: object) -> dict[str, Any]:
        if not isinstance(table, Mapping):
            raise self.error("fixed", "expected a table of dotted names and values")
        out = {}
        for name, value in _flatten(table).items():
            key = f"fixed.{name}"
            self.check_name(name, key)
            out[name] = self.value(name, value, key)
        self.check_exclusive(out, "fixed")
        return out

    def check_exclusive(self, names: Mapping[str, Any], where: str) -> None:
        if "world.n_obstacles" in names and "world.obstacle_density" in names:
            raise self.error(
                f"{where}.world.obstacle_density",
                "give world.n_obstacles or world.obstacle_density, not both",
            )

    def grid(
        self, table: object, fixed: Mapping[str, Any]
    ) -> tuple[tuple[str, ...], tuple[dict[str, Any], ...]]:
        if not isinstance(table, Mapping):
            raise self.error("grid", "expected a table of dotted names and lists of values")
        axes: dict[str, list[Any]] = {}
        for name, values in _flatten(table).items():
            key = f"grid.{name}"
            self.check_name(name, key)
            if name in fixed:
                raise self.error(key, "also set in [fixed]")
            if not isinstance(values, list) or not values:
                raise self.error(
                    key, f"expected a non-empty list of values; got {_describe(values)}"
                )
            normal = [self.value(name, v, f"{key}[{k}]") for k, v in enumerate(values)]
            for k, v in enumerate(normal):
                if v in normal[:k]:
                    raise self.error(f"{key}[{k}]", f"repeats {v!r}")
            axes[name] = normal
        self.check_exclusive({**fixed, **axes}, "grid")
        names = tuple(axes)
        points = tuple(
            dict(zip(names, combo, strict=True)) for combo in itertools.product(*axes.values())
        )
        return names, points

    def point_list(
        self, value: object, fixed: Mapping[str, Any]
    ) -> tuple[tuple[str, ...], tuple[dict[str, Any], ...]]:
        if not isinstance(value, list) or not value:
            raise self.error("points", "expected a non-empty list of tables ([[points]])")
        points: list[dict[str, Any]] = []
        names: tuple[str, ...] = ()
        for k, table in enumerate(value):
            if not isinstance(table, Mapping):
                raise self.error(f"points[{k}]", "expected a table of dotted names and values")
            point = {}
            for name, v in _flatten(table).items():
                key = f"points[{k}].{name}"
                self.check_name(name, key)
                if name in fixed:
                    raise self.error(key, "also set in [fixed]")
                point[name] = self.value(name, v, key)
            if k == 0:
                names = tuple(point)
            elif set(point) != set(names):
                raise self.error(
                    f"points[{k}]",
                    f"sets {', '.join(sorted(point)) or 'nothing'}; every point must set the "
                    f"same names as points[0] ({', '.join(sorted(names)) or 'nothing'})",
                )
            point = {name: point[name] for name in names}
            if point in points:
                raise self.error(f"points[{k}]", f"repeats points[{points.index(point)}]")
            self.check_exclusive({**fixed, **point}, f"points[{k}]")
            points.append(point)
        return names, tuple(points)

    def check_points(self, spec: SweepSpec, listed: bool) -> None:
        """Builds every point's scenario once: catches combinations that are invalid
        together (``safety.theta1`` above ``safety.theta2``, ...)."""
        for p, point in enumerate(spec.points):
            try:
                build_scenario(spec.scenario_ref(), {**spec.fixed, **point}, spec.seeds[0])
            except (ValueError, TypeError) as err:
                if listed:
                    raise self.error(f"points[{p}]", str(err)) from None
                where = ", ".join(f"{k} = {v!r}" for k, v in point.items())
                raise self.error("grid", f"at {where}: {err}") from None


# ------------------------------------------------------------------------ scenarios
def build_scenario(
    ref: tuple[str, Any], values: Mapping[str, Any], seed: int, nominal: bool = False
) -> Scenario:
    """The scenario of one run: a built-in one built with ``seed`` and the values'
    construction options (``nominal``: perturbations off, as :func:`fsapio.compare`
    fits its frame), or the scenario file's; then the values' parameters applied."""
    from fsapio.comparison import _NOMINAL

    kind, what = ref
    parameters = {k: v for k, v in values.items() if k in PARAMETER_NAMES}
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
