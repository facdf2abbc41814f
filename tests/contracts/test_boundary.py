"""The Python boundary never panics and never returns a silent NaN.

Hypothesis drives every public array function with arbitrary arrays — NaN, ±inf, 1e300,
1e-300, empty, N = 1 and 2, coincident drones, zero velocities, huge perception radii —
and asserts one of two documented outcomes: finite outputs of the documented shape, or a
``ValueError``/``TypeError`` whose message names the argument. Anything else (a
``PanicException``, ``fsapio.InternalError``, a ``RuntimeError``, a NaN in an output)
fails the test.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, note
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import fsapio

#: Values that break naive numerics, mixed with ordinary ones.
NASTY = st.sampled_from(
    [0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, np.nan, np.inf, -np.inf, 1.0, -1.0]
)
ORDINARY = st.floats(-500.0, 500.0, allow_nan=False, allow_infinity=False)
ELEMENTS = st.one_of(ORDINARY, ORDINARY, ORDINARY, NASTY)


@st.composite
def swarms(draw, min_n=0, max_n=6, allow_nasty=True):
    """(positions, velocities) of N drones; sometimes coincident, sometimes still."""
    n = draw(st.integers(min_n, max_n))
    elements = ELEMENTS if allow_nasty else ORDINARY
    positions = draw(hnp.arrays(np.float64, (n, 3), elements=elements))
    velocities = draw(hnp.arrays(np.float64, (n, 3), elements=elements))
    if n >= 2 and draw(st.booleans()):
        positions[1] = positions[0]  # coincident drones
    if draw(st.booleans()):
        velocities[:] = 0.0  # nobody moves: no heading anywhere
    return positions, velocities


#: Radii from tiny to huge, plus invalid ones.
RADII = st.one_of(
    st.sampled_from([300.0, 1e-300, 1e300, 0.0, -1.0, np.nan, np.inf]),
    st.floats(1e-3, 1e6),
)


def outcome(call, *arguments):
    """Runs ``call``; returns ``(value, None)`` or ``(None, error)`` for the two allowed
    error types. Any other exception propagates and fails the test."""
    try:
        return call(), None
    except (ValueError, TypeError) as error:
        message = str(error)
        assert message, "an error without a message"
        assert not isinstance(error, fsapio.InternalError)
        if arguments:
            assert any(name in message for name in arguments), (
                f"{message!r} names none of {arguments}"
            )
        return None, error


def all_finite(array) -> bool:
    return bool(np.all(np.isfinite(np.asarray(array, dtype=float))))


def within_limit(array) -> bool:
    """Finite and within the documented coordinate limit."""
    array = np.asarray(array, dtype=float)
    return all_finite(array) and bool(np.all(np.abs(array) <= fsapio.COORDINATE_LIMIT))


@given(swarms(), RADII, st.one_of(st.none(), st.integers(-1, 4)))
def test_indicators_are_finite_or_refused(swarm, radius, cap):
    positions, velocities = swarm
    value, error = outcome(
        lambda: fsapio.indicators(
            positions, velocities, perception_radius=radius, max_neighbors=cap
        ),
        "positions",
        "velocities",
        "perception_radius",
        "max_neighbors",
    )
    if error is None:
        matrix = value.matrix()
        assert matrix.shape == (len(positions), 8)
        assert all_finite(matrix), matrix
    else:
        note(str(error))
        valid_input = within_limit(positions) and within_limit(velocities)
        valid_radius = np.isfinite(radius) and 0 < radius <= fsapio.COORDINATE_LIMIT
        valid_cap = cap is None or cap > 0
        # Input that is valid everywhere is never refused.
        assert not (valid_input and valid_radius and valid_cap), error


@given(
    hnp.arrays(
        np.float64,
        hnp.array_shapes(min_dims=1, max_dims=3, min_side=0, max_side=8),
        elements=ELEMENTS,
    ),
    st.sampled_from([0.9, 0.5, 1.0, 0.0, -0.1, 1.5, np.nan]),
)
def test_pca_score_is_in_unit_interval_or_refused(matrix, threshold):
    value, error = outcome(
        lambda: fsapio.pca_score(matrix, variance_threshold=threshold),
        "matrix",
        "variance_threshold",
    )
    if error is None:
        assert value.shape == (matrix.shape[0],)
        assert all_finite(value)
        assert np.all((value >= 0.0) & (value <= 1.0))


@given(
    hnp.arrays(np.float64, st.tuples(st.integers(0, 8), st.integers(0, 9)), elements=ELEMENTS),
    hnp.arrays(np.float64, st.tuples(st.integers(0, 5), st.integers(0, 9)), elements=ELEMENTS),
)
def test_safety_model_fit_and_score_are_finite_or_refused(fit_rows, new_rows):
    model, error = outcome(lambda: fsapio.SafetyModel.fit(fit_rows), "matrix")
    if error is not None:
        return
    assert all_finite(model.means) and all_finite(model.stds) and all_finite(model.loadings)
    scores, error = outcome(lambda: model.score(new_rows), "matrix")
    if error is None:
        assert scores.shape == (new_rows.shape[0],)
        assert all_finite(scores)
        assert np.all((scores >= 0.0) & (scores <= 1.0))
        # The frame survives JSON exactly, whatever data it was fitted on.
        assert fsapio.SafetyModel.from_json(model.to_json()) == model


@given(
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=1, max_dims=2, max_side=6), elements=ELEMENTS),
    st.sampled_from([0.3, 0.0, 0.7, 1.0, -0.5, np.nan]),
    st.sampled_from([0.7, 0.3, 1.0, 2.0, np.nan]),
)
def test_zones_are_codes_or_refused(scores, theta1, theta2):
    value, error = outcome(
        lambda: fsapio.zones(scores, theta1=theta1, theta2=theta2), "scores", "theta"
    )
    if error is None:
        assert value.shape == scores.shape
        assert set(np.unique(value)) <= {0, 1, 2}


@pytest.fixture(scope="module")
def frame():
    rows = np.random.default_rng(0).standard_normal((40, 8))
    return fsapio.SafetyModel.fit(rows)


@given(
    swarms(min_n=0, max_n=5),
    st.integers(-2, 6),
    hnp.arrays(np.float64, st.sampled_from([(3,), (2,), (4,)]), elements=ELEMENTS),
    RADII,
)
def test_lookahead_cost_is_finite_or_refused(frame, swarm, index, acceleration, radius):
    positions, velocities = swarm
    value, error = outcome(
        lambda: fsapio.lookahead_cost(
            positions, velocities, index, acceleration, frame, perception_radius=radius
        ),
        "positions",
        "velocities",
        "index",
        "acceleration",
        "perception_radius",
    )
    if error is None:
        assert np.isfinite(value)
        assert 0.0 <= value <= 1.0


@given(
    st.integers(1, 4),
    st.integers(1, 3),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.05, 1.0, 1e-300]),
)
def test_evaluate_is_finite_or_refused(n, steps, poison, dt):
    scenario = fsapio.Scenario.antipodal(n=max(n, 2))
    n = scenario.n_drones
    rng = np.random.default_rng(n + steps)
    times = dt * np.arange(steps + 1)
    positions = scenario.positions[None] + rng.normal(0.0, 1.0, (steps + 1, n, 3))
    velocities = np.zeros((steps + 1, n, 3))
    positions[-1, 0, 0] = poison
    value, error = outcome(
        lambda: fsapio.evaluate(scenario, times, positions, velocities),
        "positions",
        "times",
    )
    if error is None:
        assert within_limit([poison])
        assert value.scores.shape == (steps + 1, n)
        assert all_finite(value.scores) and all_finite(value.indicators)
        for name, metric in value.metrics.items():
            if metric is not None and not isinstance(metric, (str, bool, list, dict)):
                # arrival_time is documented as None (not NaN) when nobody arrives
                assert np.isfinite(metric), (name, metric)
    else:
        assert not within_limit([poison]), error


@given(
    st.sampled_from(sorted(set(fsapio.PARAMETER_NAMES) - {"sim.duration", "sim.dt"})),
    st.one_of(NASTY, st.integers(-3, 3), st.floats(-1e3, 1e3)),
)
def test_any_parameter_value_simulates_finitely_or_is_refused(name, value):
    """Every scenario parameter, given any value: refused with its name, or a short run
    whose recorded arrays and metrics are all finite."""
    base = fsapio.Scenario.antipodal(n=4).with_parameters({"sim.duration": 1.0})
    scenario, error = outcome(lambda: base.with_parameters({name: value}), name)
    if error is not None:
        return
    result, error = outcome(lambda: fsapio.simulate(scenario, "fsa-apf", record_every=5))
    if error is not None:
        note(str(error))
        return
    for array in (result.positions, result.velocities, result.scores, result.indicators):
        assert all_finite(array)
    for metric, number in result.metrics.items():
        if isinstance(number, float):
            assert np.isfinite(number) or metric == "arrival_time", (metric, number)
