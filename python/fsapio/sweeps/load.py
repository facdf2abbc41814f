"""Reading and validation of sweep files ([`fsapio.load_sweep`][fsapio.load_sweep],
[`fsapio.SweepSpec.from_dict`][fsapio.SweepSpec.from_dict]): every problem is a
[`fsapio.ConfigError`][fsapio.ConfigError] naming the file and the key. ``validate_sweep`` returns
the checked fields of a [`SweepSpec`][fsapio.SweepSpec], which builds itself from them."""

from __future__ import annotations

import itertools
import json
import math
import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeGuard

from fsapio._fsapio import ConfigError
from fsapio._limits import MAX_SEED, MAX_SWEEP_RUNS
from fsapio.runs import CONTROLLER_NAMES
from fsapio.scenario import (
    CHOICE_NAMES,
    PARAMETER_NAMES,
    PARAMETERS,
    SCENARIO_NAMES,
    Scenario,
)
from fsapio.scenario_file import load_scenario
from fsapio.sweeps.options import COUNT_LIMITS, SCENARIO_OPTIONS, build_scenario, metric_names

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

_KEYS = ("scenario", "controllers", "seeds", "metrics", "plot", "frame", "description")
_TABLES = ("fixed", "grid", "points")
_FRAMES = ("point", "run")
_DEFAULT_PLOT = ("conflicts", "min_separation", "arrival_time", "safety_score")
#: Grids of at least this many points show a progress bar while they are checked
#: (about 60 µs a point: 10 000 points take half a second).
_PROGRESS_POINTS = 10_000


def read_sweep_file(path: str | os.PathLike[str]) -> tuple[dict[str, Any], str, Path]:
    """A sweep file's parsed TOML, its label for errors and the directory relative
    scenario paths are resolved against."""
    path = Path(path)
    label = str(path)
    try:
        with open(path, "rb") as handle:
            raw = handle.read()
        # A UTF-8 byte-order mark (spreadsheet programs, Windows editors) is accepted,
        # as in scenario files.
        data = tomllib.loads(raw.decode("utf-8").removeprefix("\ufeff"))
    except FileNotFoundError:
        raise ConfigError(label, None, "no such file") from None
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(label, None, f"invalid TOML: {err}") from None
    except UnicodeDecodeError as err:
        raise ConfigError(label, None, f"not UTF-8 text: {err}") from None
    except OSError as err:  # a folder, no permission
        raise ConfigError(label, None, err.strerror or str(err)) from None
    return data, label, path.resolve().parent


def validate_sweep(
    data: Mapping[str, Any], file: str, base_dir: Path, quiet: bool = True
) -> dict[str, Any]:
    """The checked fields of the sweep described by ``data`` (the keyword arguments of
    [`SweepSpec`][fsapio.SweepSpec]); relative scenario paths resolved against ``base_dir``.
    At most ``MAX_SWEEP_RUNS`` runs, checked before the grid is
    expanded; ``quiet=False`` shows a progress bar while a large grid's points are
    checked."""
    return Validator(file, base_dir, quiet).fields(data)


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


def _is_number(value: object) -> TypeGuard[int | float]:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _describe(value: object) -> str:
    return json.dumps(value) if isinstance(value, (str, bool)) else repr(value)


class Validator:
    def __init__(self, file: str, base_dir: Path, quiet: bool = True) -> None:
        self.file = file
        self.base_dir = base_dir
        self.quiet = quiet
        self._base: Scenario | None = None

    def error(self, key: str | None, problem: str) -> ConfigError:
        return ConfigError(self.file, key, problem)

    def fields(self, data: Mapping[str, Any]) -> dict[str, Any]:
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
        self.runs_per_point = len(controllers) * len(seeds)
        self.n_seeds = len(seeds)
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
        ref = ("builtin", scenario) if scenario_data is None else ("data", scenario_data)
        self.check_points(ref, fixed, points, seeds[0], "points" in data)
        return {
            "scenario": scenario,
            "controllers": controllers,
            "seeds": seeds,
            "fixed": fixed,
            "swept": swept,
            "points": points,
            "metrics": metrics,
            "plot": plot,
            "frame": frame,
            "description": description,
            "file": self.file,
            "scenario_data": scenario_data,
        }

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
            if value > MAX_SWEEP_RUNS:
                raise self.error(
                    "seeds",
                    f"{value} seeds is beyond the limit of {MAX_SWEEP_RUNS} runs of a sweep "
                    "(every run is a task and a row held in memory); split the sweep",
                )
            return tuple(range(value))
        if not isinstance(value, list) or not value:
            raise self.error("seeds", f"{problem}; got {_describe(value)}")
        for k, seed in enumerate(value):
            if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed <= MAX_SEED:
                raise self.error(
                    f"seeds[{k}]",
                    f"expected an integer in [0, 2**64 - 1 = {MAX_SEED}]; got {_describe(seed)}",
                )
        seen: set[int] = set()
        for k, seed in enumerate(value):
            if seed in seen:
                raise self.error(f"seeds[{k}]", f"seed {seed} is listed twice")
            seen.add(seed)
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
        return ", ".join((*PARAMETER_NAMES, *CHOICE_NAMES, *SCENARIO_OPTIONS))

    def check_name(self, name: str, key: str) -> None:
        if name in PARAMETER_NAMES or name in CHOICE_NAMES:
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
        """Type-checks and normalises one value (by its parameter's kind, for a scenario
        parameter); checks it alone against the scenario."""
        parameter = PARAMETERS.get(name)
        kind = parameter.kind if parameter is not None else None
        if parameter is not None and kind == "choice":
            allowed = parameter.values
            if not isinstance(value, str):
                raise self.error(
                    key, f"expected a string, one of {', '.join(allowed)}; got {_describe(value)}"
                )
            if value not in allowed:
                raise self.error(
                    key, f"unknown value {value!r}; the values are {', '.join(allowed)}"
                )
            normal: Any = value
        elif kind == "flag":
            if not isinstance(value, bool):
                raise self.error(key, f"expected true or false; got {_describe(value)}")
            normal = value
        elif kind == "count" or (name in SCENARIO_OPTIONS and SCENARIO_OPTIONS[name].kind is int):
            if not _is_number(value) or not math.isfinite(value) or float(value) != int(value):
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
            limit = COUNT_LIMITS.get(name)
            if limit is not None and normal > limit:
                raise self.error(
                    key,
                    f"{normal} is beyond the limit of {limit} for a sweep (each run builds "
                    "and flies the scenario; memory and time grow with it)",
                )
        else:
            try:
                self.base().with_parameters({name: normal})
            except (ValueError, TypeError) as err:
                # "apf.k_r must be …": the key already names the parameter.
                problem = str(err).removeprefix(f"{name}: ").removeprefix(f"{name} ")
                raise self.error(key, problem) from None
        return normal

    def base(self) -> Scenario:
        if self._base is None:
            if self.scenario_data is not None:
                self._base = Scenario.from_dict(self.scenario_data)
            elif self.name is not None:
                self._base = Scenario.named(self.name)
            else:  # pragma: no cover - fields() sets one of the two
                raise AssertionError("a sweep has a built-in name or a scenario file")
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
        size = math.prod(len(v) for v in axes.values())
        runs = size * self.runs_per_point
        if runs > MAX_SWEEP_RUNS:
            each = f"{self.runs_per_point} runs each (controllers × seeds)"
            if axes:
                shape = " × ".join(str(len(v)) for v in axes.values())
                key, what = "grid", f"{shape} = {size} points × {each}"
            else:
                key, what = "seeds", f"{self.runs_per_point // self.n_seeds} controllers × "
                what += f"{self.n_seeds} seeds"
            raise self.error(
                key,
                f"{what} = {runs} runs, beyond the limit of {MAX_SWEEP_RUNS} runs of a sweep "
                "(every run is a task and a row held in memory); split the sweep",
            )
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
        runs = len(value) * self.runs_per_point
        if runs > MAX_SWEEP_RUNS:
            raise self.error(
                "points",
                f"{len(value)} points × {self.runs_per_point} runs each (controllers × seeds) "
                f"= {runs} runs, beyond the limit of {MAX_SWEEP_RUNS} runs of a sweep (every "
                "run is a task and a row held in memory); split the sweep",
            )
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

    def check_points(
        self,
        ref: tuple[str, Any],
        fixed: Mapping[str, Any],
        points: tuple[dict[str, Any], ...],
        seed: int,
        listed: bool,
    ) -> None:
        """Builds every point's scenario once (``ref`` as
        [`SweepSpec.scenario_ref`][fsapio.SweepSpec.scenario_ref]): catches combinations that are
        invalid together (``safety.theta1`` above ``safety.theta2``, ...). A grid of
        ``_PROGRESS_POINTS`` points or more shows a progress bar unless the validator is quiet."""
        from fsapio._progress import progress  # tqdm: imported only when a sweep is read

        quiet = self.quiet or len(points) < _PROGRESS_POINTS
        with progress(len(points), "checking the sweep's points", quiet) as bar:
            for p, point in enumerate(points):
                try:
                    build_scenario(ref, {**fixed, **point}, seed)
                except (ValueError, TypeError, MemoryError) as err:
                    if listed:
                        raise self.error(f"points[{p}]", str(err)) from None
                    if not point:  # no grid: the fixed values alone
                        raise self.error("fixed", str(err)) from None
                    where = ", ".join(f"{k} = {v!r}" for k, v in point.items())
                    raise self.error("grid", f"at {where}: {err}") from None
                bar.update()
