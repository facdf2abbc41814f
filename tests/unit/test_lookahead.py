"""fsapio.lookahead_cost and fsapio.optimise_direction on one snapshot: the fusion never
worsens the cost and keeps |a|, determinism by seed, the evaluation budget, H = 0 gives
the drone's current score, the GIL is released, and every error path."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import fsapio

NAN, INF = float("nan"), float("inf")
CYLINDERS = (fsapio.Cylinder(40.0, 0.0, 20.0, 300.0), fsapio.Cylinder(-150.0, 80.0, 30.0, 120.0))


def cluster(n, seed, obstacles=()):
    """n drones in a 250 m ball around drone 0 at (0, 0, 150), speeds below v_max, and a
    frame fitted on their own indicator rows."""
    rng = np.random.default_rng(seed)
    directions = rng.standard_normal((n, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    positions = directions * 250.0 * rng.uniform(0.05, 1.0, (n, 1)) ** (1 / 3)
    positions[0] = 0.0
    positions[:, 2] += 150.0
    velocities = rng.uniform(-5.0, 5.0, (n, 3))
    matrix = fsapio.indicators(positions, velocities, obstacles=obstacles).matrix()
    return positions, velocities, fsapio.SafetyModel.fit(matrix)


@pytest.fixture(scope="module")
def swarm():
    return cluster(25, seed=3)


@pytest.fixture(scope="module")
def swarm_with_obstacles():
    return cluster(25, seed=4, obstacles=CYLINDERS)


def toward_nearest(positions, index, magnitude=8.0):
    gaps = positions - positions[index]
    gaps[index] = np.inf
    nearest = np.argmin(np.linalg.norm(gaps, axis=1))
    gap = positions[nearest] - positions[index]
    return magnitude * gap / np.linalg.norm(gap)


@pytest.mark.parametrize("variant", ["improved", "canonical"])
@pytest.mark.parametrize("index", [0, 3, 11])
def test_fusion_never_worsens_the_cost_and_keeps_the_magnitude(swarm, variant, index):
    positions, velocities, model = swarm
    a = toward_nearest(positions, index)
    r = fsapio.optimise_direction(positions, velocities, index, a, model, variant=variant, seed=5)
    cost = fsapio.lookahead_cost(positions, velocities, index, r.acceleration, model)
    assert r.apf_cost == fsapio.lookahead_cost(positions, velocities, index, a, model)
    assert cost <= r.apf_cost
    assert r.best_cost <= r.apf_cost
    assert np.linalg.norm(r.acceleration) == pytest.approx(np.linalg.norm(a), rel=1e-12)
    assert np.linalg.norm(r.u_best) == pytest.approx(1.0, rel=1e-12)
    if r.improved:
        np.testing.assert_allclose(r.acceleration, np.linalg.norm(a) * r.u_best, rtol=1e-12)
        assert cost == pytest.approx(r.best_cost, abs=1e-12)
    else:
        np.testing.assert_array_equal(r.acceleration, a)
    # The repaired PIO skips unmoved pigeons and stops a converged flock: at most the budget.
    assert 0 < r.nfev <= {"improved": 2269, "canonical": 2116}[variant]


def test_pio_improves_an_accelerating_into_a_neighbour(swarm):
    positions, velocities, model = swarm
    a = toward_nearest(positions, 0, magnitude=10.0)
    r = fsapio.optimise_direction(positions, velocities, 0, a, model)
    assert r.improved and r.best_cost < r.apf_cost
    assert np.dot(r.u_best, a) < np.dot(a, a) / np.linalg.norm(a)  # it turned away


def test_obstacles_and_a_ten_column_frame(swarm_with_obstacles):
    positions, velocities, model = swarm_with_obstacles
    assert model.n_features == 10
    a = np.array([8.0, 0.0, 0.0])  # toward the first cylinder
    r = fsapio.optimise_direction(positions, velocities, 0, a, model, obstacles=CYLINDERS)
    assert r.best_cost <= r.apf_cost
    cost = fsapio.lookahead_cost(
        positions, velocities, 0, r.acceleration, model, obstacles=CYLINDERS
    )
    assert cost <= r.apf_cost


def test_the_same_seed_gives_the_same_result_and_seeds_differ(swarm):
    positions, velocities, model = swarm
    a = toward_nearest(positions, 2)

    def run(seed):
        return fsapio.optimise_direction(positions, velocities, 2, a, model, seed=seed)

    first, again = run(11), run(11)
    np.testing.assert_array_equal(first.acceleration, again.acceleration)
    np.testing.assert_array_equal(first.u_best, again.u_best)
    assert (first.best_cost, first.apf_cost, first.nfev) == (
        again.best_cost,
        again.apf_cost,
        again.nfev,
    )
    others = [run(seed).u_best for seed in (12, 13, 14)]
    assert any(not np.array_equal(u, first.u_best) for u in others)


def test_a_zero_command_is_returned_unchanged_without_search(swarm):
    positions, velocities, model = swarm
    r = fsapio.optimise_direction(positions, velocities, 0, np.zeros(3), model)
    np.testing.assert_array_equal(r.acceleration, np.zeros(3))
    np.testing.assert_array_equal(r.u_best, np.zeros(3))
    assert r.nfev == 0 and r.best_cost == r.apf_cost and not r.improved
    assert r.apf_cost == fsapio.lookahead_cost(positions, velocities, 0, np.zeros(3), model)


@pytest.mark.parametrize("with_obstacles", [False, True])
def test_a_zero_horizon_gives_the_current_score(swarm, swarm_with_obstacles, with_obstacles):
    positions, velocities, model = swarm_with_obstacles if with_obstacles else swarm
    obstacles = CYLINDERS if with_obstacles else ()
    assert np.linalg.norm(velocities, axis=1).max() < 15.0  # below v_max: no speed clip
    rows = fsapio.indicators(positions, velocities, obstacles=obstacles).matrix()
    scores = model.score(rows)
    rng = np.random.default_rng(0)
    for i in range(len(positions)):
        a = rng.uniform(-20.0, 20.0, 3)
        cost = fsapio.lookahead_cost(
            positions, velocities, i, a, model, horizon=0.0, obstacles=obstacles
        )
        assert cost == pytest.approx(scores[i], abs=1e-12), i


def test_the_cost_responds_to_the_horizon_and_the_limits(swarm):
    positions, velocities, model = swarm
    a = toward_nearest(positions, 0, magnitude=10.0)
    costs = [fsapio.lookahead_cost(positions, velocities, 0, a, model, horizon=h) for h in (0, 1)]
    assert costs[1] != costs[0]
    assert fsapio.lookahead_cost(positions, velocities, 0, -a, model) != costs[1]
    # a is clipped to a_max before it is applied: 10 and 1000 m/s² act alike.
    assert fsapio.lookahead_cost(positions, velocities, 0, 100.0 * a, model) == pytest.approx(
        costs[1], abs=1e-12
    )
    assert fsapio.lookahead_cost(positions, velocities, 0, 0.5 * a, model) != costs[1]


def test_the_gil_is_released(swarm):
    # Another Python thread must make progress while the call runs in Rust. No timing
    # is asserted: the main thread only counts loop turns while the worker is inside
    # the call, which stays ~0 if the GIL is held for the whole call. 600 neighbours make
    # the call last ~0.15 s (with 100 it took 2 ms, shorter than the main thread's
    # wake-up, and the count was 0 with the GIL released).
    positions, velocities, model = cluster(601, seed=8)
    a = toward_nearest(positions, 0)
    inside = threading.Event()
    done = threading.Event()

    def call():
        inside.set()
        fsapio.optimise_direction(positions, velocities, 0, a, model)
        done.set()

    worker = threading.Thread(target=call)
    worker.start()
    inside.wait()
    turns = 0
    while not done.is_set():
        turns += 1
    worker.join()
    assert turns > 50, turns


def test_refinement_repr(swarm):
    positions, velocities, model = swarm
    r = fsapio.optimise_direction(positions, velocities, 0, [1.0, 0.0, 0.0], model)
    assert repr(r).startswith("Refinement(acceleration=array(") and f"nfev={r.nfev}" in repr(r)


# Error paths --------------------------------------------------------------------------


def call_both(positions, velocities, index, acceleration, model, **kw):
    """Runs both functions with the same arguments; returns their two exceptions."""
    errors = []
    for function in (fsapio.lookahead_cost, fsapio.optimise_direction):
        with pytest.raises((ValueError, TypeError)) as info:
            function(positions, velocities, index, acceleration, model, **kw)
        errors.append(info)
    return errors


@pytest.mark.parametrize(
    ("change", "kind", "message"),
    [
        (lambda p, v, a: (p[:, :2], v, 0, a, {}), ValueError, r"positions has shape \(25, 2\)"),
        (lambda p, v, a: (p, v[:-1], 0, a, {}), ValueError, "velocities has shape"),
        (lambda p, v, a: (p, v, 25, a, {}), ValueError, r"index: must be in \[0, 25\)"),
        (lambda p, v, a: (p, v, -1, a, {}), ValueError, "index must be a non-negative"),
        (lambda p, v, a: (p, v, True, a, {}), TypeError, "index must be an integer"),
        (lambda p, v, a: (p, v, 1.5, a, {}), TypeError, "index must be an integer"),
        (lambda p, v, a: (p, v, 0, a[:2], {}), ValueError, r"acceleration has shape \(2,\)"),
        (lambda p, v, a: (p, v, 0, [a], {}), ValueError, r"acceleration has shape \(1, 3\)"),
        (
            lambda p, v, a: (p, v, 0, [NAN, 0.0, 0.0], {}),
            ValueError,
            r"acceleration contains a non-finite value \(NaN\)",
        ),
        (
            lambda p, v, a: (np.where(np.arange(25)[:, None] == 4, INF, p), v, 0, a, {}),
            ValueError,
            r"positions contains a non-finite value \(inf\) at row 4",
        ),
        (
            lambda p, v, a: (p, np.where(np.arange(25)[:, None] == 2, NAN, v), 0, a, {}),
            ValueError,
            "velocities contains a non-finite value",
        ),
        (lambda p, v, a: (p, v, 0, a, {"horizon": -1.0}), ValueError, "horizon must be"),
        (lambda p, v, a: (p, v, 0, a, {"horizon": INF}), ValueError, "horizon must be"),
        (lambda p, v, a: (p, v, 0, a, {"v_max": 0.0}), ValueError, "v_max must be finite and > 0"),
        (lambda p, v, a: (p, v, 0, a, {"a_max": NAN}), ValueError, "a_max must be finite and > 0"),
        (
            lambda p, v, a: (p, v, 0, a, {"perception_radius": 0.0}),
            ValueError,
            "perception_radius must be",
        ),
        (lambda p, v, a: (p, v, 0, a, {"tau": -2.0}), ValueError, "tau must be"),
        (lambda p, v, a: (p, v, 0, a, {"d0": "far"}), TypeError, "d0 must be a real number"),
        (
            lambda p, v, a: (p, v, 0, a, {"obstacles": CYLINDERS}),
            ValueError,
            "safety_model: has 8 features, but the indicator rows have 10 when obstacles",
        ),
        (
            lambda p, v, a: (p, v, 0, a, {"obstacles": [(1.0, 2.0, 3.0, 4.0)]}),
            TypeError,
            r"obstacles\[0\] must be a fsapio.Cylinder",
        ),
        (lambda p, v, a: (p, "x", 0, a, {}), TypeError, "velocities must be an array"),
    ],
)
def test_bad_arguments_are_named(swarm, change, kind, message):
    positions, velocities, model = swarm
    p, v, index, a, kw = change(positions.copy(), velocities.copy(), np.array([1.0, 2.0, 3.0]))
    for info in call_both(p, v, index, a, model, **kw):
        # the native errors are subclasses of ValueError (fsapio.FsapioError's family)
        assert issubclass(info.type, kind)
        assert info.match(message)


def test_a_ten_column_frame_needs_obstacles(swarm_with_obstacles):
    positions, velocities, model = swarm_with_obstacles
    for info in call_both(positions, velocities, 0, [1.0, 0.0, 0.0], model):
        assert issubclass(info.type, ValueError)
        assert info.match("safety_model: has 10 features, but the indicator rows have 8 when no")


def test_the_model_variant_and_seed_are_checked(swarm):
    positions, velocities, model = swarm
    a = [1.0, 0.0, 0.0]
    for function in (fsapio.lookahead_cost, fsapio.optimise_direction):
        with pytest.raises(TypeError, match=r"safety_model must be a fsapio\.SafetyModel"):
            function(positions, velocities, 0, a, model._native)
    with pytest.raises(ValueError, match="variant must be 'improved' or 'canonical'; got 'pso'"):
        fsapio.optimise_direction(positions, velocities, 0, a, model, variant="pso")
    with pytest.raises(ValueError, match="seed must be in"):
        fsapio.optimise_direction(positions, velocities, 0, a, model, seed=-1)
    with pytest.raises(TypeError, match="seed must be an integer"):
        fsapio.optimise_direction(positions, velocities, 0, a, model, seed=1.0)


def test_a_lone_drone_and_an_empty_swarm(swarm):
    _, _, model = swarm
    lone = fsapio.optimise_direction(
        [[0.0, 0.0, 50.0]], [[1.0, 0.0, 0.0]], 0, [1.0, 0.0, 0.0], model
    )
    assert 0 < lone.nfev <= 2269 and lone.best_cost <= lone.apf_cost
    with pytest.raises(ValueError, match=r"index: must be in \[0, 0\)"):
        fsapio.lookahead_cost(np.zeros((0, 3)), np.zeros((0, 3)), 0, [1.0, 0.0, 0.0], model)
