"""fsapio.metrics (computed by the core) against the independent NumPy reference
(tests/support/proximity_reference.py), and its entries against the run metrics."""

from __future__ import annotations

import numpy as np
import pytest

import fsapio
from fsapio import _fsapio
from fsapio import metrics as proximity
from tests.support import proximity_reference as reference

CONFLICT, OBSTACLE_CONFLICT, BODY = 15.0, 10.0, 1.0


def swarm(seed: int, steps: int, n: int, side: float) -> np.ndarray:
    """A random walk of ``n`` drones in a box of ``side`` m, (steps, n, 3)."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(0.0, side, (1, n, 3))
    return start + np.cumsum(rng.normal(0.0, 1.5, (steps, n, 3)), axis=0)


def forest(seed: int, k: int, side: float) -> list[fsapio.Cylinder]:
    rng = np.random.default_rng(seed + 1000)
    return [
        fsapio.Cylinder(*rng.uniform(0.0, side, 2), rng.uniform(1.0, 8.0), rng.uniform(5.0, side))
        for _ in range(k)
    ]


def core_entries(positions, obstacles, radii=None):
    positions = np.asarray(positions, dtype=float)
    radii = np.full(positions.shape[1], BODY) if radii is None else radii
    collisions, conflicts = _fsapio.contact_entries(
        positions,
        radii,
        [c.as_tuple() for c in obstacles],
        conflict_distance=CONFLICT,
        obstacle_conflict_distance=OBSTACLE_CONFLICT,
    )
    return conflicts, collisions


def key_set(step, drone, other, with_obstacle) -> set[tuple[int, int, int, bool]]:
    return set(
        zip(step.tolist(), drone.tolist(), other.tolist(), with_obstacle.tolist(), strict=True)
    )


def assert_entries_match(core, expected: reference.ProximityEvents, near_tie):
    """Same entries, except drone–cylinder ones within 1e-9 m of their threshold: parry
    and the reference formula may round such a clearance to either side."""
    step, drone, other, with_obstacle, _ = core
    found = key_set(step, drone, other, with_obstacle)
    wanted = key_set(expected.step, expected.drone, expected.other, expected.with_obstacle)
    assert found == wanted or all(near_tie(key) for key in found ^ wanted)
    assert len(found) == len(step)  # no entry twice


CASES = [
    # (seed, steps, drones, side m, cylinders): n = 0, 1, 2; one step; brute force
    # (N ≤ 64) and the grid (N > 64) of both implementations.
    (0, 5, 0, 50.0, 3),
    (1, 5, 1, 50.0, 3),
    (2, 40, 2, 10.0, 2),
    (3, 1, 30, 40.0, 4),
    (4, 30, 40, 60.0, 5),
    (5, 12, 300, 150.0, 12),
    (6, 6, 1500, 300.0, 20),
]


@pytest.mark.parametrize(("seed", "steps", "n", "side", "k"), CASES)
def test_geometry_matches_the_numpy_reference(seed, steps, n, side, k):
    positions = swarm(seed, steps, n, side)
    obstacles = forest(seed, k, side)
    np.testing.assert_allclose(
        proximity.min_separation_per_step(positions),
        reference.min_separation_per_step(positions),
        rtol=1e-12,
    )
    np.testing.assert_allclose(
        proximity.min_clearance_per_step(positions, obstacles),
        reference.min_clearance_per_step(positions, obstacles),
        rtol=1e-9,
        atol=1e-9,
    )
    np.testing.assert_allclose(
        proximity.cylinder_clearance(positions, obstacles),
        reference.cylinder_clearance(positions, obstacles),
        atol=1e-9,
    )
    for distance in (2.0, 12.0):
        got = proximity.close_pairs(positions, distance)
        want = reference.close_pairs(positions, distance)
        for a, b in zip(got[:3], want[:3], strict=True):
            np.testing.assert_array_equal(a, b)
        np.testing.assert_allclose(got[3], want[3], rtol=1e-12)


@pytest.mark.parametrize(("seed", "steps", "n", "side", "k"), CASES)
def test_entries_match_the_numpy_reference(seed, steps, n, side, k):
    positions = swarm(seed, steps, n, side)
    obstacles = forest(seed, k, side)
    expected = reference.entries(
        positions, obstacles, [(CONFLICT, OBSTACLE_CONFLICT), (2 * BODY, BODY)]
    )
    clearance = reference.cylinder_clearance(positions, obstacles)

    def near(threshold):
        def tie(key):
            step, drone, other, with_obstacle = key
            return with_obstacle and abs(clearance[step, drone, other] - threshold) < 1e-9

        return tie

    conflicts, collisions = core_entries(positions, obstacles)
    assert_entries_match(conflicts, expected[0], near(OBSTACLE_CONFLICT))
    assert_entries_match(collisions, expected[1], near(BODY))
    if n >= 300:
        assert len(conflicts[0]) > 0 and conflicts[3].any() and len(collisions[0]) > 0


def test_ties_at_the_threshold_are_not_inside():
    # Separations of exactly 15 m and 2 m (collision at 2 r_body), exactly representable:
    # neither a conflict nor a collision, in the core as in the reference; 14 m is both
    # a conflict and, for drones 2-3 at 1.5 m, a collision.
    frame = np.array([[0.0, 0, 0], [15.0, 0, 0], [100.0, 0, 0], [101.5, 0, 0], [200.0, 0, 0]])
    frame = np.vstack([frame, frame[:1] + np.array([0.0, 2.0, 0.0])])
    positions = np.stack([frame, frame + np.array([0.0, 0.0, 1.0]), frame.copy()])
    conflicts, collisions = core_entries(positions, [])
    expected = reference.entries(positions, [], [(CONFLICT, OBSTACLE_CONFLICT), (2 * BODY, BODY)])
    assert key_set(*conflicts[:4]) == key_set(
        expected[0].step, expected[0].drone, expected[0].other, expected[0].with_obstacle
    )
    assert {(s, i, j) for s, i, j, _ in key_set(*conflicts[:4])} == {(0, 0, 5), (0, 2, 3)}
    assert {(s, i, j) for s, i, j, _ in key_set(*collisions[:4])} == {(0, 2, 3)}
    step, i, j, _ = proximity.close_pairs(positions, 15.0)
    assert (0, 0, 1) not in set(zip(step.tolist(), i.tolist(), j.tolist(), strict=True))


def test_collisions_add_the_two_radii():
    # Per-drone radii: a pair collides below r_i + r_j, a cylinder below r_i. The
    # reference has one radius for all drones; here a brute-force count over pairs.
    rng = np.random.default_rng(11)
    positions = swarm(11, 25, 20, 25.0)
    radii = rng.uniform(0.5, 3.0, 20)
    cylinder = fsapio.Cylinder(12.0, 12.0, 3.0, 30.0)
    _, collisions = core_entries(positions, [cylinder], radii)
    sep = np.linalg.norm(positions[:, :, None] - positions[:, None, :], axis=-1)
    inside = np.triu(sep < radii[:, None] + radii[None, :], 1)
    clearance = reference.cylinder_clearance(positions, [cylinder])[..., 0]
    cyl_inside = clearance < radii
    entered = inside & ~np.concatenate([np.zeros_like(inside[:1]), inside[:-1]])
    cyl_entered = cyl_inside & ~np.concatenate([np.zeros_like(cyl_inside[:1]), cyl_inside[:-1]])
    step, drone, other, with_obstacle, _ = collisions
    assert int(entered.sum()) > 0 and int(cyl_entered.sum()) > 0
    pairs = np.column_stack([step, drone, other])
    assert {tuple(row) for row in pairs[~with_obstacle].tolist()} == {
        tuple(row) for row in np.argwhere(entered).tolist()
    }
    assert {tuple(row) for row in pairs[with_obstacle, :2].tolist()} == {
        tuple(row) for row in np.argwhere(cyl_entered).tolist()
    }


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: proximity.close_pairs(np.zeros((3, 4)), 1.0), r"positions has shape \(3, 4\)"),
        (lambda: proximity.close_pairs(np.zeros((2, 4, 3)), 0.0), "distance must be"),
        (
            lambda: proximity.min_separation_per_step(np.full((2, 3, 3), np.nan)),
            r"positions\[0, 0, 0\] = NaN",
        ),
        (lambda: proximity.cylinder_clearance(np.zeros((4, 2)), []), "points has shape"),
        (
            lambda: _fsapio.contact_entries(
                np.zeros((2, 3, 3)),
                np.ones(2),
                [],
                conflict_distance=1.0,
                obstacle_conflict_distance=1.0,
            ),
            r"radii has shape \(2,\)",
        ),
        (
            lambda: _fsapio.contact_entries(
                np.zeros((2, 3, 3)),
                np.array([1.0, -1.0, 1.0]),
                [],
                conflict_distance=1.0,
                obstacle_conflict_distance=1.0,
            ),
            "radii must be",
        ),
    ],
)
def test_bad_input_names_the_argument(call, message):
    with pytest.raises(ValueError, match=message):
        call()


@pytest.mark.parametrize("scenario", ["crossing", "forest"])
def test_entries_of_a_run_are_what_the_metrics_count(scenario):
    # The crossing's 80 drones take the grid neighbour search (above 64 drones), the
    # forest's 40 the brute-force one, with cylinders; wide thresholds (collisions at
    # 32.8 / 30 m, within the starts' nearest 32.9 / 30.1 m) so that 25 s has entries of every kind.
    built = fsapio.Scenario.named(scenario, n=40, seed=3).with_parameters(
        {
            "sim.duration": 25.0,
            "metrics.conflict_distance": 45.0,
            "metrics.obstacle_conflict_distance": 150.0,
            "metrics.body_radius": 16.4 if scenario == "crossing" else 15.0,
            "apf.field": "paper",
        }
    )
    result = fsapio.simulate(built, "apf")
    conflicts, collisions = proximity.find_conflicts_and_collisions(result)
    metrics = result.metrics
    # Collisions at 34 m were starts overlapping, which no scenario may have now; the
    # bodies are just below the nearest start spacing, and a run may have none.
    assert metrics["conflicts"] > 0
    assert len(conflicts) == metrics["conflicts"]
    assert int((~conflicts.with_obstacle).sum()) == metrics["drone_conflicts"]
    assert int(conflicts.with_obstacle.sum()) == metrics["obstacle_conflicts"]
    assert len(collisions) == metrics["collisions"]
    if scenario == "forest":
        assert metrics["obstacle_conflicts"] > 0


def test_collision_entries_of_a_run_are_what_the_metrics_count() -> None:
    """Genuine collisions (no scenario may start overlapping): three non-cooperative
    drones fly their routes through one another, a head-on pair and a crosser, so every
    pair enters collision once; the entries found from the recording are those the
    run's metrics count."""
    positions = np.array([[-60.0, 0.0, 50.0], [60.0, 0.0, 50.0], [0.0, -60.0, 50.0]])
    goals = np.array([[60.0, 0.0, 50.0], [-60.0, 0.0, 50.0], [0.0, 60.0, 50.0]])
    scenario = fsapio.Scenario(
        positions,
        np.zeros_like(positions),
        goals=goals,
        radii=[2.0, 3.0, 4.0],
        cooperative=[False, False, False],
        parameters={"sim.duration": 30.0},
    )
    result = fsapio.simulate(scenario, "apf")
    conflicts, collisions = proximity.find_conflicts_and_collisions(result)
    assert result.metrics["collisions"] > 0
    assert len(collisions) == result.metrics["collisions"]
    assert len(conflicts) == result.metrics["conflicts"]


def test_absent_drones_are_left_out_of_their_steps() -> None:
    """A flight log's absent drone (an all-NaN row) does not count at the steps it is
    absent: the result equals that of the same steps without it; a partly NaN row is
    still refused by name."""
    rng = np.random.default_rng(7)
    positions = rng.uniform(0.0, 100.0, (12, 5, 3))
    gappy = positions.copy()
    gappy[4:9, 2] = np.nan
    gappy[10:, :] = np.nan  # nobody present
    separation = proximity.min_separation_per_step
    expected = separation(positions)
    expected[4:9] = separation(positions[4:9][:, [0, 1, 3, 4]])
    expected[10:] = np.inf
    np.testing.assert_array_equal(proximity.per_present_drones(gappy, separation), expected)
    cylinder = [fsapio.Cylinder(50.0, 50.0, 5.0, 200.0)]

    def clearance(p: np.ndarray) -> np.ndarray:
        return proximity.min_clearance_per_step(p, cylinder)

    clear = clearance(positions)
    clear[4:9] = clearance(positions[4:9][:, [0, 1, 3, 4]])
    clear[10:] = np.inf
    np.testing.assert_array_equal(proximity.per_present_drones(gappy, clearance), clear)
    partly = positions.copy()
    partly[3, 1, 0] = np.nan
    with pytest.raises(ValueError, match=r"positions\[3, 1, 0\] = NaN"):
        proximity.per_present_drones(partly, separation)
