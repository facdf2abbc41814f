"""fsapio.simulate and fsapio.Scenario: shapes, limits, determinism, errors."""

import numpy as np
import pytest

import fsapio


@pytest.fixture(scope="module")
def paper_run():
    return fsapio.simulate(fsapio.Scenario.paper(seed=1), controller="fsa-apf", record_every=1)


def test_result_arrays_have_the_documented_shapes(paper_run):
    r = paper_run
    t, n = r.scores.shape
    assert n == 8 and t == 4001
    assert r.times.shape == (t,) and r.times[0] == 0.0
    assert r.positions.shape == r.velocities.shape == (t, n, 3)
    assert r.zones.dtype == np.int8 and r.zones.shape == (t, n)
    # 8 + the two obstacle columns + the two closest-approach columns (safety.columns)
    assert r.indicators.shape == (t, n, 12)
    assert r.safety_model.feature_names == r.scenario.indicator_names
    assert np.all((r.scores >= 0) & (r.scores <= 1))
    np.testing.assert_array_equal(r.zones, np.stack([fsapio.zones(s) for s in r.scores]))


def test_speed_and_acceleration_limits_hold_in_every_step(paper_run):
    speed = np.linalg.norm(paper_run.velocities, axis=2)
    assert speed.max() <= 15.0 * (1 + 1e-12)
    acceleration = np.linalg.norm(np.diff(paper_run.velocities, axis=0), axis=2) / 0.05
    assert acceleration.max() <= 10.0 * (1 + 1e-9)


def test_metrics_are_finite_and_the_drones_make_progress(paper_run):
    m = paper_run.metrics
    assert all(np.isfinite(v) for v in m.values())
    assert m["collisions"] == 0
    assert 0.0 <= m["arrived_fraction"] <= 1.0
    flown = np.linalg.norm(np.diff(paper_run.positions, axis=0), axis=2).sum(axis=0).mean()
    assert abs(m["path_length"] - flown) < 1e-6 * flown
    assert flown > 1500.0
    assert abs(m["zone_safe"] + m["zone_alert"] + m["zone_high_risk"] - 1) < 1e-12


def test_recorded_scores_equal_the_frozen_frame_applied_to_recorded_indicators(paper_run):
    t = 1234
    rescored = paper_run.safety_model.score(paper_run.indicators[t])
    np.testing.assert_array_equal(rescored, paper_run.scores[t])


def test_a_scenario_can_be_named():
    a = fsapio.simulate("antipodal", controller="apf", record_every=100)
    b = fsapio.simulate(fsapio.Scenario.antipodal(), controller="apf", record_every=100)
    assert a.metrics == b.metrics
    with pytest.raises(TypeError, match=r"scenario must be a fsapio\.Scenario or a built-in"):
        fsapio.simulate(3)


def test_same_seed_gives_identical_arrays():
    s = fsapio.Scenario.crossing(n=3, seed=2)
    a = fsapio.simulate(s, controller="apf", seed=4, record_every=5)
    b = fsapio.simulate(s, controller="apf", seed=4, record_every=5)
    for name in ("times", "positions", "velocities", "scores", "zones", "indicators"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.metrics == b.metrics


def test_save_and_load_reproduce_the_run(tmp_path):
    r = fsapio.simulate(fsapio.Scenario.paper(seed=3), "fsa-apf", seed=2, record_every=10)
    path = r.save(tmp_path / "run.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]  # no temporary left
    q = fsapio.load(path)
    for name in ("times", "positions", "velocities", "scores", "zones", "indicators"):
        assert getattr(q, name).tobytes() == getattr(r, name).tobytes(), name
    assert q.metrics == r.metrics and q.scenario == r.scenario
    assert (q.controller, q.seed, q.record_every) == ("fsa-apf", 2, 10)
    again = fsapio.simulate(q.scenario, q.controller, q.seed, q.record_every)
    assert again.positions.tobytes() == r.positions.tobytes()


def test_record_every_thins_exactly():
    s = fsapio.Scenario.antipodal(n=6, radius=100.0)
    full = fsapio.simulate(s, controller="apf", record_every=1)
    thin = fsapio.simulate(s, controller="apf", record_every=7)
    np.testing.assert_array_equal(thin.positions, full.positions[::7])
    assert thin.metrics == full.metrics


def test_a_single_drone_with_a_goal_reaches_it():
    s = fsapio.Scenario([[0, 0, 50]], [[0, 0, 0]], goals=[[800, 0, 50]])
    r = fsapio.simulate(s, controller="apf", record_every=20)
    assert r.metrics["arrived_fraction"] == 1.0
    assert np.linalg.norm(r.positions[-1, 0] - [800, 0, 50]) < 10


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (
            lambda: fsapio.simulate(fsapio.Scenario.paper(), controller="orca2"),
            ValueError,
            "unknown controller 'orca2'",
        ),
        (
            lambda: fsapio.simulate(fsapio.Scenario.paper(), record_every=0),
            ValueError,
            "record_every must be at least 1",
        ),
        (lambda: fsapio.simulate("papers"), ValueError, "unknown scenario 'papers'"),
        (
            lambda: fsapio.Scenario([[0, 0, 50]], [[0, 0, 0]], goals=[[1, 2, 3], [4, 5, 6]]),
            ValueError,
            "goals has shape (2, 3); expected (1, 3) to match positions",
        ),
        (
            lambda: fsapio.Scenario(
                [[0, 0, 50]],
                [[0, 0, 0]],
                goals=[[900, 0, 50]],
                obstacles=[fsapio.Cylinder(0, 0, 20, 100)],
            ),
            ValueError,
            "drone 0 starts inside obstacle 0",
        ),
        (
            lambda: fsapio.Scenario(np.zeros((0, 3)), np.zeros((0, 3)), goals=np.zeros((0, 3))),
            ValueError,
            "no drones",
        ),
        (lambda: fsapio.Cylinder(0, 0, -5, 100), ValueError, "radius must be > 0"),
        (lambda: fsapio.Scenario.antipodal(n=0), ValueError, "n must be at least 1"),
    ],
)
def test_bad_input_is_a_clear_error(call, error, message):
    with pytest.raises(error, match=None) as info:
        call()
    assert message in str(info.value)


def test_per_snapshot_zoning_changes_the_control_but_not_the_recorded_frame():
    frame = fsapio.simulate(fsapio.Scenario.paper(perturbation=0.0), "apf").safety_model
    s = fsapio.Scenario.paper(seed=1)
    snap = s.with_parameters({"safety.per_snapshot": True})
    assert snap.parameters()["safety.per_snapshot"] is True
    assert s.parameters()["safety.per_snapshot"] is False
    frozen = fsapio.simulate(s, "fsa-apf", safety_model=frame)
    per_snapshot = fsapio.simulate(snap, "fsa-apf", safety_model=frame)
    assert frozen.positions.tobytes() != per_snapshot.positions.tobytes()
    t = 2000  # recorded scores stay in the frozen frame
    np.testing.assert_array_equal(
        per_snapshot.safety_model.score(per_snapshot.indicators[t]), per_snapshot.scores[t]
    )
    with pytest.raises(ValueError, match=r"safety\.per_snapshot must be 0"):
        s.with_parameters({"safety.per_snapshot": 0.5})
