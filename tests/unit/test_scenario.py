"""fsapio.Scenario, Formation and Cylinder: construction, parameters, round trips, errors."""

import numpy as np
import pytest

import fsapio


def test_builtin_scenarios_have_the_documented_sizes():
    assert fsapio.Scenario.paper().n_drones == 8
    assert len(fsapio.Scenario.paper().obstacles) == 5
    assert fsapio.Scenario.antipodal(n=12).n_drones == 12
    assert fsapio.Scenario.crossing(n=4).n_drones == 8
    assert fsapio.Scenario.forest(n=6, n_obstacles=10).n_drones == 6
    assert len(fsapio.Scenario.corridor(n=5).obstacles) == 28


def test_antipodal_goals_are_the_opposite_points():
    s = fsapio.Scenario.antipodal(n=8, radius=150.0)
    np.testing.assert_allclose(s.goals[:, :2], -s.positions[:, :2], atol=1e-9)


def test_the_nominal_paper_geometry_does_not_depend_on_the_seed():
    assert fsapio.Scenario.paper(seed=1, perturbation=0.0) == fsapio.Scenario.paper(
        seed=2, perturbation=0.0
    )
    assert fsapio.Scenario.paper(seed=1) != fsapio.Scenario.paper(seed=2)


def test_a_formation_starts_in_its_slots_flying_along_the_route():
    slots = [[0, 0, 0], [-20, 20, 0], [-20, -20, 0]]
    s = fsapio.Scenario(formations=[fsapio.Formation(slots, [0, 0, 50], [0, 1000, 50])])
    # heading north: the leader frame's x (forward) is world +y, y (left) is world -x
    np.testing.assert_allclose(s.positions, [[0, 0, 50], [-20, -20, 50], [20, -20, 50]], atol=1e-9)
    np.testing.assert_allclose(s.velocities, [[0, 10, 0]] * 3, atol=1e-12)
    np.testing.assert_allclose(s.goals[0], [0, 1000, 50], atol=1e-9)


def test_parameters_by_dotted_name():
    s = fsapio.Scenario.paper()
    p = s.parameters()
    # the numbers, and the named choices (str values)
    assert set(p) == {*fsapio.PARAMETER_NAMES, *fsapio.CHOICE_NAMES}
    assert p["safety.calibration"] == "danger-weighted"
    assert p["apf.k_a"] == 5.0 and p["apf.k_r"] == 15.0 and p["apf.d0"] == 200.0
    assert p["sim.dt"] == 0.05 and p["sim.duration"] == 200.0 and p["safety.max_neighbors"] is None
    t = s.with_parameters({"apf.k_r": 20.0, "safety.max_neighbors": 6, "sim.duration": 50})
    assert t.parameters()["apf.k_r"] == 20.0 and t.parameters()["safety.max_neighbors"] == 6
    assert s.parameters()["apf.k_r"] == 15.0  # the original is unchanged
    assert fsapio.simulate(t, "apf", record_every=100).times[-1] == pytest.approx(50.0)


def test_to_dict_round_trips_exactly():
    for s in (fsapio.Scenario.paper(seed=4), fsapio.Scenario.forest(n=3, n_obstacles=5)):
        t = fsapio.Scenario.from_dict(s.to_dict())
        assert t == s
        a = fsapio.simulate(s, "fsa-apf", record_every=50)
        b = fsapio.simulate(t, "fsa-apf", record_every=50)
        assert a.metrics == b.metrics


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (
            lambda: fsapio.Scenario.paper().with_parameters({"apf.kr": 1}),
            ValueError,
            'unknown parameter "apf.kr"',
        ),
        (
            lambda: fsapio.Scenario.paper().with_parameters({"sim.dt": -0.05}),
            ValueError,
            "dt must be finite and > 0; got -0.05",
        ),
        (
            lambda: fsapio.Scenario.paper().with_parameters({"safety.theta1": 0.8}),
            ValueError,
            "safety.theta1: must be below safety.theta2; got theta1 = 0.8, theta2 = 0.7",
        ),
        (
            lambda: fsapio.Scenario.paper().with_parameters({"apf.beta": 1.5}),
            ValueError,
            "beta must be in [0, 1]",
        ),
        (
            # at or below the 0.1 m distance floor the repulsion would turn attraction
            lambda: fsapio.Scenario.paper().with_parameters({"apf.d0_drone": 0.05}),
            ValueError,
            "apf.d0_drone must be finite and > 0.1 m (the distance floor); got 0.05",
        ),
        (lambda: fsapio.Scenario(), ValueError, "exactly one of goals"),
        (
            lambda: fsapio.Scenario([[0, 0, 0]], goals=[[1, 1, 1]], formations=[]),
            ValueError,
            "exactly one of goals",
        ),
        (
            lambda: fsapio.Formation([[0, 0]], [0, 0, 0], [1, 0, 0]),
            ValueError,
            "slots has shape (1, 2)",
        ),
        (
            lambda: fsapio.Scenario([[0, 0, 0]], goals=[[1, 1, 1]], obstacles=["x"]),
            TypeError,
            "obstacles[0] must be a fsapio.Cylinder",
        ),
        (
            lambda: fsapio.Scenario(
                formations=[fsapio.Formation([[0, 0, 0]], [0, 0, 0], [9, 0, 0], cruise_speed=0)]
            ),
            ValueError,
            "cruise_speed must be finite and > 0",
        ),
    ],
)
def test_bad_scenarios_are_clear_errors(call, error, message):
    with pytest.raises(error) as info:
        call()
    assert message in str(info.value)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: fsapio.Scenario.antipodal(radius=-200), "radius must be finite and > 0; got -200"),
        (lambda: fsapio.Scenario.antipodal(radius=0.0), "radius must be finite and > 0; got 0"),
        (
            lambda: fsapio.Scenario.antipodal(radius=float("nan")),
            "radius must be finite and > 0; got NaN",
        ),
        (lambda: fsapio.Scenario.antipodal(n=0), "n must be at least 1; got 0"),
        (lambda: fsapio.Scenario.antipodal(noise=-1.0), "noise must be finite and >= 0; got -1"),
        (lambda: fsapio.Scenario.corridor(gap=-500), "gap must be finite and > 0; got -500"),
        (lambda: fsapio.Scenario.corridor(gap=float("inf")), "gap must be finite and > 0; got inf"),
        (lambda: fsapio.Scenario.corridor(n=0), "n must be at least 1; got 0"),
        (
            lambda: fsapio.Scenario.crossing(perturbation=float("nan")),
            "perturbation must be finite and >= 0; got NaN",
        ),
        (lambda: fsapio.Scenario.crossing(n=0), "n must be at least 1; got 0"),
        (lambda: fsapio.Scenario.forest(n=0), "n must be at least 1; got 0"),
        (
            lambda: fsapio.Scenario.paper(perturbation=-1.0),
            "perturbation must be finite and >= 0; got -1",
        ),
    ],
)
def test_nonsense_builder_arguments_are_refused_by_name(build, message):
    with pytest.raises(fsapio.OutOfRangeError) as caught:
        build()
    assert str(caught.value) == message
    assert isinstance(caught.value, ValueError)


def test_a_time_step_longer_than_the_duration_is_refused():
    with pytest.raises(
        fsapio.InvalidArgumentError, match=r"^sim\.dt: must be at most sim\.duration"
    ):
        fsapio.Scenario.paper().with_parameters({"sim.dt": 500.0})
    short = fsapio.Scenario.paper().with_parameters({"sim.duration": 1.0, "sim.dt": 1.0})
    assert short.parameters()["sim.dt"] == 1.0
