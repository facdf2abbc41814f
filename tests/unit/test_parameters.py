"""The parameter table as Python sees it (:data:`fsapio.PARAMETERS`, the core's one
declaration): defaults, the keyword defaults that mirror a parameter, the name lists,
what ``with_parameters`` and sweeps accept, and the generated tables of
``docs/scenario-format.md``."""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

import fsapio
from fsapio import _parameter_docs
from fsapio.sweeps.spec import SweepSpec


def _plain() -> fsapio.Scenario:
    """A scenario of default parameters (the built-ins set some of their own)."""
    positions = np.array([[0.0, 0.0, 50.0], [0.0, 40.0, 50.0]])
    return fsapio.Scenario(positions, goals=positions + np.array([500.0, 0.0, 0.0]))


def test_the_names_lists_are_the_table() -> None:
    kinds = {p.kind for p in fsapio.PARAMETERS.values()}
    assert kinds == {"real", "count", "flag", "choice"}
    assert fsapio.PARAMETER_NAMES == tuple(
        n for n, p in fsapio.PARAMETERS.items() if p.kind != "choice"
    )
    assert set(fsapio.CHOICE_NAMES) == {n for n, p in fsapio.PARAMETERS.items() if p.values}
    for name, parameter in fsapio.PARAMETERS.items():
        assert parameter.name == name == f"{parameter.section}.{parameter.key}"
        assert parameter.doc and "\n" not in parameter.doc


def test_the_defaults_are_a_default_scenarios_parameters() -> None:
    values = _plain().parameters()
    assert set(values) == set(fsapio.PARAMETERS)
    for name, parameter in fsapio.PARAMETERS.items():
        assert values[name] == parameter.default, name
        assert type(values[name]) is type(parameter.default) or parameter.kind == "count", name
    assert fsapio.PARAMETERS["safety.max_neighbors"].default is None
    assert fsapio.PARAMETERS["filter.cbf"].default is False
    assert fsapio.PARAMETERS["apf.field"].default in fsapio.CHOICE_VALUES["apf.field"]


@pytest.mark.parametrize(
    ("function", "argument", "parameter"),
    [
        (fsapio.indicators, "perception_radius", "safety.perception_radius"),
        (fsapio.indicators, "tau", "safety.tau"),
        (fsapio.indicators, "k_r", "safety.k_r"),
        (fsapio.indicators, "d0", "safety.d0"),
        (fsapio.indicators, "max_neighbors", "safety.max_neighbors"),
        (fsapio.lookahead_cost, "horizon", "optimiser.horizon"),
        (fsapio.lookahead_cost, "v_max", "sim.v_max"),
        (fsapio.optimise_direction, "a_max", "sim.a_max"),
        (fsapio.pio_minimize, "population", "optimiser.population"),
        (fsapio.pio_minimize, "map_compass_iters", "optimiser.map_compass_iters"),
        (fsapio.pio_minimize, "landmark_iters", "optimiser.landmark_iters"),
        (fsapio.pio_minimize, "map_compass_factor", "optimiser.map_compass_factor"),
        (fsapio.pio_minimize, "init_spread", "optimiser.init_spread"),
        (fsapio.pio_minimize, "operators", "optimiser.pio"),
        (fsapio.Formation, "cruise_speed", "guidance.cruise_speed"),
    ],
)
def test_keyword_defaults_that_mirror_a_parameter_are_its_default(
    function: object, argument: str, parameter: str
) -> None:
    default = inspect.signature(function).parameters[argument].default  # type: ignore[arg-type]
    assert default == fsapio.PARAMETERS[parameter].default


def test_the_standalone_optimisers_defaults_are_the_cores() -> None:
    pio = inspect.signature(fsapio.pio_minimize).parameters
    assert pio["tolerance"].default == 0.0  # PioParams' own; the controllers' is 1e-3
    assert pio["variant"].default == fsapio.PIO_VARIANTS[0] == "improved"
    assert inspect.signature(fsapio.pso_minimize).parameters["iters"].default == 180


def _changed(parameter: fsapio.Parameter) -> object:
    """A value other than the default that the parameter accepts."""
    if parameter.kind == "choice":
        return next(v for v in parameter.values if v != parameter.default)
    if parameter.kind == "flag":
        return not parameter.default
    if parameter.name == "filter.range":  # 0 derives it; a given one is >= the braking range
        return 200.0
    if parameter.default is None:
        return 3
    assert isinstance(parameter.default, (int, float)) and not isinstance(parameter.default, bool)
    if parameter.range in ("[0, 1]", "(0, 1]", "(0, 0.5]"):
        return parameter.default / 2
    if parameter.range == "[0, 1)":
        return (parameter.default + 1) / 2
    return parameter.default * 2 if parameter.default else 1


@pytest.mark.parametrize("name", list(fsapio.PARAMETERS))
def test_every_parameter_is_set_by_name_in_python_files_and_sweeps(name: str) -> None:
    parameter = fsapio.PARAMETERS[name]
    value = _changed(parameter)
    changed = _plain().with_parameters({name: value})
    assert changed.parameters()[name] == value
    if parameter.in_file:
        assert fsapio.scenario_file.loads_scenario(changed.to_toml()) == changed
    spec = SweepSpec.from_dict(
        {"scenario": "antipodal", "controllers": ["apf"], "seeds": 1, "grid": {name: [value]}}
    )
    assert spec.swept == (name,)
    column = dict(spec.columns())[name]
    kind = {"real": "float", "count": "int", "flag": "bool", "choice": "str"}[parameter.kind]
    assert column == kind, name


def test_a_count_set_by_number_must_be_whole() -> None:
    with pytest.raises(ValueError, match=r"optimiser\.population: must be a whole number >= 0"):
        _plain().with_parameters({"optimiser.population": 20.5})
    with pytest.raises(ValueError, match=r"optimiser\.population must be at least 3"):
        _plain().with_parameters({"optimiser.population": 2})
    with pytest.raises(fsapio.ConfigError, match="expected an integer; got inf"):
        SweepSpec.from_dict(
            {
                "scenario": "antipodal",
                "controllers": ["apf"],
                "grid": {"optimiser.population": [math.inf]},
            }
        )


def test_the_scenario_file_comment_is_the_declaration() -> None:
    text = _plain().to_toml()
    margin = fsapio.PARAMETERS["filter.margin"]
    assert f"\nmargin = 2.0  # {margin.doc}, {margin.unit}\n" in text
    assert "\nmax_neighbors = 0  # keep the k nearest neighbours of each drone; 0: no cap\n" in text


def test_the_docs_tables_are_generated_from_the_table() -> None:
    page = _parameter_docs.PAGE.read_text(encoding="utf-8")
    assert _parameter_docs.updated(page) == page, (
        "docs/scenario-format.md is stale: run python -m fsapio._parameter_docs"
    )
    for name, parameter in fsapio.PARAMETERS.items():
        assert f"| `{parameter.key}` |" in page, name
    assert _parameter_docs.main(["--check"]) == 0
