"""Hypothesis properties: symmetries of the indicators, agreement with the reference on
arbitrary formations, the ranges of scores and zones, and that any model SafetyModel.fit
accepts is finite and survives a JSON round trip.

Formations for the symmetry tests sit on a jittered 40 m lattice (pairwise distances ≥ 10 m,
far above the 0.1 m floor) and are kept at least 0.3 m away from the perception radius,
so that round-off in a rotated or translated copy cannot move a neighbour across R.
"""

from __future__ import annotations

import inspect

import hypothesis.extra.numpy as hnp
import numpy as np
from hypothesis import assume, example, given
from hypothesis import strategies as st

import fsapio
from tests.support.formations import as_dict, assert_indicators_close
from tests.support.reference import INDICATOR_NAMES, reference_indicators, squared_distances

GRID, SPACING, JITTER = 8, 40.0, 15.0
RADIUS_MARGIN = 1e-3  # relative distance to R a pair must keep in symmetry tests
SPEEDS = st.floats(-20.0, 20.0, allow_nan=False)


@st.composite
def lattice_formations(draw, max_n=14):
    n = draw(st.integers(2, max_n))
    cells = draw(hnp.arrays(np.int64, n, elements=st.integers(0, GRID**3 - 1), unique=True))
    jitter = draw(hnp.arrays(np.float64, (n, 3), elements=st.floats(-JITTER, JITTER)))
    velocities = draw(hnp.arrays(np.float64, (n, 3), elements=SPEEDS))
    lattice = np.stack(np.unravel_index(cells, (GRID,) * 3), axis=1) * SPACING
    return lattice + jitter, velocities


@st.composite
def parameters(draw):
    return {
        "perception_radius": draw(st.floats(100.0, 400.0)),
        "tau": draw(st.sampled_from([1.0, 2.0, 2.5, 3.0])),
        "k_r": draw(st.just(0.0) | st.floats(0.1, 50.0)),
        "d0": draw(st.floats(20.0, 300.0)),
    }


def assume_clear_of_radius(positions, perception_radius):
    distances = np.sqrt(squared_distances(positions))
    assume(np.all(np.abs(distances - perception_radius) > RADIUS_MARGIN * perception_radius))


def random_orthogonal(seed):
    """Haar-distributed orthogonal 3x3 matrix (rotation or reflection) from a Gaussian QR."""
    q, r = np.linalg.qr(np.random.default_rng(seed).standard_normal((3, 3)))
    return q * np.sign(np.diag(r))


def assert_same_physics(actual, expected, velocities, extra_atol=None):
    """Like assert_indicators_close, with approach-rate slack set by the velocity scale
    (and ``extra_atol`` for further columns)."""
    speed_scale = 2.0 * np.max(np.abs(velocities), initial=0.0)
    atol = {"approach_rate": 1e-11 * speed_scale, **(extra_atol or {})}
    assert_indicators_close(actual, expected, extra_atol=atol)


def range_slack(params):
    """A pair exactly at d0 (lattice spacings can be) has no force in one frame and
    k_r (1/d − 1/d0)/d² of a round-off below d0 in the other: slack on the scale of the
    field's force at its range, 1e-12 k_r/d0², far below any force a transformation
    could lose."""
    force_scale = params["k_r"] / params["d0"] ** 2
    return {name: 1e-12 * force_scale for name in ("repulsive_force", "max_repulsive_force")}


@given(lattice_formations(), st.data())
def test_permuting_drones_permutes_every_indicator(formation, data):
    positions, velocities = formation
    order = np.array(data.draw(st.permutations(range(len(positions)))))
    base = as_dict(fsapio.indicators(positions, velocities))
    permuted = fsapio.indicators(positions[order], velocities[order])
    expected = {name: base[name][order] for name in INDICATOR_NAMES}
    expected["max_potential_energy"] = base["max_potential_energy"]
    expected["mean_clustering"] = base["mean_clustering"]
    assert_same_physics(permuted, expected, velocities)


@given(lattice_formations(), hnp.arrays(np.float64, 3, elements=st.floats(-1e4, 1e4)))
def test_translation_changes_nothing(formation, shift):
    positions, velocities = formation
    assume_clear_of_radius(positions, 300.0)
    assume_clear_of_radius(positions + shift, 300.0)
    base = fsapio.indicators(positions, velocities)
    defaults = inspect.signature(fsapio.indicators).parameters
    slack = range_slack({name: defaults[name].default for name in ("k_r", "d0")})
    shifted = fsapio.indicators(positions + shift, velocities)
    assert_same_physics(shifted, base, velocities, slack)


@given(lattice_formations(), st.integers(0, 2**32 - 1), parameters())
@example(  # a pair exactly at d0, found by Hypothesis
    formation=(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 40.0]]), np.zeros((2, 3))),
    seed=0,
    params={"perception_radius": 100.0, "tau": 1.0, "k_r": 1.0, "d0": 40.0},
)
def test_rotation_and_reflection_change_nothing(formation, seed, params):
    positions, velocities = formation
    rotation = random_orthogonal(seed)
    rotated = positions @ rotation.T
    assume_clear_of_radius(positions, params["perception_radius"])
    assume_clear_of_radius(rotated, params["perception_radius"])
    base = fsapio.indicators(positions, velocities, **params)
    turned = fsapio.indicators(rotated, velocities @ rotation.T, **params)
    assert_same_physics(turned, base, velocities, range_slack(params))


@given(lattice_formations(), st.floats(0.5, 2.0), parameters())
@example(  # a pair exactly at d0, found by Hypothesis
    formation=(np.array([[0.0, 0.0, 200.0], [0.0, 0.0, 240.0]]), np.zeros((2, 3))),
    c=1.027311622159785,
    params={"perception_radius": 100.0, "tau": 1.0, "k_r": 1.0, "d0": 40.0},
)
def test_scaling_lengths_scales_indicators_by_their_dimension(formation, c, params):
    positions, velocities = formation
    assume_clear_of_radius(positions, params["perception_radius"])
    scaled_params = dict(params, perception_radius=c * params["perception_radius"])
    scaled_params["d0"] = c * params["d0"]
    base = as_dict(fsapio.indicators(positions, velocities, **params))
    scaled = fsapio.indicators(c * positions, velocities, **scaled_params)
    power = {
        "potential_energy": -params["tau"],
        "repulsive_force": -3.0,
        "max_repulsive_force": -3.0,
        "weighted_degree": -1.0,
        "strength": -1.0,
    }
    expected = {name: base[name] * c ** power.get(name, 0.0) for name in INDICATOR_NAMES}
    expected["max_potential_energy"] = base["max_potential_energy"] * c ** -params["tau"]
    expected["mean_clustering"] = base["mean_clustering"]
    assert_same_physics(scaled, expected, velocities, range_slack(scaled_params))
    np.testing.assert_array_equal(scaled.degree, base["degree"])


# Arbitrary formations — duplicates, exact-R pairs, sub-floor distances, distance ties —
# against the loop reference, capped or not.
@given(
    st.integers(1, 10).flatmap(
        lambda n: st.tuples(
            hnp.arrays(
                np.float64,
                (n, 3),
                elements=st.sampled_from([0.0, 0.05, 200.0, 300.0]) | st.floats(-400.0, 400.0),
            ),
            hnp.arrays(np.float64, (n, 3), elements=SPEEDS),
        )
    ),
    st.none() | st.integers(1, 4),
)
def test_matches_reference_on_arbitrary_formations(formation, max_neighbors):
    positions, velocities = formation
    result = fsapio.indicators(positions, velocities, max_neighbors=max_neighbors)
    expected = reference_indicators(positions, velocities, max_neighbors=max_neighbors)
    assert_same_physics(result, expected, velocities)


MATRICES = st.tuples(st.integers(0, 40), st.integers(1, 8)).flatmap(
    lambda shape: hnp.arrays(
        np.float64, shape, elements=st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
    )
)


@given(MATRICES, st.floats(0.05, 1.0))
def test_pca_scores_lie_in_unit_interval(matrix, threshold):
    scores = fsapio.pca_score(matrix, threshold)
    assert scores.shape == (len(matrix),)
    assert np.all(np.isfinite(scores))
    assert np.all((scores >= 0.0) & (scores <= 1.0))
    if len(matrix) and scores.any():
        assert scores.min() == 0.0
        assert scores.max() == 1.0


@given(MATRICES.filter(lambda m: len(m) >= 2), st.data())
def test_frozen_scores_are_clipped_to_unit_interval(fit_rows, data):
    model = fsapio.SafetyModel.fit(fit_rows)
    shape = (data.draw(st.integers(0, 30)), fit_rows.shape[1])
    probe = data.draw(hnp.arrays(np.float64, shape, elements=st.floats(-1e9, 1e9)))
    scores = model.score(probe)
    assert scores.shape == (len(probe),)
    assert np.all((scores >= 0.0) & (scores <= 1.0))


ANY_FINITE_MATRICES = st.tuples(st.integers(2, 12), st.integers(1, 5)).flatmap(
    lambda shape: hnp.arrays(
        np.float64, shape, elements=st.floats(allow_nan=False, allow_infinity=False)
    )
)


@given(ANY_FINITE_MATRICES)
def test_any_accepted_fit_is_finite_and_serialisable(matrix):
    # finite input of any magnitude: fit may refuse it (ValueError), but a model it returns
    # must have finite parameters, finite scores and a JSON form from_json accepts
    try:
        model = fsapio.SafetyModel.fit(matrix)
    except ValueError:
        return
    for name in ("means", "stds", "loadings", "explained_variance_ratio"):
        assert np.all(np.isfinite(getattr(model, name))), name
    assert np.isfinite(model.score_min)
    assert np.isfinite(model.score_max)
    scores = model.score(matrix)
    assert np.all((scores >= 0.0) & (scores <= 1.0))
    restored = fsapio.SafetyModel.from_json(model.to_json())
    assert restored.score(matrix).tobytes() == scores.tobytes()


@given(
    hnp.arrays(np.float64, st.integers(0, 50), elements=st.floats(0.0, 1.0)),
    st.floats(0.0, 1.0),
    st.floats(0.0, 1.0),
)
def test_zones_follow_the_rule(scores, a, b):
    a, b = min(a, b), max(a, b)
    assume(a < b)
    zones = fsapio.zones(scores, theta1=a, theta2=b)
    expected = np.where(scores <= a, 0, np.where(scores >= b, 2, 1))
    np.testing.assert_array_equal(zones, expected)
    assert zones.dtype == np.int8
