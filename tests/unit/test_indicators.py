"""fsapio.indicators against the NumPy reference, igraph's Barrat clustering and exact cases."""

from __future__ import annotations

import igraph
import numpy as np
import pytest

import fsapio
from tests.support.formations import (
    as_dict,
    assert_indicators_close,
    boundary_formation,
    random_formation,
)
from tests.support.reference import (
    DISTANCE_FLOOR,
    INDICATOR_NAMES,
    neighbour_lists,
    reference_indicators,
    squared_distances,
    vectorised_indicators,
)

SIZES = [3, 4, 6, 9, 17, 40, 90, 200]
LOOP_REFERENCE_MAX_N = 60  # above this the (separately verified) vectorised reference is used


def expected_indicators(positions, velocities, **params):
    if len(positions) <= LOOP_REFERENCE_MAX_N:
        return reference_indicators(positions, velocities, **params)
    return vectorised_indicators(positions, velocities, **params)


def test_indicator_names_are_the_contract():
    assert fsapio.INDICATOR_NAMES == INDICATOR_NAMES


@pytest.mark.parametrize("n", SIZES)
@pytest.mark.parametrize("seed", range(5))
def test_matches_reference_on_random_formations(n, seed):
    positions, velocities = random_formation(np.random.default_rng(1000 * n + seed), n)
    result = fsapio.indicators(positions, velocities)
    assert_indicators_close(result, expected_indicators(positions, velocities))


def test_matches_reference_on_boundary_formation():
    positions, velocities = boundary_formation()
    result = fsapio.indicators(positions, velocities)
    assert_indicators_close(result, reference_indicators(positions, velocities))
    # the exact-R neighbour counts, the one-ulp-beyond one does not
    np.testing.assert_array_equal(result.degree, [5, 4, 2, 0, 4, 4, 4, 0, 1])


@pytest.mark.parametrize(
    "params",
    [
        {"perception_radius": 120.0},
        {"tau": 1.0},
        {"tau": 3.5},
        {"k_r": 0.0},
        {"k_r": 2.5, "d0": 30.0},
        {"perception_radius": 150.0, "d0": 400.0},  # d0 > R: only neighbours repel
        {"perception_radius": 1e5},  # everyone sees everyone
    ],
)
@pytest.mark.parametrize("seed", range(3))
def test_matches_reference_with_non_default_parameters(params, seed):
    positions, velocities = random_formation(np.random.default_rng(seed), 35)
    result = fsapio.indicators(positions, velocities, **params)
    assert_indicators_close(result, reference_indicators(positions, velocities, **params))


def test_exact_boundaries_with_non_default_radius_and_d0():
    positions = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 64.0], [0.0, 32.0, 0.0]])
    velocities = np.zeros((3, 3))
    result = fsapio.indicators(positions, velocities, perception_radius=64.0, d0=32.0)
    assert_indicators_close(
        result, reference_indicators(positions, velocities, perception_radius=64.0, d0=32.0)
    )
    np.testing.assert_array_equal(result.degree, [2, 1, 1])
    np.testing.assert_array_equal(result.max_repulsive_force, [0.0, 0.0, 0.0])  # d = d0: none


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("n", [5, 30, 120])
def test_clustering_matches_igraph_barrat(n, seed):
    positions, velocities = random_formation(np.random.default_rng(seed), n)
    lists = neighbour_lists(positions)
    distances = np.sqrt(squared_distances(positions))
    edges = [(i, int(j)) for i, nbrs in enumerate(lists) for j in nbrs if j > i]
    weights = [1.0 / max(distances[i, j], DISTANCE_FLOOR) for i, j in edges]
    graph = igraph.Graph(n=n, edges=edges, edge_attrs={"weight": weights})
    expected = graph.transitivity_local_undirected(weights="weight", mode="zero")
    got = fsapio.indicators(positions, velocities).clustering
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12)


def test_empty_formation():
    result = fsapio.indicators(np.zeros((0, 3)), np.zeros((0, 3)))
    assert len(result) == 0
    for name in INDICATOR_NAMES:
        assert getattr(result, name).shape == (0,)
        assert getattr(result, name).dtype == np.float64
    assert result.matrix().shape == (0, 8)
    assert result.max_potential_energy == 0.0
    assert result.mean_clustering == 0.0


def test_single_drone_has_all_zero_indicators():
    result = fsapio.indicators(np.array([[1.0, 2.0, 3.0]]), np.array([[4.0, 5.0, 6.0]]))
    assert len(result) == 1
    np.testing.assert_array_equal(result.matrix(), np.zeros((1, 8)))
    assert result.max_potential_energy == 0.0
    assert result.mean_clustering == 0.0


@pytest.mark.parametrize("distance", [50.0, 150.0, 200.0, 250.0, 300.0, 0.05, 0.0])
def test_two_drones_closed_form(distance):
    positions = np.array([[10.0, -20.0, 30.0], [10.0 + distance, -20.0, 30.0]])
    velocities = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    radius, d0, k_r = 300.0, 200.0, 15.0
    result = fsapio.indicators(positions, velocities)
    d_eff = max(distance, DISTANCE_FLOOR)
    closing = 2.0 if distance > 0 else 0.0
    energy = (1 / d_eff - 1 / radius) ** 2
    repulsion = k_r * (1 / d_eff - 1 / d0) / d_eff**2 if distance < d0 else 0.0
    unit_force = repulsion if distance > 0 else 0.0
    expected = [closing, energy, unit_force, repulsion, 1.0, 1 / d_eff, 1 / (2 * d_eff), 0.0]
    for name, value in zip(INDICATOR_NAMES, expected, strict=True):
        np.testing.assert_allclose(getattr(result, name), [value, value], rtol=1e-12, err_msg=name)
    assert result.max_potential_energy == pytest.approx(energy, rel=1e-12)
    assert result.mean_clustering == 0.0


def test_two_drones_beyond_radius_do_not_interact():
    positions = np.array([[0.0, 0.0, 0.0], [0.0, np.nextafter(300.0, np.inf), 0.0]])
    result = fsapio.indicators(positions, np.ones((2, 3)))
    np.testing.assert_array_equal(result.matrix(), np.zeros((2, 8)))


def test_result_container_api():
    positions, velocities = random_formation(np.random.default_rng(3), 12)
    result = fsapio.indicators(positions, velocities)
    assert len(result) == 12
    assert result.names == fsapio.INDICATOR_NAMES
    matrix = result.matrix()
    assert matrix.shape == (12, 8)
    assert matrix.dtype == np.float64
    for column, name in enumerate(INDICATOR_NAMES):
        values = getattr(result, name)
        assert values.shape == (12,)
        assert values.dtype == np.float64
        np.testing.assert_array_equal(matrix[:, column], values)
        np.testing.assert_array_equal(result[name], values)
    assert result.max_potential_energy == pytest.approx(float(result.potential_energy.max()))
    assert result.mean_clustering == pytest.approx(float(result.clustering.mean()))
    with pytest.raises(KeyError):
        result["no_such_indicator"]


def test_accepts_non_contiguous_arrays_and_leaves_inputs_untouched():
    positions, velocities = random_formation(np.random.default_rng(4), 20)
    expected = reference_indicators(positions, velocities)
    fortran = np.asfortranarray(positions), np.asfortranarray(velocities)
    strided = np.repeat(positions, 2, axis=0)[::2], np.repeat(velocities, 2, axis=0)[::2]
    for p, v in (fortran, strided):
        before = p.copy(), v.copy()
        assert_indicators_close(fsapio.indicators(p, v), expected)
        np.testing.assert_array_equal(p, before[0])
        np.testing.assert_array_equal(v, before[1])


# --------------------------------------------------------------------- max_neighbors cap


@pytest.mark.parametrize("cap", [1, 2, 3, 5, 10])
@pytest.mark.parametrize("seed", range(4))
def test_capped_degree_is_min_of_cap_and_uncapped(cap, seed):
    positions, velocities = random_formation(np.random.default_rng(seed), 80)
    uncapped = fsapio.indicators(positions, velocities).degree
    capped = fsapio.indicators(positions, velocities, max_neighbors=cap).degree
    assert capped.max() <= cap
    np.testing.assert_array_equal(capped, np.minimum(uncapped, cap))


@pytest.mark.parametrize("n", [3, 12, 50])
def test_cap_at_least_n_equals_uncapped(n):
    positions, velocities = random_formation(np.random.default_rng(n), n)
    uncapped = as_dict(fsapio.indicators(positions, velocities))
    for cap in (n - 1, n, 10 * n):
        capped = fsapio.indicators(positions, velocities, max_neighbors=cap)
        assert_indicators_close(capped, uncapped, rtol=1e-12)


@pytest.mark.parametrize("cap", [1, 2, 3, 6])
@pytest.mark.parametrize("n", SIZES)
def test_capped_matches_capped_reference(cap, n):
    positions, velocities = random_formation(np.random.default_rng(77 + n), n)
    result = fsapio.indicators(positions, velocities, max_neighbors=cap)
    expected = expected_indicators(positions, velocities, max_neighbors=cap)
    assert_indicators_close(result, expected)


def test_cap_breaks_distance_ties_by_lower_index():
    # four drones exactly 100 m from drone 0; only 3 and 4 approach it
    positions = np.array(
        [[0, 0, 0], [100, 0, 0], [-100, 0, 0], [0, 100, 0], [0, -100, 0]], dtype=np.float64
    )
    velocities = np.array([[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, -5, 0], [0, 5, 0]], np.float64)
    result = fsapio.indicators(positions, velocities, max_neighbors=2)
    assert_indicators_close(result, reference_indicators(positions, velocities, max_neighbors=2))
    assert result.degree[0] == 2
    assert result.approach_rate[0] == 0.0  # kept 1 and 2, not the approaching 3 and 4
    uncapped = fsapio.indicators(positions, velocities)
    assert uncapped.approach_rate[0] == pytest.approx(5.0)


def test_capped_clustering_uses_the_neighbours_capped_lists():
    # a tight triangle 0-1-2 plus drone 3 close to 1: with cap 2, drone 1 keeps {3, 0 or 2}
    positions = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [5.0, 9.0, 0.0], [12.0, 0.0, 0.0]])
    velocities = np.zeros((4, 3))
    result = fsapio.indicators(positions, velocities, max_neighbors=2)
    expected = reference_indicators(positions, velocities, max_neighbors=2)
    assert_indicators_close(result, expected)
    # drone 0 keeps {1, 2}; 2 ∈ N_1 fails (1 keeps {3, 0}) but 1 ∈ N_2 holds: one ordered pair
    assert result.clustering[0] == pytest.approx(0.5, rel=1e-12)
