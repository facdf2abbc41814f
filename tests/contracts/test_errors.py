"""Every documented error path: exception type and the words a user needs to act on.

Each case is ``(call, exception type, substrings the message must contain)``. Zone
threshold errors live in ``test_zones.py``.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import fsapio

NAN, INF = float("nan"), float("inf")


def formation(n=5):
    rng = np.random.default_rng(0)
    return rng.uniform(-100.0, 100.0, (n, 3)), rng.normal(0.0, 5.0, (n, 3))


def with_bad_value(array, value):
    array = array.copy()
    array[2, 1] = value
    return array


def matrix(k=10, m=4):
    return np.random.default_rng(1).standard_normal((k, m))


POSITIONS, VELOCITIES = formation()


def indicators_with(**params):
    return lambda: fsapio.indicators(POSITIONS, VELOCITIES, **params)


INDICATOR_CASES = {
    "positions (5, 2)": (
        lambda: fsapio.indicators(np.zeros((5, 2)), np.zeros((5, 3))),
        ValueError,
        ["positions has shape (5, 2); expected (N, 3)"],
    ),
    "velocities fewer rows": (
        lambda: fsapio.indicators(POSITIONS, VELOCITIES[:4]),
        ValueError,
        ["velocities"],
    ),
    "velocities (5, 2)": (
        lambda: fsapio.indicators(POSITIONS, np.zeros((5, 2))),
        ValueError,
        ["velocities"],
    ),
    "positions nan": (
        lambda: fsapio.indicators(with_bad_value(POSITIONS, NAN), VELOCITIES),
        ValueError,
        ["positions", "non-finite"],
    ),
    "positions inf": (
        lambda: fsapio.indicators(with_bad_value(POSITIONS, -INF), VELOCITIES),
        ValueError,
        ["positions", "non-finite"],
    ),
    "velocities nan": (
        lambda: fsapio.indicators(POSITIONS, with_bad_value(VELOCITIES, NAN)),
        ValueError,
        ["velocities", "non-finite"],
    ),
    "velocities inf": (
        lambda: fsapio.indicators(POSITIONS, with_bad_value(VELOCITIES, INF)),
        ValueError,
        ["velocities", "non-finite"],
    ),
    "max_neighbors 0": (indicators_with(max_neighbors=0), ValueError, ["max_neighbors"]),
    "positions str": (
        lambda: fsapio.indicators("abc", VELOCITIES),
        TypeError,
        ["positions"],
    ),
    "velocities str": (
        lambda: fsapio.indicators(POSITIONS, "abc"),
        TypeError,
        ["velocities"],
    ),
    "perception_radius str": (
        indicators_with(perception_radius="abc"),
        TypeError,
        ["perception_radius"],
    ),
}
for _name, _values in {
    "perception_radius": (0.0, -1.0, NAN, 2e9),
    "tau": (0.0, -2.0, NAN, 1e300, 2688.0, 100.5),
    "d0": (0.0, -200.0, NAN, 0.1, 0.05, 3.5e-310, 1e300),
    "k_r": (-1e-9, -15.0, NAN, INF, 1e300),
}.items():
    for _value in _values:
        INDICATOR_CASES[f"{_name}={_value}"] = (
            indicators_with(**{_name: _value}),
            ValueError,
            [_name],
        )


def _fitted_model():
    return fsapio.SafetyModel.fit(matrix(10, 6))


PCA_CASES = {
    "pca_score 1-D": (lambda: fsapio.pca_score(np.ones(5)), ValueError, ["matrix"]),
    "pca_score 3-D": (lambda: fsapio.pca_score(np.ones((2, 3, 4))), ValueError, ["matrix"]),
    "pca_score nan": (
        lambda: fsapio.pca_score(with_bad_value(matrix(), NAN)),
        ValueError,
        ["matrix"],
    ),
    "pca_score inf": (
        lambda: fsapio.pca_score(with_bad_value(matrix(), INF)),
        ValueError,
        ["matrix"],
    ),
    "pca_score str": (lambda: fsapio.pca_score("abc"), TypeError, ["matrix"]),
    "fit 1-D": (lambda: fsapio.SafetyModel.fit(np.ones(5)), ValueError, ["matrix"]),
    "fit nan": (
        lambda: fsapio.SafetyModel.fit(with_bad_value(matrix(), NAN)),
        ValueError,
        ["matrix"],
    ),
    "fit one row": (
        lambda: fsapio.SafetyModel.fit(np.ones((1, 4))),
        ValueError,
        ["at least 2 rows"],
    ),
    "fit no rows": (
        lambda: fsapio.SafetyModel.fit(np.ones((0, 4))),
        ValueError,
        ["at least 2 rows"],
    ),
    "fit str": (lambda: fsapio.SafetyModel.fit("abc"), TypeError, ["matrix"]),
    "score wrong columns": (
        lambda: _fitted_model().score(matrix(3, 4)),
        ValueError,
        [re.compile(r"\b6\b")],
    ),
    "score nan": (
        lambda: _fitted_model().score(with_bad_value(matrix(5, 6), NAN)),
        ValueError,
        ["matrix"],
    ),
    "score str": (lambda: _fitted_model().score("abc"), TypeError, ["matrix"]),
}
for _threshold in (0.0, -0.1, 1.0 + 1e-9, 1.5, NAN):
    PCA_CASES[f"pca_score threshold={_threshold}"] = (
        lambda t=_threshold: fsapio.pca_score(matrix(), variance_threshold=t),
        ValueError,
        ["variance_threshold"],
    )
    PCA_CASES[f"fit threshold={_threshold}"] = (
        lambda t=_threshold: fsapio.SafetyModel.fit(matrix(), variance_threshold=t),
        ValueError,
        ["variance_threshold"],
    )

CASES = {**INDICATOR_CASES, **PCA_CASES}


@pytest.mark.parametrize("case", CASES.values(), ids=CASES.keys())
def test_error_type_and_message(case):
    call, exception, substrings = case
    with pytest.raises(exception) as info:
        call()
    message = str(info.value)
    for expected in substrings:
        if isinstance(expected, re.Pattern):
            assert expected.search(message), f"{expected.pattern!r} not in {message!r}"
        else:
            assert expected in message, f"{expected!r} not in {message!r}"


def test_one_dimensional_positions_are_rejected_naming_positions():
    with pytest.raises((ValueError, TypeError), match="positions"):
        fsapio.indicators(np.zeros(15), np.zeros(15))


def test_valid_edge_parameters_are_accepted():
    fsapio.indicators(POSITIONS, VELOCITIES, k_r=0.0)
    fsapio.indicators(POSITIONS, VELOCITIES, max_neighbors=1)
    fsapio.pca_score(matrix(), variance_threshold=1.0)
    fsapio.SafetyModel.fit(matrix(), variance_threshold=1e-6)


@pytest.mark.parametrize("text", ["", "not json", "{}", "[1, 2, 3]", '{"means": [1.0]}'])
def test_from_json_rejects_garbage(text):
    with pytest.raises(ValueError) as info:
        fsapio.SafetyModel.from_json(text)
    assert str(info.value)


def _feature_list_paths(node, n_features, path=()):
    """Paths to every JSON list of length n_features, at any depth (incl. inside lists)."""
    if isinstance(node, list):
        if len(node) == n_features:
            yield path
        for index, item in enumerate(node):
            yield from _feature_list_paths(item, n_features, (*path, index))
    elif isinstance(node, dict):
        for key, value in node.items():
            yield from _feature_list_paths(value, n_features, (*path, key))


def _truncated(document, path):
    document = json.loads(json.dumps(document))
    parent = document
    for key in path[:-1]:
        parent = parent[key]
    parent[path[-1]] = parent[path[-1]][:-1]
    return document


def test_from_json_rejects_arrays_of_the_wrong_length():
    model = _fitted_model()  # 6 features, fewer kept components
    assert model.n_features == 6
    assert model.n_components != 6
    document = json.loads(model.to_json())
    paths = list(_feature_list_paths(document, 6))
    assert len(paths) >= 4, "expected means, stds, ratio and loadings as JSON lists"
    for path in paths:
        with pytest.raises(ValueError):
            fsapio.SafetyModel.from_json(json.dumps(_truncated(document, path)))
