"""fsapio's ``fsa-apf`` simulator against the NumPy pipeline of ``numpy_pipeline.py``.

The NumPy model is written from docs/method.md and the Rust sources and shares nothing with the
simulator but the scenario's data and the frozen safety frame (taken from fsapio's result,
not re-fitted: this tests the pipeline, not the calibration). Two checks:

* the whole paper run: the NumPy trajectories, indicators, scores and zones follow
  fsapio's for all 4 000 steps (measured: max |Δp| ≈ 2e-11 m, rounding growing slowly
  through the run — no chaotic divergence);
* the cylinder geometry (clearance, outward direction) through the obstacle indicator
  columns, against fsapio's parry3d queries on points around and inside the cylinders;
* one step from fsapio's recorded states: the NumPy step from state k lands on fsapio's
  state k + 1 to ~1e-13 m (measured 2.3e-13 m at positions of up to ~3 000 m, i.e. a few
  ulps). The same check run on a deliberately changed pipeline (swirl sign flipped,
  α or β changed, the high-risk override of the score dropped) must fail by far, so the
  agreement is not vacuous.
"""

from __future__ import annotations

import numpy as np
import pytest

import fsapio
from fsapio.metrics import cylinder_clearance
from tests.support.numpy_pipeline import NumpyPipeline, cylinder_proximity

WHOLE_RUN_ATOL = 1e-8  # m, m/s; measured 1.3e-9 m: rounding differences (first > 1e-14 at
# step 838) grow through the run; less damped high-risk drones (k_v √(1 − β)) amplify them more
ONE_STEP_ATOL = 1e-11  # m; measured 2.3e-13 m
DETECTED = 1e-6  # m; a changed pipeline must be off by more than this in one step
STATE_STRIDE = 5  # one-step checks from every 5th recorded state


@pytest.fixture(scope="module")
def paper_run():
    # the reference implements the paper's columns (the closest-approach columns have
    # their own NumPy check in test_general_frame.py)
    scenario = fsapio.Scenario.paper().with_parameters(
        {"apf.field": "paper", "safety.columns": "paper"}
    )
    return scenario, fsapio.simulate(scenario, "fsa-apf")


def one_step_errors(pipeline: NumpyPipeline, result) -> np.ndarray:
    """max |Δp| of the NumPy step from each checked state of ``result`` to the next."""
    errors = []
    for k in range(0, len(result.times) - 1, STATE_STRIDE):
        p, v = result.positions[k], result.velocities[k]
        _, scores, zones = pipeline.assess(p, v)
        p1, _ = pipeline.step(p, v, k, scores, zones)
        errors.append(np.abs(p1 - result.positions[k + 1]).max())
    return np.array(errors)


def test_whole_paper_run_matches_fsapio(paper_run):
    scenario, result = paper_run
    pipeline = NumpyPipeline(scenario, result.safety_model)
    run = pipeline.run()
    assert run.positions.shape == result.positions.shape == (4001, 8, 3)
    np.testing.assert_array_equal(run.times, result.times)
    np.testing.assert_allclose(run.positions, result.positions, rtol=0, atol=WHOLE_RUN_ATOL)
    np.testing.assert_allclose(run.velocities, result.velocities, rtol=0, atol=WHOLE_RUN_ATOL)
    # 10 columns with the cylinders; each compared relative to its own scale
    scale = np.abs(result.indicators).max(axis=(0, 1))
    assert result.indicators.shape[-1] == 10 and np.all(scale > 0)
    np.testing.assert_allclose(run.indicators / scale, result.indicators / scale, atol=1e-9)
    np.testing.assert_allclose(run.scores, result.scores, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(run.zones, result.zones)
    # the run exercises every branch the comparison is meant to cover
    assert set(np.unique(result.zones)) == {0, 1, 2}


def test_one_step_from_every_recorded_state(paper_run):
    scenario, result = paper_run
    errors = one_step_errors(NumpyPipeline(scenario, result.safety_model), result)
    assert errors.max() < ONE_STEP_ATOL


class _NoHighRiskOverride(NumpyPipeline):
    """fsa-apf without ``s = 1`` in the high-risk zone: the drone's own score instead."""

    def accelerations(self, p, v, targets, target_velocities, scores, zones):
        return super().accelerations(p, v, targets, target_velocities, scores, np.minimum(zones, 1))


@pytest.mark.parametrize(
    ("cls", "parameters"),
    [
        (NumpyPipeline, {"apf.swirl": -0.5}),  # swirl sign flipped
        (NumpyPipeline, {"apf.alpha": 0.7}),
        (NumpyPipeline, {"apf.beta": 0.7}),
        (NumpyPipeline, {"apf.k_v": 0.85}),
        (_NoHighRiskOverride, {}),
    ],
    ids=["swirl-sign", "alpha", "beta", "k_v", "no-high-risk-override"],
)
def test_a_changed_pipeline_is_detected(paper_run, cls, parameters):
    scenario, result = paper_run
    errors = one_step_errors(cls(scenario, result.safety_model, parameters), result)
    assert errors.max() > DETECTED


def test_cylinder_geometry_matches_fsapio_obstacle_columns(paper_run):
    """The pipeline's clearances and outward directions, through the two obstacle
    columns, against fsapio's (parry3d) on points around, above, below the top edge of
    and inside the paper's cylinders; the drone–drone rows in small blocks too."""
    scenario, result = paper_run
    rng = np.random.default_rng(7)
    centres = np.array([[c.center_x, c.center_y] for c in scenario.obstacles])
    near = centres[rng.integers(len(centres), size=300)] + rng.uniform(-250, 250, (300, 2))
    inside = centres[rng.integers(len(centres), size=20)] + rng.uniform(-20, 20, (20, 2))
    xy = np.vstack([near, inside])
    z = np.concatenate([rng.uniform(0.0, 400.0, 300), rng.uniform(5.0, 195.0, 20)])
    p = np.column_stack([xy, z])
    v = rng.uniform(-10.0, 10.0, p.shape)
    pipeline = NumpyPipeline(scenario, result.safety_model, chunk_rows=7)
    ours = pipeline.indicator_rows(p, v)
    theirs = fsapio.indicators(p, v, obstacles=scenario.obstacles).matrix()
    assert theirs.shape == ours.shape == (320, 10)
    scale = np.abs(theirs).max(axis=0)
    np.testing.assert_allclose(ours / scale, theirs / scale, rtol=0, atol=1e-12)
    clearance, outward = cylinder_proximity(p, pipeline.cylinders)
    np.testing.assert_allclose(clearance, cylinder_clearance(p, scenario.obstacles), atol=1e-9)
    assert (clearance < 0).sum() >= 20
    np.testing.assert_allclose(np.linalg.norm(outward, axis=-1), 1.0, atol=1e-12)


def test_blocked_drone_repulsion_is_the_same(paper_run):
    scenario, result = paper_run
    errors = one_step_errors(NumpyPipeline(scenario, result.safety_model, chunk_rows=3), result)
    assert errors.max() < ONE_STEP_ATOL
