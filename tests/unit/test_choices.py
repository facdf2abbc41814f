"""Named-choice parameters (string-valued, e.g. ``apf.field``): keyword and
``parameters=`` acceptance, scenario files, ``to_dict`` round trips and sweeps over
choice values; an unknown value names the parameter and lists the allowed values."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import fsapio
from fsapio.sweeps.options import build_scenario
from fsapio.sweeps.spec import SweepSpec


def test_the_tables_name_every_choice_and_its_values() -> None:
    assert "apf.field" in fsapio.CHOICE_NAMES
    assert "paper" in fsapio.CHOICE_VALUES["apf.field"]
    assert set(fsapio.CHOICE_NAMES) == set(fsapio.CHOICE_VALUES)
    assert not set(fsapio.CHOICE_NAMES) & set(fsapio.PARAMETER_NAMES)
    for name, values in fsapio.CHOICE_VALUES.items():
        assert len(set(values)) == len(values) >= 1, name


@pytest.mark.parametrize("value", fsapio.CHOICE_VALUES["apf.field"])
def test_every_value_is_accepted_by_with_parameters_and_parameters(value: str) -> None:
    base = fsapio.Scenario.antipodal(3, 50.0)
    changed = base.with_parameters({"apf.field": value, "apf.k_r": 12.0})
    assert changed.parameters()["apf.field"] == value
    assert changed.parameters()["apf.k_r"] == 12.0
    built = fsapio.Scenario(
        base.positions, goals=base.goals, parameters={"apf.field": np.str_(value)}
    )
    assert built.parameters()["apf.field"] == value
    assert fsapio.Scenario.from_dict(changed.to_dict()) == changed


def test_an_unknown_value_names_the_parameter_and_lists_the_values() -> None:
    allowed = ", ".join(fsapio.CHOICE_VALUES["apf.field"])
    with pytest.raises(ValueError) as info:
        fsapio.Scenario.paper().with_parameters({"apf.field": "papr"})
    assert str(info.value) == f'apf.field: unknown value "papr"; the values are {allowed}'


def test_numbers_and_strings_are_not_confused() -> None:
    scenario = fsapio.Scenario.paper()
    with pytest.raises(
        TypeError,
        match=re.escape(
            "apf.field is a named choice: give a str, one of "
            + ", ".join(fsapio.CHOICE_VALUES["apf.field"])
        ),
    ):
        scenario.with_parameters({"apf.field": 1.0})
    with pytest.raises(ValueError, match=re.escape("apf.k_r is a number, not a named choice")):
        scenario.with_parameters({"apf.k_r": "paper"})
    with pytest.raises(ValueError, match=re.escape('unknown named choice "apf.feild"')):
        scenario.with_parameters({"apf.feild": "paper"})


@pytest.mark.parametrize("value", fsapio.CHOICE_VALUES["apf.field"])
def test_a_scenario_file_holds_the_choice_as_a_string(value: str, tmp_path: Path) -> None:
    from fsapio.scenario_file import dumps_scenario, loads_scenario

    scenario = fsapio.Scenario.forest(3, 4, seed=1).with_parameters({"apf.field": value})
    text = dumps_scenario(scenario)
    assert f'field = "{value}"' in text
    assert loads_scenario(text) == scenario
    with pytest.raises(fsapio.ConfigError, match=re.escape('apf.field: unknown value "x"')):
        loads_scenario(text.replace(f'field = "{value}"', 'field = "x"'))


def test_a_sweep_runs_every_choice_value_and_refuses_unknown_ones() -> None:
    values = list(fsapio.CHOICE_VALUES["apf.field"])
    spec = SweepSpec.from_dict(
        {
            "scenario": "antipodal",
            "controllers": ["apf"],
            "seeds": 1,
            "fixed": {"swarm": {"n": 3}, "sim": {"duration": 1.0}},
            "grid": {"apf": {"field": values}},
        }
    )
    assert spec.swept == ("apf.field",)
    assert ("apf.field", "str") in spec.columns()
    built = [build_scenario(spec.scenario_ref(), run.values, run.seed) for run in spec.runs()]
    assert [s.parameters()["apf.field"] for s in built] == values
    allowed = ", ".join(values)
    for bad, problem in (
        ("papr", f"unknown value 'papr'; the values are {allowed}"),
        (3, f"expected a string, one of {allowed}; got 3"),
    ):
        with pytest.raises(fsapio.ConfigError) as info:
            SweepSpec.from_dict(
                {"scenario": "antipodal", "controllers": ["apf"], "grid": {"apf": {"field": [bad]}}}
            )
        assert str(info.value).endswith(f"grid.apf.field[0]: {problem}")


def test_a_sweep_file_over_choice_values_runs_and_summarises(tmp_path: Path) -> None:
    values = list(fsapio.CHOICE_VALUES["apf.field"])
    listed = ", ".join(f'"{v}"' for v in values)
    path = tmp_path / "sweep.toml"
    path.write_text(
        'scenario = "antipodal"\ncontrollers = ["apf"]\nseeds = 1\n'
        'metrics = ["conflicts", "min_separation"]\nplot = ["min_separation"]\n'
        f"[fixed]\nswarm.n = 3\nsim.duration = 1.0\n[grid]\napf.field = [{listed}]\n",
        encoding="utf-8",
    )
    result = fsapio.sweep(path, out=tmp_path / "out")
    assert [row["apf.field"] for row in result.rows] == values
    assert (tmp_path / "out" / "summary" / "plots" / "min_separation-vs-apf.field.png").is_file()
