"""Scenario files (fsapio.scenario_file): exact round trips and one ConfigError per
kind of bad file, with the exact text."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fsapio
from fsapio.scenario_file import dumps_scenario, load_scenario, loads_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "python" / "fsapio" / "_examples" / "scenarios"


@pytest.mark.parametrize("name", fsapio.SCENARIO_NAMES)
@pytest.mark.parametrize("seed", [0, 5])
def test_every_built_in_scenario_round_trips_exactly(name: str, seed: int) -> None:
    scenario = fsapio.Scenario.named(name, seed=seed)
    text = dumps_scenario(scenario)
    back = loads_scenario(text)
    assert back == scenario
    assert back.parameters() == scenario.parameters()
    np.testing.assert_array_equal(back.positions, scenario.positions)
    assert dumps_scenario(back) == text


def test_changed_parameters_round_trip() -> None:
    scenario = fsapio.Scenario.paper(seed=2).with_parameters(
        {
            "apf.k_r": 0.1 + 0.2,
            "sim.duration": 33.3,
            "safety.max_neighbors": 5,
            "safety.per_snapshot": True,
            "optimiser.population": 9,
            "metrics.body_radius": 0.75,
        }
    )
    back = loads_scenario(scenario.to_toml())
    assert back == scenario
    assert back.parameters()["apf.k_r"] == 0.1 + 0.2
    assert back.parameters()["safety.max_neighbors"] == 5


def test_a_custom_scenario_round_trips_and_simulates_identically(tmp_path: Path) -> None:
    v = fsapio.Formation(
        [[0, 0, 0], [-30, 30, 0], [-30, -30, 0]], start=[0, 0, 60], goal=[900, 0, 60]
    )
    scenario = fsapio.Scenario(
        formations=[v],
        obstacles=[fsapio.Cylinder(450, 10, 40, 200)],
        parameters={"sim.duration": 15.0},
        name="mine",
    )
    path = tmp_path / "mine.toml"
    path.write_text(scenario.to_toml(), encoding="utf-8")
    back = fsapio.Scenario.load(path)
    assert back == scenario
    a = fsapio.simulate(scenario, "fsa-apf")
    b = fsapio.simulate(back, "fsa-apf")
    assert a.metrics == b.metrics
    np.testing.assert_array_equal(a.positions, b.positions)


def test_the_shipped_examples_load() -> None:
    paper = load_scenario(EXAMPLES / "paper.toml")
    assert paper == fsapio.Scenario.paper()
    custom = load_scenario(EXAMPLES / "custom.toml")
    assert custom.n_drones >= 3 and len(custom.obstacles) >= 2


GOOD = """
name = "t"
[[drones]]
position = [0.0, 0.0, 60.0]
goal = [500.0, 0.0, 60.0]
[[formations]]
start = [0.0, 100.0, 60.0]
goal = [500.0, 100.0, 60.0]
slots = [[0, 0, 0], [-30, 30, 0]]
"""

#: The known keys the messages list: the declarations' (a new section or key joins them).
_SECTIONS = ", ".join(dict.fromkeys(p.section for p in fsapio.PARAMETERS.values() if p.in_file))
_APF_KEYS = ", ".join(p.key for p in fsapio.PARAMETERS.values() if p.section == "apf")
assert _SECTIONS.startswith("sim, safety, apf, metrics, optimiser, filter")
assert _APF_KEYS.startswith("k_a, k_r, d0, d0_drone, attraction_length, k_v, swirl, alpha, beta")

BAD_FILES = [
    (
        "speed = 3\n" + GOOD,
        "speed",
        f"unknown key; expected one of format, name, drones, formations, obstacles, {_SECTIONS}",
    ),
    (
        GOOD + "[sim]\ndt = 500.0\n",
        "sim.dt",
        "must be at most sim.duration (a run takes duration/dt steps); "
        "got dt = 500, duration = 200",
    ),
    (GOOD + "[filter]\ncbf = 1\n", "filter.cbf", "expected a boolean; got an integer"),
    (
        GOOD + "[[drones]]\ngoal = [1, 1, 1]\n",
        "drones[1].position",
        "missing (an array of 3 numbers)",
    ),
    (GOOD + "[sim]\ndt = 'x'\n", "sim.dt", "expected a number; got a string"),
    (GOOD + "[sim]\nduration = -5\n", "sim.duration", "must be finite and > 0; got -5"),
    (GOOD + "[sim]\nduration = inf\n", "sim.duration", "must be finite; got inf"),
    (
        GOOD + "[safety]\ntheta1 = 0.7\n",
        "safety.theta1",
        "must be below safety.theta2; got theta1 = 0.7, theta2 = 0.7",
    ),
    (
        GOOD + "[apf]\nkr = 1\n",
        "apf.kr",
        f"unknown key; expected one of {_APF_KEYS}",
    ),
    (
        GOOD + "[[obstacles]]\ncenter = [250, 0]\nradius = -1\nheight = 9\n",
        "obstacles[0].radius",
        "must be > 0; got -1",
    ),
    (
        GOOD + "[[obstacles]]\ncenter = [0, 100]\nradius = 10\nheight = 200\n",
        "formations[0].slots[0]",
        "drone 1 starts inside obstacles[0] (clearance -10.000 m ≤ body radius 1 m)",
    ),
    (
        GOOD + "[[drones]]\nposition = [1.0, 1.0, 60.0]\ngoal = [0, 0, 0]\n",
        "drones[1].position",
        "drone 1 starts 1.4142135623730951 m from drone 0, closer than their body radii "
        "r_0 + r_1 (2 m)",
    ),
    (
        GOOD + "[[drones]]\nposition = [1.0, 60.0]\n",
        "drones[1].position",
        "expected an array of 3 numbers; got 2 elements",
    ),
    (
        GOOD + "[[formations]]\nstart = [0, 0, 0]\ngoal = [1, 0, 0]\nslots = [[0, 0, 0]]\n"
        "members = [4]\n",
        "formations[1].members[0]",
        "drone 4 does not exist; [[drones]] defines 1 (0 to 0)",
    ),
    ("name = 'x'\n", None, "the scenario has no drones (add [[drones]] or [[formations]])"),
    ("name = [\n", None, "invalid TOML at line 1, column 9: unclosed array, expected `]`"),
]


@pytest.mark.parametrize(("text", "key", "problem"), BAD_FILES)
def test_each_bad_file_raises_one_config_error(text: str, key: str | None, problem: str) -> None:
    with pytest.raises(fsapio.ConfigError) as caught:
        loads_scenario(text, "bad.toml")
    error = caught.value
    assert (error.file, error.key, error.problem) == ("bad.toml", key, problem)
    where = f"bad.toml: {key}" if key else "bad.toml"
    assert str(error) == f"{where}: {problem}"


def test_unreadable_files_are_config_errors(tmp_path: Path) -> None:
    with pytest.raises(fsapio.ConfigError, match=r"^.*missing\.toml: No such file"):
        load_scenario(tmp_path / "missing.toml")
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(fsapio.ConfigError, match="not UTF-8"):
        load_scenario(binary)


def test_wrong_argument_types() -> None:
    with pytest.raises(TypeError):
        loads_scenario(b"name = 'x'")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        dumps_scenario("paper")  # type: ignore[arg-type]
