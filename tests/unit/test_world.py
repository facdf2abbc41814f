"""The world as drones meet it (docs/method.md §7) from Python: the parameters and their
refusals, the per-drone ``cooperative`` flags through scenarios, files and saved runs,
planar flight, the geometry metrics against a NumPy brute force, and runs with imperfect
information reproducible by their seed."""

from __future__ import annotations

import math

import numpy as np
import pytest

import fsapio
from fsapio import _fsapio
from fsapio.scenario_file import loads_scenario

WORLD = {
    "sense.position_noise": 0.5,
    "sense.velocity_noise": 0.2,
    "comms.delay": 0.2,
    "comms.loss": 0.1,
    "sim.actuator_lag": 0.1,
    "wind.x": 3.0,
    "wind.gust": 0.5,
}


def _crossing(n: int = 6, **parameters: object) -> fsapio.Scenario:
    """``n`` drones on a circle of 60 m swapping places at one altitude, 2-4 m bodies."""
    angles = 2 * np.pi * np.arange(n) / n
    starts = np.column_stack([60 * np.cos(angles), 60 * np.sin(angles), np.full(n, 60.0)])
    starts[:, 0] += 0.3 * np.arange(n)
    goals = np.column_stack([-60 * np.cos(angles), -60 * np.sin(angles), np.full(n, 60.0)])
    return fsapio.Scenario(
        starts,
        goals=goals,
        radii=2.0 + np.arange(n) % 3,
        parameters={"sim.duration": 30.0, "filter.margin": 1.0, **parameters},
    )


def test_every_effect_is_off_by_default() -> None:
    p = fsapio.Scenario.paper().parameters()
    assert p["sim.planar"] is False
    for name in ["sim.actuator_lag", "sense.position_noise", "sense.velocity_noise"]:
        assert p[name] == 0.0
    for name in ["comms.delay", "comms.loss", "wind.x", "wind.y", "wind.gust"]:
        assert p[name] == 0.0
    assert (p["wind.drag"], p["wind.gust_time"]) == (0.5, 6.0)
    assert fsapio.Scenario.paper().cooperative.all()


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("comms.loss", 1.0, r"comms\.loss must be in \[0, 1\)"),
        ("comms.loss", -0.1, r"comms\.loss must be in \[0, 1\)"),
        ("comms.delay", -1.0, r"comms\.delay must be finite and >= 0"),
        ("sense.position_noise", math.inf, r"sense\.position_noise"),
        ("wind.x", math.nan, r"wind\.x must be finite"),
        ("wind.gust_time", 0.0, r"wind\.gust_time must be finite and > 0"),
        ("sim.actuator_lag", -0.1, r"sim\.actuator_lag"),
    ],
)
def test_bad_values_are_refused_naming_the_parameter(name: str, value: float, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        fsapio.Scenario.paper().with_parameters({name: value})


def test_planar_flight_refuses_drones_that_would_leave_their_altitude() -> None:
    starts = [[0.0, 0.0, 60.0], [50.0, 0.0, 80.0], [90.0, 0.0, 40.0]]
    goals = [[100.0, 0.0, 60.0], [0.0, 0.0, 80.0], [0.0, 50.0, 45.0]]
    with pytest.raises(ValueError, match=r"sim\.planar.*drone 2 starts at z = 40 m.*to z = 45 m"):
        fsapio.Scenario(starts, goals=goals, parameters={"sim.planar": True})
    # Flight levels (drones 0 and 1 at 60 m and 80 m) are allowed.
    fsapio.Scenario(starts[:2], goals=goals[:2], parameters={"sim.planar": True})


def test_cooperative_flags_survive_dicts_files_and_saved_runs(tmp_path) -> None:
    scenario = fsapio.Scenario(
        [[0.0, 0.0, 60.0], [200.0, 3.0, 60.0]],
        goals=[[200.0, 0.0, 60.0], [0.0, 3.0, 60.0]],
        cooperative=[True, False],
        parameters={"sim.duration": 1.0},
    )
    np.testing.assert_array_equal(scenario.cooperative, [True, False])
    assert fsapio.Scenario.from_dict(scenario.to_dict()) == scenario
    text = scenario.to_toml()
    assert text.count("cooperative = false") == 1
    assert loads_scenario(text) == scenario
    result = fsapio.simulate(scenario, "cbf", record_every=10)
    result.save(tmp_path / "run")
    np.testing.assert_array_equal(fsapio.load(tmp_path / "run").scenario.cooperative, [True, False])
    # A scenario whose drones all cooperate writes no flag at all.
    assert "cooperative" not in fsapio.Scenario.paper().to_toml()


def test_cooperative_flags_are_checked() -> None:
    starts, goals = [[0.0, 0.0, 60.0], [50.0, 0.0, 60.0]], [[10.0, 0.0, 60.0], [60.0, 0.0, 60.0]]
    with pytest.raises(ValueError, match=r"cooperative has shape \(3,\); expected \(2,\)"):
        fsapio.Scenario(starts, goals=goals, cooperative=[True, True, False])
    with pytest.raises(ValueError, match=r"cooperative\[1\] must be a bool"):
        fsapio.Scenario(starts, goals=goals, cooperative=[1, 2])


def test_a_formation_member_s_flag_in_a_file() -> None:
    text = """
    [[formations]]
    start = [0.0, 0.0, 60.0]
    goal = [500.0, 0.0, 60.0]
    slots = [[0.0, 0.0, 0.0], [-30.0, 30.0, 0.0]]
    cooperative = [true, false]
    """
    np.testing.assert_array_equal(loads_scenario(text).cooperative, [True, False])
    with pytest.raises(
        fsapio.ConfigError, match=r"formations\[0\]\.cooperative.*one flag per slot"
    ):
        loads_scenario(text.replace("[true, false]", "[true]"))


def test_planar_flight_holds_the_altitudes_and_keeps_pairs_apart_horizontally() -> None:
    result = fsapio.simulate(_crossing(8, **{"sim.planar": True}), "cbf", record_every=1)
    assert result.metrics["altitude_excursion"] == 0.0
    assert result.metrics["horizontal_collisions"] == 0.0
    assert np.all(result.positions[:, :, 2] == 60.0)


def test_the_geometry_metrics_match_a_numpy_brute_force() -> None:
    # Straight lines at 5-10 m/s, climbing and crossing at several levels.
    rng = np.random.default_rng(4)
    n = 10
    starts = np.column_stack([rng.uniform(0, 80, n), rng.uniform(0, 80, n), rng.uniform(40, 80, n)])
    velocities = rng.uniform(-6, 6, (n, 3))
    radii = rng.uniform(1.0, 4.0, n)
    scenario = fsapio.Scenario(
        starts,
        velocities,
        goals=starts + 20 * velocities,
        radii=radii,
        parameters={"sim.duration": 10.0},
    )
    sim = fsapio.Simulation(scenario, "apf")
    positions = [sim.positions.copy()]
    for _ in range(sim.total_steps):
        sim.set_accelerations(np.zeros((n, 3)))
        sim.step()
        positions.append(sim.positions.copy())
    p = np.array(positions)
    i, j = np.triu_indices(n, 1)
    horizontal = np.linalg.norm(p[:, i, :2] - p[:, j, :2], axis=2)
    vertical = np.abs(p[:, i, 2] - p[:, j, 2])
    over = horizontal < radii[i] + radii[j]
    entries = over[0].sum() + (over[1:] & ~over[:-1]).sum()
    metrics = sim.metrics()
    assert metrics["min_horizontal_separation"] == pytest.approx(horizontal.min(), rel=1e-12)
    assert metrics["horizontal_collisions"] == entries
    assert metrics["min_vertical_separation"] == pytest.approx(vertical[over].min(), rel=1e-12)
    assert metrics["altitude_excursion"] == pytest.approx(np.abs(p[:, :, 2] - p[0, :, 2]).max())


def test_imperfect_information_adds_the_perception_metrics_and_repeats_by_seed() -> None:
    perfect = fsapio.simulate(_crossing(), "cbf", seed=1, record_every=10**6).metrics
    assert not set(_fsapio.PERCEPTION_METRIC_NAMES) & set(perfect)
    world = _crossing(**WORLD)
    first = fsapio.simulate(world, "cbf", seed=1, record_every=10**6).metrics
    assert set(_fsapio.PERCEPTION_METRIC_NAMES) <= set(first)
    assert fsapio.simulate(world, "cbf", seed=1, record_every=10**6).metrics == first
    other = fsapio.simulate(world, "cbf", seed=2, record_every=10**6).metrics
    assert other["perceived_min_separation"] != first["perceived_min_separation"]
    assert first["collisions"] == 0.0
