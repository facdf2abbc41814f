"""fsapio.pca_score and the fitted PCA frame against scikit-learn and the NumPy reference."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.decomposition import PCA

import fsapio
from tests.support.formations import correlated_matrix, random_formation
from tests.support.reference import components_to_keep, orient, reference_fit, reference_pca_score

SHAPES = [(6, 3), (12, 3), (40, 5), (9, 8), (100, 8), (500, 8)]
THRESHOLDS = [0.3, 0.9, 0.99, 1.0]


def sklearn_frame(matrix, variance_threshold):
    """Explained ratio, oriented kept loadings and normalised scores via scikit-learn."""
    standardised = (matrix - matrix.mean(axis=0)) / matrix.std(axis=0, ddof=1)
    pca = PCA(n_components=matrix.shape[1], svd_solver="full").fit(standardised)
    ratio = pca.explained_variance_ratio_
    kept = components_to_keep(ratio, variance_threshold)
    loadings = np.array([orient(row) for row in pca.components_[:kept]]).T
    raw = standardised @ loadings @ ratio[:kept]
    scores = (raw - raw.min()) / (raw.max() - raw.min())
    return ratio, kept, loadings, scores


@pytest.mark.parametrize(("k", "m"), SHAPES)
@pytest.mark.parametrize("threshold", THRESHOLDS)
def test_matches_sklearn(k, m, threshold):
    matrix = correlated_matrix(np.random.default_rng(31 * k + m), k, m)
    ratio, kept, loadings, scores = sklearn_frame(matrix, threshold)
    model = fsapio.SafetyModel.fit(matrix, variance_threshold=threshold)
    np.testing.assert_allclose(model.explained_variance_ratio, ratio, rtol=1e-9, atol=1e-13)
    assert model.n_components == kept
    assert model.loadings.shape == (m, kept)
    np.testing.assert_allclose(model.loadings, loadings, atol=1e-9)
    np.testing.assert_allclose(fsapio.pca_score(matrix, threshold), scores, atol=1e-9)


@pytest.mark.parametrize(("k", "m"), SHAPES)
@pytest.mark.parametrize("threshold", THRESHOLDS)
def test_matches_reference(k, m, threshold):
    matrix = correlated_matrix(np.random.default_rng(k + 7 * m), k, m)
    expected = reference_pca_score(matrix, threshold)
    np.testing.assert_allclose(fsapio.pca_score(matrix, threshold), expected, atol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_matches_reference_on_indicator_matrices(seed):
    positions, velocities = random_formation(np.random.default_rng(seed), 60)
    matrix = fsapio.indicators(positions, velocities).matrix()
    np.testing.assert_allclose(fsapio.pca_score(matrix), reference_pca_score(matrix), atol=1e-9)


def test_default_threshold_is_0_9():
    matrix = correlated_matrix(np.random.default_rng(5), 30, 6)
    np.testing.assert_array_equal(fsapio.pca_score(matrix), fsapio.pca_score(matrix, 0.9))


def test_explained_ratio_is_descending_and_sums_to_one():
    model = fsapio.SafetyModel.fit(correlated_matrix(np.random.default_rng(2), 50, 8))
    ratio = model.explained_variance_ratio
    assert ratio.shape == (8,)
    assert np.all(np.diff(ratio) <= 0)
    assert np.all(ratio >= 0)
    assert ratio.sum() == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_threshold_one_keeps_only_the_rank(seed):
    # a dependent column makes one eigenvalue zero up to round-off; with mu = 1 the rule
    # "cumulative ratio >= mu - 1e-12" must stop at the rank instead of taking it as well
    base = correlated_matrix(np.random.default_rng(seed), 30, 4)
    matrix = np.column_stack([base, base[:, 0] + base[:, 1]])
    model = fsapio.SafetyModel.fit(matrix, variance_threshold=1.0)
    assert model.n_components == 4
    assert model.loadings.shape == (5, 4)
    assert np.all(model.explained_variance_ratio >= 0.0)
    assert model.explained_variance_ratio[-1] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(
        fsapio.pca_score(matrix, 1.0), reference_pca_score(matrix, 1.0), atol=1e-9
    )


def test_loadings_follow_the_sign_rule():
    model = fsapio.SafetyModel.fit(correlated_matrix(np.random.default_rng(9), 80, 8), 1.0)
    sums = model.loadings.sum(axis=0)
    assert np.all(sums >= 0)
    np.testing.assert_allclose(np.linalg.norm(model.loadings, axis=0), 1.0, rtol=1e-12)


def test_constant_columns_are_ignored():
    rng = np.random.default_rng(11)
    informative = correlated_matrix(rng, 40, 4)
    constant = np.full(40, 3.7)
    nearly_constant = 1e6 + 1e-7 * rng.standard_normal(40)  # std ≤ 1e-12 · |mean|
    matrix = np.column_stack([informative[:, :2], constant, informative[:, 2:], nearly_constant])
    expected = fsapio.pca_score(informative)
    np.testing.assert_allclose(fsapio.pca_score(matrix), expected, atol=1e-9)
    np.testing.assert_allclose(fsapio.pca_score(matrix), reference_pca_score(matrix), atol=1e-9)
    model = fsapio.SafetyModel.fit(matrix)
    np.testing.assert_allclose(model.loadings[[2, 5], :], 0.0, atol=1e-12)
    np.testing.assert_allclose(model.explained_variance_ratio[-2:], 0.0, atol=1e-12)


def test_small_but_informative_column_is_kept():
    rng = np.random.default_rng(12)
    informative = correlated_matrix(rng, 40, 3)
    matrix = np.column_stack([informative, 1e6 + 1e-3 * rng.standard_normal(40)])
    model = fsapio.SafetyModel.fit(matrix, 1.0)
    assert model.explained_variance_ratio[-1] > 1e-6
    np.testing.assert_allclose(fsapio.pca_score(matrix), reference_pca_score(matrix), atol=1e-9)


def test_single_column_is_min_max_of_the_column():
    column = np.array([3.0, -1.0, 7.0, 2.5, 0.0])
    expected = (column - column.min()) / (column.max() - column.min())
    np.testing.assert_allclose(fsapio.pca_score(column[:, None]), expected, rtol=1e-12)


def test_two_rows():
    matrix = np.array([[1.0, 5.0, -2.0], [3.0, 4.0, 0.0]])  # column sums of v: 1 - 1 + 1 > 0
    np.testing.assert_allclose(fsapio.pca_score(matrix), reference_pca_score(matrix), atol=1e-12)
    np.testing.assert_allclose(fsapio.pca_score(matrix), [0.0, 1.0], atol=1e-12)


def test_one_row_scores_zero():
    result = fsapio.pca_score(np.array([[1.0, 2.0, 3.0]]))
    assert result.dtype == np.float64
    np.testing.assert_array_equal(result, [0.0])


def test_no_rows_gives_empty_scores():
    result = fsapio.pca_score(np.zeros((0, 8)))
    assert result.shape == (0,)
    assert result.dtype == np.float64


def test_identical_rows_score_zero():
    matrix = np.tile(np.array([1.0, -2.0, 3.5, 0.0]), (7, 1))
    np.testing.assert_array_equal(fsapio.pca_score(matrix), np.zeros(7))


@pytest.mark.parametrize("seed", range(5))
def test_per_snapshot_scores_span_zero_to_one(seed):
    rng = np.random.default_rng(seed)
    k, m = int(rng.integers(3, 60)), int(rng.integers(3, 9))
    scores = fsapio.pca_score(correlated_matrix(rng, k, m))
    assert scores.shape == (k,)
    assert np.all((scores >= 0.0) & (scores <= 1.0))
    assert scores.min() == 0.0
    assert scores.max() == 1.0


def test_positive_affine_column_changes_leave_scores_unchanged():
    rng = np.random.default_rng(21)
    matrix = correlated_matrix(rng, 50, 6)
    transformed = matrix * rng.uniform(0.01, 100.0, 6) + rng.normal(0.0, 1e3, 6)
    np.testing.assert_allclose(fsapio.pca_score(transformed), fsapio.pca_score(matrix), atol=1e-8)


def test_permuting_rows_permutes_scores():
    rng = np.random.default_rng(22)
    matrix = correlated_matrix(rng, 30, 5)
    order = rng.permutation(30)
    np.testing.assert_allclose(
        fsapio.pca_score(matrix[order]), fsapio.pca_score(matrix)[order], atol=1e-10
    )


def test_reference_fit_agrees_with_model_fields():
    matrix = correlated_matrix(np.random.default_rng(23), 25, 4)
    model, expected = fsapio.SafetyModel.fit(matrix), reference_fit(matrix)
    np.testing.assert_allclose(model.means, expected.means, rtol=1e-12)
    np.testing.assert_allclose(model.stds, expected.stds, rtol=1e-12)
    assert model.score_min == pytest.approx(expected.score_min, rel=1e-9, abs=1e-12)
    assert model.score_max == pytest.approx(expected.score_max, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("scale", [1e-7, 1e-3, 1e5])
def test_scaling_the_matrix_or_one_column_changes_no_score(scale):
    positions, velocities = random_formation(np.random.default_rng(8), 60)
    matrix = fsapio.indicators(positions, velocities).matrix()
    expected = fsapio.pca_score(matrix)
    np.testing.assert_allclose(fsapio.pca_score(matrix * scale), expected, rtol=0, atol=1e-9)
    column = matrix.copy()
    column[:, 3] *= scale
    np.testing.assert_allclose(fsapio.pca_score(column), expected, rtol=0, atol=1e-9)
