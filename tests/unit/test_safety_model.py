"""fsapio.SafetyModel: the frozen PCA frame — fit, score new rows, attributes, JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fsapio
from tests.support.formations import correlated_matrix, random_formation
from tests.support.reference import reference_fit, reference_model_score


def fitted(seed=0, k=60, m=6, threshold=0.9):
    matrix = correlated_matrix(np.random.default_rng(seed), k, m)
    return matrix, fsapio.SafetyModel.fit(matrix, variance_threshold=threshold)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("threshold", [0.5, 0.9, 1.0])
def test_fitted_rows_score_like_pca_score(seed, threshold):
    matrix, model = fitted(seed, threshold=threshold)
    np.testing.assert_allclose(
        model.score(matrix), fsapio.pca_score(matrix, threshold), rtol=1e-12, atol=1e-14
    )


def test_fit_on_indicator_matrix_scores_like_pca_score():
    positions, velocities = random_formation(np.random.default_rng(8), 80)
    matrix = fsapio.indicators(positions, velocities).matrix()
    model = fsapio.SafetyModel.fit(matrix)
    np.testing.assert_allclose(model.score(matrix), fsapio.pca_score(matrix), atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_attributes_match_reference(seed):
    matrix, model = fitted(seed, k=45, m=7, threshold=0.8)
    expected = reference_fit(matrix, 0.8)
    assert model.n_features == 7
    assert model.variance_threshold == 0.8
    assert model.n_components == expected.n_components
    for name in ("means", "stds", "explained_variance_ratio", "loadings"):
        value = getattr(model, name)
        assert value.dtype == np.float64, name
        assert value.shape == getattr(expected, name).shape, name
    assert model.means.shape == model.stds.shape == model.explained_variance_ratio.shape == (7,)
    assert model.loadings.shape == (7, model.n_components)
    np.testing.assert_allclose(model.means, expected.means, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(model.stds, expected.stds, rtol=1e-12)
    np.testing.assert_allclose(
        model.explained_variance_ratio, expected.explained_variance_ratio, atol=1e-12
    )
    np.testing.assert_allclose(model.loadings, expected.loadings, atol=1e-9)
    assert model.score_min == pytest.approx(expected.score_min, rel=1e-9, abs=1e-12)
    assert model.score_max == pytest.approx(expected.score_max, rel=1e-9, abs=1e-12)
    assert model.score_min < model.score_max


@pytest.mark.parametrize("seed", range(4))
def test_new_rows_scored_in_the_frozen_frame_and_clipped(seed):
    rng = np.random.default_rng(100 + seed)
    matrix, model = fitted(seed)
    new_rows = correlated_matrix(rng, 200, 6) * 3.0  # a wider distribution than the fit
    scores = model.score(new_rows)
    expected = reference_model_score(reference_fit(matrix), new_rows)
    np.testing.assert_allclose(scores, expected, atol=1e-9)
    assert scores.shape == (200,)
    assert np.all((scores >= 0.0) & (scores <= 1.0))


def test_far_rows_clip_to_zero_and_one():
    _, model = fitted(3)
    direction = model.loadings @ model.explained_variance_ratio[: model.n_components]
    danger = model.means + 1e3 * model.stds * direction
    safety = model.means - 1e3 * model.stds * direction
    np.testing.assert_array_equal(model.score(np.vstack([danger, safety])), [1.0, 0.0])


def test_frozen_frame_does_not_renormalise_subsets():
    matrix, model = fitted(4)
    full = model.score(matrix)
    np.testing.assert_allclose(model.score(matrix[:3]), full[:3], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(model.score(matrix[5:6]), full[5:6], rtol=1e-14, atol=1e-15)
    assert model.score(np.zeros((0, 6))).shape == (0,)


def test_constant_fit_columns_are_ignored_when_scoring():
    rng = np.random.default_rng(5)
    matrix = correlated_matrix(rng, 40, 4)
    matrix[:, 1] = 2.0
    model = fsapio.SafetyModel.fit(matrix)
    new_rows = correlated_matrix(rng, 10, 4)
    changed = new_rows.copy()
    changed[:, 1] = rng.normal(0.0, 1e3, 10)
    np.testing.assert_array_equal(model.score(changed), model.score(new_rows))


def test_degenerate_fit_scores_zero():
    model = fsapio.SafetyModel.fit(np.tile([1.0, 2.0, 3.0], (5, 1)))
    np.testing.assert_array_equal(model.score(np.array([[9.0, -9.0, 0.0], [1.0, 2.0, 3.0]])), 0)
    np.testing.assert_array_equal(model.score(np.tile([1.0, 2.0, 3.0], (5, 1))), 0)


def test_default_threshold_is_0_9():
    matrix = correlated_matrix(np.random.default_rng(6), 30, 5)
    assert fsapio.SafetyModel.fit(matrix).variance_threshold == 0.9


# ----------------------------------------------------------------------------- JSON


@pytest.mark.parametrize("seed", range(3))
def test_json_round_trip_is_exact(seed):
    matrix, model = fitted(seed, threshold=0.95)
    text = model.to_json()
    assert isinstance(text, str)
    json.loads(text)  # valid JSON
    restored = fsapio.SafetyModel.from_json(text)
    assert restored.to_json() == text
    probe = np.vstack([matrix, correlated_matrix(np.random.default_rng(seed + 50), 40, 6) * 2])
    np.testing.assert_array_equal(restored.score(probe), model.score(probe))
    assert restored.score(probe).tobytes() == model.score(probe).tobytes()
    for name in ("means", "stds", "loadings", "explained_variance_ratio"):
        np.testing.assert_array_equal(getattr(restored, name), getattr(model, name), err_msg=name)
    for name in ("n_components", "n_features", "score_min", "score_max", "variance_threshold"):
        assert getattr(restored, name) == getattr(model, name), name


def test_json_round_trip_of_awkward_floats():
    # values whose shortest decimal form matters, and a constant column
    matrix = np.array(
        [[0.1, 1e-300, 3.0, 1 / 3], [0.2, 2e-300, 3.0, 2 / 3], [0.7, 5e-301, 3.0, 1e150]]
    )
    model = fsapio.SafetyModel.fit(matrix)
    restored = fsapio.SafetyModel.from_json(model.to_json())
    assert restored.to_json() == model.to_json()
    assert restored.score(matrix).tobytes() == model.score(matrix).tobytes()


def test_json_round_trip_of_degenerate_model():
    model = fsapio.SafetyModel.fit(np.ones((4, 3)))
    restored = fsapio.SafetyModel.from_json(model.to_json())
    assert restored.to_json() == model.to_json()
    np.testing.assert_array_equal(restored.score(np.eye(3)), 0.0)


def test_fit_with_feature_names_stores_them_and_changes_nothing_else():
    m = correlated_matrix(np.random.default_rng(7), 40, 8)
    named = fsapio.SafetyModel.fit(m, feature_names=fsapio.INDICATOR_NAMES)
    bare = fsapio.SafetyModel.fit(m)
    assert named.feature_names == tuple(fsapio.INDICATOR_NAMES)
    assert bare.feature_names == ()
    assert json.loads(named.to_json())["feature_names"] == list(fsapio.INDICATOR_NAMES)
    np.testing.assert_array_equal(named.score(m), bare.score(m))
    again = fsapio.SafetyModel.from_json(named.to_json())
    assert again.feature_names == named.feature_names


@pytest.mark.parametrize(
    ("names", "error", "match"),
    [
        (list("abcdefg"), ValueError, r"^feature_names: has 7 entries; n_features = 8"),
        (list("abcdefga"), ValueError, r"^feature_names: \[7\] = \"a\" appears twice"),
        (["a", "b", " ", "d", "e", "f", "g", "h"], ValueError, r"^feature_names: \[2\] is empty"),
        ("abcdefgh", TypeError, r"^feature_names must be a sequence of str; got str"),
        ([1, 2, 3, 4, 5, 6, 7, 8], TypeError, r"^feature_names must hold str; got int"),
    ],
)
def test_fit_refuses_feature_names_a_frame_file_would_refuse(names, error, match):
    m = correlated_matrix(np.random.default_rng(8), 20, 8)
    with pytest.raises(error, match=match):
        fsapio.SafetyModel.fit(m, feature_names=names)
