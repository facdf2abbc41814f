"""Body radii in scenarios: ``Scenario(radii=)`` and ``Formation(radii=)``,
their use by the collision metric (against a NumPy brute force on the recorded
positions), their survival through files and saved results, the refusals, and ORCA."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.distance import pdist

import fsapio
from fsapio.metrics import find_collisions
from fsapio.scenario_file import loads_scenario


def _passing_pair(radius: float) -> fsapio.Scenario:
    """Two drones flying head-on on parallel lines 8 m apart, at 10 m/s each."""
    positions = [[0.0, 0.0, 60.0], [300.0, 8.0, 60.0]]
    return fsapio.Scenario(
        positions,
        [[10.0, 0.0, 0.0], [-10.0, 0.0, 0.0]],
        goals=[[300.0, 0.0, 60.0], [0.0, 8.0, 60.0]],
        radii=[radius, radius],
        parameters={"sim.duration": 30.0},
    )


def _fly_straight(scenario: fsapio.Scenario) -> fsapio.Simulation:
    """The scenario flown at constant velocity (zero commands), every step."""
    sim = fsapio.Simulation(scenario, "apf")
    for _ in range(sim.total_steps):
        sim.set_accelerations(np.zeros((scenario.n_drones, 3)))
        sim.step()
    return sim


def test_five_metre_drones_passing_8_m_apart_collide_one_metre_drones_do_not() -> None:
    big, small = _fly_straight(_passing_pair(5.0)), _fly_straight(_passing_pair(1.0))
    # They passed: closest approach 8 m (the lateral offset), at t = 15 s.
    assert big.metrics()["min_separation"] == pytest.approx(8.0, abs=1e-6)
    assert big.metrics()["collisions"] == 1.0  # 8 m < 5 + 5
    assert small.metrics()["collisions"] == 0.0  # 8 m > 1 + 1
    assert big.metrics()["safety"] < 1.0 == small.metrics()["safety"]


def _brute_force_collisions(positions: np.ndarray, radii: np.ndarray) -> int:
    """Rising edges of pairs into d_ij < r_i + r_j over the recorded steps."""
    n = len(radii)
    i, j = np.triu_indices(n, 1)
    contact = radii[i] + radii[j]
    inside = np.array([pdist(p) < contact for p in positions])
    entered = inside[0].sum() + (inside[1:] & ~inside[:-1]).sum()
    return int(entered)


def test_collisions_of_a_mixed_swarm_match_a_numpy_brute_force() -> None:
    # 12 drones of 2-8 m crossing a 120 m square on straight lines at 5-10 m/s.
    rng = np.random.default_rng(3)
    n = 12
    radii = rng.uniform(2.0, 8.0, n)
    angles = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    starts = np.column_stack([60 * np.cos(angles), 60 * np.sin(angles), np.full(n, 60.0)])
    heading = rng.uniform(-0.4, 0.4, n) + angles + np.pi
    speed = rng.uniform(5.0, 10.0, n)
    velocities = np.column_stack([speed * np.cos(heading), speed * np.sin(heading), np.zeros(n)])
    s = fsapio.Scenario(
        starts,
        velocities,
        goals=starts + 20.0 * velocities,
        radii=radii,
        parameters={"sim.duration": 20.0},
    )
    np.testing.assert_array_equal(s.radii, radii)
    sim = fsapio.Simulation(s, "apf")
    times, positions, flown = [0.0], [sim.positions.copy()], [sim.velocities.copy()]
    for _ in range(sim.total_steps):
        sim.set_accelerations(np.zeros((n, 3)))
        sim.step()
        times.append(sim.time)
        positions.append(sim.positions.copy())
        flown.append(sim.velocities.copy())
    positions_array = np.array(positions)
    expected = _brute_force_collisions(positions_array, radii)
    assert expected > 0  # the test must be able to see a difference
    assert sim.metrics()["collisions"] == expected
    # fsapio.evaluate scores the same recorded flight with the scenario's radii.
    again = fsapio.evaluate(s, times, positions_array, np.array(flown), sim.safety_model)
    assert again.metrics["collisions"] == expected
    # The figures mark the same entries, with the same radii.
    assert len(find_collisions(again).step) == expected
    # The same flight scored for drones of the default 1 m.
    plain = fsapio.Scenario(starts, velocities, goals=starts + 20.0 * velocities)
    plain = plain.with_parameters({"sim.duration": 20.0})
    scored = fsapio.evaluate(plain, times, positions_array, np.array(flown), sim.safety_model)
    fewer = _brute_force_collisions(positions_array, np.ones(n))
    assert scored.metrics["collisions"] == fewer < expected


def test_radii_default_to_the_body_radius_and_come_per_formation_member() -> None:
    s = fsapio.Scenario.paper()
    np.testing.assert_array_equal(s.radii, np.ones(s.n_drones))
    assert s.radii.dtype == np.float64 and "radii" not in s.to_dict()
    wide = s.with_parameters({"metrics.body_radius": 2.0})
    np.testing.assert_array_equal(wide.radii, np.full(s.n_drones, 2.0))
    f = fsapio.Formation([[0, 0, 0], [-30, 30, 0]], [0, 0, 60], [500, 0, 60], radii=[2.0, 3.0])
    g = fsapio.Formation([[0, 0, 0]], [0, 200, 60], [500, 200, 60])
    mixed = fsapio.Scenario(formations=[f, g], parameters={"metrics.body_radius": 1.5})
    np.testing.assert_array_equal(mixed.radii, [2.0, 3.0, 1.5])


def test_radii_survive_files_dicts_and_saved_results(tmp_path) -> None:
    s = fsapio.Scenario(
        [[0, 0, 60], [0, 40, 60], [0, 80, 60]],
        goals=[[500, 0, 60], [500, 40, 60], [500, 80, 60]],
        radii=[5.0, 0.25, 1.0 / 3.0],
        parameters={"sim.duration": 5.0},
    )
    back = loads_scenario(s.to_toml())
    assert back == s
    assert back.radii.tobytes() == s.radii.tobytes()
    assert fsapio.Scenario.from_dict(s.to_dict()) == s
    run = fsapio.simulate(s, "apf", record_every=20)
    loaded = fsapio.load(run.save(tmp_path / "run.npz"))
    assert loaded.scenario.radii.tobytes() == s.radii.tobytes()


@pytest.mark.parametrize(
    ("radii", "error", "match"),
    [
        ([1.0, -1.0], ValueError, r"radii\[1\] must be a body radius"),
        ([0.0, 1.0], ValueError, r"radii\[0\] must be a body radius"),
        ([1.0, np.nan], ValueError, r"radii\[1\] must be a body radius"),
        ([1.0, 2e9], ValueError, r"radii\[1\] must be a body radius"),
        ([1.0], ValueError, r"radii has shape \(1,\); expected \(2,\)"),
        ([[1.0, 1.0]], ValueError, r"radii has shape \(1, 2\)"),
        (["a", "b"], TypeError, "radii must be an array of real numbers"),
    ],
)
def test_bad_radii_are_refused_naming_the_argument(radii, error, match) -> None:
    with pytest.raises(error, match=match):
        fsapio.Scenario([[0, 0, 60], [0, 40, 60]], goals=[[9, 0, 60], [9, 40, 60]], radii=radii)


def test_bad_formation_radii_and_radii_given_twice_are_refused() -> None:
    with pytest.raises(ValueError, match=r"radii has shape \(1,\); expected \(2,\)"):
        fsapio.Formation([[0, 0, 0], [0, 30, 0]], [0, 0, 60], [500, 0, 60], radii=[1.0])
    with pytest.raises(ValueError, match=r"radii\[1\] must be a body radius"):
        fsapio.Formation([[0, 0, 0], [0, 30, 0]], [0, 0, 60], [500, 0, 60], radii=[1.0, -2])
    f = fsapio.Formation([[0, 0, 0], [0, 30, 0]], [0, 0, 60], [500, 0, 60], radii=[1.0, 2.0])
    with pytest.raises(ValueError, match="either as radii or as the formations' radii"):
        fsapio.Scenario(formations=[f], radii=[1.0, 2.0])


def test_a_file_with_an_overlapping_start_names_the_key() -> None:
    text = (
        "[[drones]]\nposition = [0.0, 0.0, 60.0]\ngoal = [9.0, 0.0, 60.0]\nradius = 5.0\n"
        "[[drones]]\nposition = [0.0, 8.0, 60.0]\ngoal = [9.0, 8.0, 60.0]\nradius = 4.0\n"
    )
    with pytest.raises(fsapio.ConfigError, match=r"drones\[1\]\.position: .*r_0 \+ r_1 \(9 m\)"):
        loads_scenario(text)


def test_orca_gets_the_scenarios_radii(monkeypatch) -> None:
    pyrvo = pytest.importorskip("pyrvo")
    import fsapio.orca as orca

    given: dict[int, float] = {}

    class Recorder:
        def __init__(self, *args) -> None:
            self._sim = pyrvo.RVOSimulator(*args)

        def set_agent_radius(self, agent: int, radius: float) -> None:
            given[agent] = radius
            self._sim.set_agent_radius(agent, radius)

        def __getattr__(self, name: str):
            return getattr(self._sim, name)

    class Module:
        RVOSimulator = Recorder

    monkeypatch.setattr(orca, "_import_pyrvo", lambda: Module)
    s = fsapio.Scenario(
        [[0, 0, 60], [0, 40, 60], [0, 80, 60]],
        goals=[[100, 0, 60], [100, 40, 60], [100, 80, 60]],
        radii=[1.0, 4.0, 2.5],
        parameters={"sim.duration": 1.0},
    )
    orca.simulate_orca(s)
    margin = 0.55 * 15.0 - 1.0  # the default ORCA radius over the default body
    assert given == {0: 8.25, 1: 4.0 + margin, 2: 2.5 + margin}
    orca.simulate_orca(s, radius=3.0)  # a default-size drone's ORCA radius
    assert given == {0: 3.0, 1: 6.0, 2: 4.5}
    orca.simulate_orca(s, radii=np.array([1.0, 2.0, 3.0]))  # as given
    assert given == {0: 1.0, 1: 2.0, 2: 3.0}
    with pytest.raises(ValueError, match=r"leaves drone 0 .* an ORCA radius"):
        orca.simulate_orca(s.with_parameters({"metrics.body_radius": 5.0}), radius=0.5)
