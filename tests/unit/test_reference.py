"""The reference itself: loop vs vectorised, vs igraph's Barrat, vs scikit-learn's PCA.

These tests do not need fsapio; they make sure the yardstick the other tests use is right.
"""

from __future__ import annotations

import igraph
import numpy as np
import pytest
from sklearn.decomposition import PCA

from tests.support.formations import (
    assert_indicators_close,
    boundary_formation,
    correlated_matrix,
    random_formation,
)
from tests.support.reference import (
    DISTANCE_FLOOR,
    neighbour_lists,
    orient,
    reference_fit,
    reference_indicators,
    reference_pca_score,
    squared_distances,
    standardise,
    vectorised_indicators,
)


def igraph_barrat(positions, perception_radius=300.0):
    """igraph's Barrat clustering on the graph d_ij ≤ R with weights 1/max(d_ij, floor)."""
    lists = neighbour_lists(positions, perception_radius)
    distances = np.sqrt(squared_distances(positions))
    edges = [(i, int(j)) for i, nbrs in enumerate(lists) for j in nbrs if j > i]
    weights = [1.0 / max(distances[i, j], DISTANCE_FLOOR) for i, j in edges]
    graph = igraph.Graph(n=len(positions), edges=edges, edge_attrs={"weight": weights})
    return np.array(graph.transitivity_local_undirected(weights="weight", mode="zero"))


@pytest.mark.parametrize("n", [3, 5, 8, 13, 40, 120])
@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("max_neighbors", [None, 1, 2, 4])
def test_vectorised_matches_loop(n, seed, max_neighbors):
    positions, velocities = random_formation(np.random.default_rng(seed), n)
    loop = reference_indicators(positions, velocities, max_neighbors=max_neighbors)
    fast = vectorised_indicators(positions, velocities, max_neighbors=max_neighbors)
    assert_indicators_close(fast, loop, rtol=1e-12)


@pytest.mark.parametrize(
    "params",
    [
        {"perception_radius": 120.0, "tau": 1.5, "k_r": 3.0, "d0": 40.0},
        {"perception_radius": 500.0, "tau": 3.0, "k_r": 0.0, "d0": 800.0},
    ],
)
def test_vectorised_matches_loop_with_other_parameters(params):
    positions, velocities = random_formation(np.random.default_rng(7), 30)
    loop = reference_indicators(positions, velocities, **params)
    assert_indicators_close(vectorised_indicators(positions, velocities, **params), loop, 1e-12)


@pytest.mark.parametrize("n", [0, 1, 2])
def test_vectorised_handles_tiny_formations(n):
    positions, velocities = np.arange(3.0 * n).reshape(n, 3), np.zeros((n, 3))
    loop = reference_indicators(positions, velocities)
    assert_indicators_close(vectorised_indicators(positions, velocities), loop, rtol=0.0)


@pytest.mark.parametrize("seed", range(4))
def test_reference_clustering_matches_igraph(seed):
    positions, velocities = random_formation(np.random.default_rng(seed), 60)
    expected = igraph_barrat(positions)
    got = reference_indicators(positions, velocities)["clustering"]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-14)


def test_reference_boundary_semantics():
    result = reference_indicators(*boundary_formation())
    # drone 0 sees 1 (exactly d0), 2 (exactly R), 4, 5, 6; not 3 (one ulp beyond R)
    np.testing.assert_array_equal(result["degree"], [5, 4, 2, 0, 4, 4, 4, 0, 1])
    assert result["weighted_degree"][0] == pytest.approx(1 / 200 + 1 / 300 + 2 / 150 + 1 / 150)
    # the pair exactly d0 apart does not repel: drone 1's only repelling neighbours are 50 m away
    assert result["max_repulsive_force"][1] == pytest.approx(15.0 * (1 / 50 - 1 / 200) / 50**2)
    # coincident drones 4 and 5 and drone 6 (0.05 m away) use the 0.1 m floor
    floor_magnitude = 15.0 * (1 / DISTANCE_FLOOR - 1 / 200) / DISTANCE_FLOOR**2
    assert result["max_repulsive_force"][4] == pytest.approx(floor_magnitude)
    # drone 6 is pushed by 4 and 5 in the same direction; the coincident pair 4/5 only by 6
    assert result["repulsive_force"][6] == pytest.approx(2 * floor_magnitude)
    assert result["repulsive_force"][4] == pytest.approx(floor_magnitude)
    # drone 0 (v = +x) closes on drone 1 (v = -x) at 2 m/s
    assert result["approach_rate"][0] == pytest.approx(2.0)
    assert result["potential_energy"][2] == 0.0  # both neighbours exactly at R
    assert result["clustering"][2] == 0.0  # 0 and 8 are not neighbours


def test_approach_rate_is_negative_when_every_neighbour_recedes():
    positions = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    velocities = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    np.testing.assert_array_equal(reference_indicators(positions, velocities)["approach_rate"], -2)


@pytest.mark.parametrize(("k", "m"), [(12, 3), (50, 8), (300, 8), (9, 8), (40, 5)])
@pytest.mark.parametrize("threshold", [0.5, 0.9, 0.99, 1.0])
def test_reference_pca_matches_sklearn(k, m, threshold):
    y = correlated_matrix(np.random.default_rng(k * m), k, m)
    model = reference_fit(y, threshold)
    standardised = standardise(y, model.means, model.stds, model.constant)
    np.testing.assert_allclose(standardised.std(axis=0, ddof=1), 1.0, rtol=1e-12)
    pca = PCA(n_components=m, svd_solver="full").fit(standardised)
    np.testing.assert_allclose(
        model.explained_variance_ratio, pca.explained_variance_ratio_, rtol=1e-10, atol=1e-14
    )
    oriented = np.array([orient(row) for row in pca.components_]).T[:, : model.n_components]
    np.testing.assert_allclose(model.loadings, oriented, atol=1e-9)
    raw = standardised @ oriented @ pca.explained_variance_ratio_[: model.n_components]
    np.testing.assert_allclose(model.raw_scores, raw, rtol=1e-9, atol=1e-12)
    assert model.scores.min() == 0.0
    assert model.scores.max() == 1.0


def test_reference_pca_small_and_degenerate_inputs():
    assert reference_pca_score(np.zeros((0, 4))).shape == (0,)
    np.testing.assert_array_equal(reference_pca_score(np.ones((1, 4))), [0.0])
    np.testing.assert_array_equal(reference_pca_score(np.full((6, 4), 2.5)), np.zeros(6))
