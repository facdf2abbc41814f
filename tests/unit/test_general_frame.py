"""The closest-approach columns and the general frame (docs/method.md §1 "Closest
approach", §2a "The general frame"): the columns against NumPy from their formulas,
the frame a run gets by default, and when a scenario falls back to its own calibration."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import fsapio

R, T, K = 300.0, 3.0, 12  # the perception radius, the horizon, the path's intervals


def numpy_closest_approach(p: np.ndarray, v: np.ndarray) -> np.ndarray:
    """ln(R / max(d, 0.1)) with d the least CPA distance over [0, T] to any drone
    within R, clipped at R."""
    n = len(p)
    out = np.zeros(n)
    for i in range(n):
        d = R
        for j in range(n):
            if j == i or np.linalg.norm(p[j] - p[i]) > R:
                continue
            dp, dv = p[j] - p[i], v[j] - v[i]
            s = dv @ dv
            t = 0.0 if s == 0 else np.clip(-(dp @ dv) / s, 0.0, T)
            d = min(d, np.linalg.norm(dp + dv * t))
        out[i] = max(np.log(R / max(d, 0.1)), 0.0)
    return out


def numpy_obstacle_closest_approach(p, v, cylinders) -> np.ndarray:
    """ln(R / max(c, 0.1)), c the least side clearance (the drones fly below the tops)
    at 13 points of the straight path over [0, T], clipped at R."""
    steps = np.linspace(0.0, T, K + 1)
    out = np.zeros(len(p))
    for i in range(len(p)):
        path = p[i] + v[i] * steps[:, None]
        c = R
        for cx, cy, radius, height in cylinders:
            assert (path[:, 2] < height).all()
            c = min(c, (np.hypot(path[:, 0] - cx, path[:, 1] - cy) - radius).min())
        out[i] = max(np.log(R / max(c, 0.1)), 0.0)
    return out


def test_the_closest_approach_columns_match_numpy():
    scenario = fsapio.Scenario.paper(seed=2).with_parameters({"sim.duration": 150.0})
    names = scenario.indicator_names
    assert names[-2:] == ("closest_approach", "obstacle_closest_approach")
    assert names[:10] == fsapio.INDICATOR_NAMES + fsapio.OBSTACLE_INDICATOR_NAMES
    run = fsapio.simulate(scenario, "apf", record_every=100)
    cylinders = scenario.to_dict()["obstacles"]
    checked = 0
    for t in range(len(run.times)):
        p, v = run.positions[t], run.velocities[t]
        np.testing.assert_allclose(
            run.indicators[t, :, -2], numpy_closest_approach(p, v), rtol=1e-9, atol=1e-9
        )
        np.testing.assert_allclose(
            run.indicators[t, :, -1],
            numpy_obstacle_closest_approach(p, v, cylinders),
            rtol=1e-9,
            atol=1e-9,
        )
        checked += 1
    assert checked == len(run.times) >= 20
    # the column is not constant: the encounter shows in it
    assert np.ptp(run.indicators[:, :, -2]) > 1.0


def test_the_paper_columns_stay_selectable():
    paper = fsapio.Scenario.paper().with_parameters({"safety.columns": "paper"})
    assert paper.indicator_names == fsapio.INDICATOR_NAMES + fsapio.OBSTACLE_INDICATOR_NAMES
    frame = fsapio.default_frame(paper)
    assert frame.name == "general-1" and frame.feature_names == paper.indicator_names
    run = fsapio.simulate(paper.with_parameters({"sim.duration": 5.0}), "apf")
    assert run.indicators.shape[2] == 10 and run.frame == "general-1"
    plain = fsapio.Scenario.antipodal(n=6)
    assert plain.indicator_names == (*fsapio.INDICATOR_NAMES, "closest_approach")
    assert fsapio.default_frame(plain).n_features == 9


def test_a_run_given_no_frame_scores_in_the_general_frame():
    scenario = fsapio.Scenario.paper(seed=4).with_parameters({"sim.duration": 10.0})
    frame = fsapio.general_frame(scenario)
    assert frame is not None and frame.name == "general-1"
    assert frame.feature_names == scenario.indicator_names
    assert frame.calibration == "danger-weighted"
    run = fsapio.simulate(scenario, "apf")
    assert run.frame == "general-1" and run.safety_model == frame
    # the frame's JSON keeps the name, and it changes no score
    again = fsapio.SafetyModel.from_json(frame.to_json())
    assert again.name == "general-1"
    renamed = frame.with_name("mine")
    rows = run.indicators[-1]
    np.testing.assert_array_equal(renamed.score(rows), frame.score(rows))
    assert renamed.name == "mine" and "frame mine" in renamed.describe()


def test_a_scenario_the_general_frame_does_not_fit_is_calibrated_on_itself():
    changed = fsapio.Scenario.paper().with_parameters({"safety.theta2": 0.8})
    assert fsapio.general_frame_mismatch(changed) == ("safety.theta2", "0.7", "0.8")
    assert fsapio.general_frame(changed) is None
    assert fsapio.general_frame_mismatch(fsapio.Scenario.paper()) is None
    own = fsapio.Scenario.paper().with_parameters({"safety.frame": "scenario"})
    assert fsapio.general_frame(own) is not None  # it fits; the scenario asks otherwise
    frame = fsapio.default_frame(own)
    assert frame.name == "scenario:paper"
    assert frame == fsapio.calibrate(own)
    assert fsapio.calibrate(own, calibration="apf-range").calibration == "apf-range"
    with pytest.raises(TypeError, match="scenario"):
        fsapio.default_frame("paper")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"safety\.frame"):
        fsapio.Scenario.paper().with_parameters({"safety.frame": "mine"})
    with pytest.raises(ValueError, match=r"safety\.columns"):
        fsapio.Scenario.paper().with_parameters({"safety.columns": "closest"})


def test_a_frame_of_the_other_layout_is_refused_by_name():
    scenario = fsapio.Scenario.paper().with_parameters({"sim.duration": 5.0})
    paper_frame = fsapio.default_frame(scenario.with_parameters({"safety.columns": "paper"}))
    with pytest.raises(ValueError, match="safety_model"):
        fsapio.simulate(scenario, "apf", safety_model=paper_frame)


def test_the_shipped_set_records_how_it_was_fitted():
    data = json.loads(fsapio._fsapio.GENERAL_FRAMES_JSON)
    assert data["format"] == "fsapio.GeneralFrames/1" and data["name"] == "general-1"
    assert "benchmarks/fit_general_frame.py" in data["description"]
    layouts = {tuple(f["feature_names"]) for f in data["frames"]}
    assert len(layouts) == 4 and {len(names) for names in layouts} == {8, 9, 10, 12}
    # the file the core compiled in is the one in the package
    shipped = Path(fsapio.__file__).parent / "frames" / "general.json"
    assert json.loads(shipped.read_text()) == data
