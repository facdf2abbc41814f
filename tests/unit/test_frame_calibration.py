"""Danger labels, the test of a frame (docs/method.md §2a) and the calibrated frame's JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fsapio


def numpy_danger_labels(scenario, times, positions, horizon=3.0):
    """Independent reference: in conflict (drone pair < conflict distance, or cylinder
    clearance < obstacle conflict distance) at some step s with t < t_s ≤ t + T_c."""
    p = scenario.parameters()
    cd, ocd = p["metrics.conflict_distance"], p["metrics.obstacle_conflict_distance"]
    t_count, n, _ = positions.shape
    diff = positions[:, :, None, :] - positions[:, None, :, :]
    dist = np.sqrt((diff**2).sum(-1))
    dist[:, np.arange(n), np.arange(n)] = np.inf
    conflict = (dist < cd).any(-1)
    for cx, cy, r, h in scenario.to_dict()["obstacles"]:
        radial = np.hypot(positions[..., 0] - cx, positions[..., 1] - cy)
        z = positions[..., 2]
        assert ((z >= 0) & (z <= h)).all()  # beside the cylinder: clearance is radial
        conflict |= radial - r < ocd
    labels = np.zeros((t_count, n), dtype=bool)
    for t in range(t_count):
        ahead = (times > times[t]) & (times - times[t] <= horizon)
        labels[t] = conflict[ahead].any(0)
    return labels


def placeholder_frame(scenario):
    m = len(scenario.indicator_names)
    return fsapio.SafetyModel.fit(np.random.default_rng(0).random((20, m)))


def test_danger_labels_match_numpy_on_an_apf_run():
    # the paper's field: the default one meets no conflict on this scenario
    scenario = fsapio.Scenario.paper(seed=3).with_parameters(
        {"sim.duration": 160.0, "apf.field": "paper"}
    )
    run = fsapio.simulate(scenario, "apf", safety_model=placeholder_frame(scenario))
    labels = fsapio.danger_labels(scenario, run.times, run.positions)
    expected = numpy_danger_labels(scenario, run.times, run.positions)
    assert labels.shape == expected.shape and expected.any()
    np.testing.assert_array_equal(labels, expected)
    # entries are a subset of being in conflict
    entries = fsapio.danger_labels(scenario, run.times, run.positions, event="entry")
    assert entries.sum() <= labels.sum() and not (entries & ~labels).any()


def test_danger_label_arguments_are_checked():
    scenario = fsapio.Scenario.paper()
    with pytest.raises(ValueError, match="event"):
        fsapio.danger_labels(scenario, [0.0], np.zeros((1, 8, 3)), event="soon")
    with pytest.raises(ValueError, match="times"):
        fsapio.danger_labels(scenario, [1.0, 0.0], np.zeros((2, 8, 3)))


@pytest.fixture(scope="module")
def paper_frame():
    return fsapio.runs.calibrated_frame(fsapio.Scenario.paper(perturbation=0.0))


def test_the_default_frame_passes_and_a_frame_that_misses_danger_fails(paper_frame):
    assert paper_frame.calibration == "danger-weighted" == fsapio.CALIBRATION_NAMES[0]
    good = fsapio.assess_frame("paper", paper_frame, runs=3, seed=1)
    assert good.danger_steps > 0
    assert good.recall >= 0.9 and good.share <= 0.1 and good.passes, good
    # The first frame (min–max of one APF flight) puts almost no danger in high-risk.
    first = fsapio.assess_frame("paper", runs=3, seed=1, calibration="apf-range")
    assert first.calibration == "apf-range"
    assert first.recall < 0.9 and not first.passes, first
    # The same frame with its weights reversed ranks danger last.
    data = json.loads(paper_frame.to_json())
    data["danger_weights"] = [-w for w in data["danger_weights"]]
    reversed_frame = fsapio.SafetyModel.from_json(json.dumps(data))
    bad = fsapio.assess_frame("paper", reversed_frame, runs=3, seed=1)
    assert bad.auc < 0.5 and bad.recall < 0.5 and not bad.passes, bad


def test_the_calibrated_frame_round_trips_and_an_old_frame_loads(paper_frame):
    again = fsapio.SafetyModel.from_json(paper_frame.to_json())
    assert again == paper_frame and again.calibration == "danger-weighted"
    np.testing.assert_array_equal(again.score_map, paper_frame.score_map)
    rows = (
        np.random.default_rng(1).normal(size=(50, paper_frame.n_features)) * paper_frame.stds
        + paper_frame.means
    )
    np.testing.assert_array_equal(again.score(rows), paper_frame.score(rows))
    # The score is the knot interpolation of the raw score, clipped.
    knots = paper_frame.score_map
    expected = np.interp(paper_frame.raw_score(rows), knots[:, 0], knots[:, 1])
    np.testing.assert_allclose(paper_frame.score(rows), expected, rtol=0, atol=1e-12)
    # A frame written before calibrations existed: min–max of the PCA projection.
    old = json.loads(paper_frame.to_json())
    for key in ("calibration", "score_map", "danger_weights"):
        old.pop(key, None)
    legacy = fsapio.SafetyModel.from_json(json.dumps(old))
    assert legacy.calibration == "min-max" and legacy.score_map.shape == (0, 2)
    z = np.where(
        legacy.stds > 0, (rows - legacy.means) / np.where(legacy.stds > 0, legacy.stds, 1), 0
    )
    gamma = legacy.explained_variance_ratio[: legacy.n_components]
    raw = z @ legacy.loadings @ gamma
    span = legacy.score_max - legacy.score_min
    np.testing.assert_allclose(
        legacy.score(rows), np.clip((raw - legacy.score_min) / span, 0, 1), atol=1e-12
    )
    assert "calibration" in legacy.describe()


def test_bad_frames_and_choices_are_refused():
    data = json.loads(fsapio.SafetyModel.fit(np.random.default_rng(0).random((9, 3))).to_json())
    with pytest.raises(ValueError, match="score_map"):
        fsapio.SafetyModel.from_json(json.dumps({**data, "score_map": [[1.0, 0.5], [0.0, 0.7]]}))
    with pytest.raises(ValueError, match="calibration"):
        fsapio.SafetyModel.from_json(json.dumps({**data, "calibration": "guess"}))
    with pytest.raises(ValueError, match=r"safety\.calibration.*danger-weighted"):
        fsapio.Scenario.paper().with_parameters({"safety.calibration": "apf"})
    s = fsapio.Scenario.paper().with_parameters({"safety.calibration": "apf-range"})
    assert s.parameters()["safety.calibration"] == "apf-range"
    assert fsapio.Scenario.from_dict(s.to_dict()).parameters()["safety.calibration"] == "apf-range"
    assert 'calibration = "apf-range"' in s.to_toml()
