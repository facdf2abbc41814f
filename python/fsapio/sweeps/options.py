"""What a sweep may vary besides the scenario parameters: the construction options of
the built-in scenarios (``SCENARIO_OPTIONS``), how one run's scenario is built from
its values (``build_scenario``), and the metric names a run reports."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from fsapio import _fsapio
from fsapio._fsapio import InvalidArgumentError
from fsapio.scenario import CHOICE_NAMES, NOMINAL_OPTIONS, PARAMETER_NAMES, Scenario


@dataclass(frozen=True)
class ScenarioOption:
    """A construction option of built-in scenarios, as a sweep may set it."""

    keyword: str | None  # the constructor's keyword; None for a derived option
    kind: type  # int or float
    scenarios: tuple[str, ...]
    minimum: float  # smallest allowed value (inclusive unless strict)
    strict: bool
    doc: str


#: Construction options of the built-in scenarios, by dotted name: they change the
#: geometry (so they are given to [`Scenario.named`][fsapio.Scenario.named]), not a parameter.
SCENARIO_OPTIONS: dict[str, ScenarioOption] = {
    "swarm.n": ScenarioOption(
        "n", int, ("antipodal", "crossing", "forest", "corridor"), 1, False, "number of drones"
    ),
    "swarm.radius": ScenarioOption("radius", float, ("antipodal",), 0, True, "circle radius, m"),
    "swarm.noise": ScenarioOption("noise", float, ("antipodal",), 0, False, "start jitter scale"),
    "world.perturbation": ScenarioOption(
        "perturbation",
        float,
        ("paper", "crossing", "corridor"),
        0,
        False,
        "scale of the Monte-Carlo geometry shifts (0: nominal)",
    ),
    "world.gap": ScenarioOption("gap", float, ("corridor",), 0, True, "corridor width, m"),
    "world.n_obstacles": ScenarioOption("n_obstacles", int, ("forest",), 0, False, "cylinders"),
    "world.obstacle_density": ScenarioOption(
        None, float, ("forest",), 0, False, "cylinders per km² of the obstacle field"
    ),
}


#: The largest counts a sweep builds scenarios with: a run with n drones costs
#: O(n²) neighbour work per step (and its calibration flight as much), so 100 000
#: drones is already days of one run; beyond it the native core would try to allocate
#: the scenario and could abort the process instead of raising. ``world.n_obstacles``'s
#: limit also bounds the cylinders ``world.obstacle_density`` gives.
COUNT_LIMITS: dict[str, int] = {"swarm.n": 100_000, "world.n_obstacles": 1_000_000}


def forest_area_km2(n: int) -> float:
    """Area of the forest scenario's obstacle field for ``n`` drones, km²: cylinders
    are drawn in x ∈ [300, 1700] m, |y| ≤ 20 n + 200 m (``scenario/builtin.rs``)."""
    return 1.4 * 2.0 * (20.0 * n + 200.0) / 1000.0


def metric_names() -> tuple[str, ...]:
    """Every metric a run reports (the keys of ``SimResult.metrics``), sorted: the core's
    list, known without running anything. ``algebraic_connectivity`` is absent from runs
    of more than 500 drones; the safety filter's shares (``filter_active``, …) are not
    run metrics and are not listed."""
    return tuple(sorted(_fsapio.METRIC_NAMES))


def build_scenario(
    ref: tuple[str, Any], values: Mapping[str, Any], seed: int, nominal: bool = False
) -> Scenario:
    """The scenario of one run: a built-in one built with ``seed`` and the values'
    construction options (``nominal``: perturbations off, as [`fsapio.compare`][fsapio.compare]
    fits its frame), or the scenario file's; then the values' parameters applied."""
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
                count = round(value * forest_area_km2(n))
                limit = COUNT_LIMITS["world.n_obstacles"]
                if count > limit:
                    raise InvalidArgumentError(
                        f"world.obstacle_density {value:g} per km² gives {count} cylinders, "
                        f"beyond the limit of {limit} for a sweep"
                    )
                options["n_obstacles"] = count
            else:
                options[option.keyword] = value
        if nominal:
            options.update(NOMINAL_OPTIONS.get(what, {}))
        scenario = Scenario.named(what, seed=seed, **options)
    else:
        scenario = Scenario.from_dict(what)
    return scenario.with_parameters(parameters) if parameters else scenario


def describe_options() -> list[tuple[str, str, Sequence[str]]]:
    """(dotted name, meaning, scenarios) of every construction option, for the docs."""
    return [(name, o.doc, o.scenarios) for name, o in SCENARIO_OPTIONS.items()]
