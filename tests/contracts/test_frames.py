"""A frozen frame must fit what it scores, and a frame read from JSON must be one a fit
could have written. A frame of the wrong width (the paper's 10-column frame, with its
two obstacle columns, on an 8-column scenario without obstacles) is refused before the
first step by every entry point that takes one — ``simulate`` whatever it records,
``Simulation``, ``compare``, ``evaluate``, ``assess_frame`` — with a ``ValueError``
naming ``safety_model`` and both widths. ``SafetyModel.from_json`` checks every field
and names it. The scenario here has the paper's columns (``safety.columns = "paper"``,
8 without obstacles); the default layout's refusals are in
``tests/unit/test_general_frame.py``."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fsapio

TINY = fsapio.Scenario.antipodal(6).with_parameters(
    {"sim.duration": 1.0, "safety.columns": "paper"}
)


def frame(width: int) -> fsapio.SafetyModel:
    return fsapio.SafetyModel.fit(np.random.default_rng(width).random((30, width)))


@pytest.fixture(scope="module")
def recorded() -> fsapio.SimResult:
    return fsapio.simulate(TINY, "apf", safety_model=frame(8))


ENTRY_POINTS = {
    "simulate-all": lambda m: fsapio.simulate(TINY, "fsa-apf", safety_model=m),
    "simulate-positions-scores": lambda m: fsapio.simulate(
        TINY, "fsa-apf", safety_model=m, record=("positions", "scores")
    ),
    "simulate-nothing": lambda m: fsapio.simulate(TINY, "apf", safety_model=m, record=()),
    "Simulation": lambda m: fsapio.Simulation(TINY, safety_model=m),
    "compare": lambda m: fsapio.compare(
        TINY, controllers=("apf", "fsa-apf"), runs=2, safety_model=m
    ),
    "assess_frame": lambda m: fsapio.assess_frame(TINY, m, runs=1),
}


@pytest.mark.parametrize("width", [5, 10, 20])
@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
def test_a_frame_of_the_wrong_width_is_refused_everywhere(entry: str, width: int) -> None:
    with pytest.raises(ValueError, match=rf"safety_model.*has {width} features.*have 8") as info:
        ENTRY_POINTS[entry](frame(width))
    assert not isinstance(info.value, fsapio.InternalError)
    assert "no obstacles" in str(info.value)


@pytest.mark.parametrize("width", [5, 10])
def test_evaluate_refuses_a_frame_of_the_wrong_width(recorded, width: int) -> None:
    with pytest.raises(ValueError, match=rf"safety_model.*has {width} features.*have 8"):
        fsapio.runs.evaluate(
            TINY, recorded.times, recorded.positions, recorded.velocities, frame(width)
        )


def test_the_paper_frame_on_a_scenario_without_obstacles_names_the_columns() -> None:
    paper = frame(10)
    with pytest.raises(ValueError, match="obstacle"):
        fsapio.Simulation(TINY, safety_model=paper)
    # and the right width still runs, with 8-column indicators
    sim = fsapio.Simulation(TINY, safety_model=frame(8))
    sim.step(2)
    assert sim.indicators.shape == (6, 8)


# ------------------------------------------------------------------ from_json
@pytest.fixture(scope="module")
def good() -> dict:
    rng = np.random.default_rng(3)
    base = rng.random((40, 4))
    matrix = np.hstack([base, base[:, :2] * 2 + rng.random((40, 2)) * 0.1])
    return json.loads(fsapio.SafetyModel.fit(matrix, 0.9).to_json())


def edited(data: dict, **changes: object) -> str:
    return json.dumps({**data, **changes})


BAD = {
    "loadings-times-1000": (
        lambda d: {"loadings": [[x * 1000 for x in v] for v in d["loadings"]]},
        r"loadings\[0\].*unit",
    ),
    "ratio-2": (
        lambda d: {"explained_variance_ratio": [2.0, *d["explained_variance_ratio"][1:]]},
        r"explained_variance_ratio\[0\].*\[0, 1\]",
    ),
    "ratio-negative": (
        lambda d: {"explained_variance_ratio": [*d["explained_variance_ratio"][:-1], -0.1]},
        r"explained_variance_ratio\[5\].*\[0, 1\]",
    ),
    "ratios-sum-0.5": (
        lambda d: {"explained_variance_ratio": [g / 2 for g in d["explained_variance_ratio"]]},
        r"explained_variance_ratio sums to",
    ),
    "ratios-ascending": (
        lambda d: {"explained_variance_ratio": d["explained_variance_ratio"][::-1]},
        r"explained_variance_ratio.*descending",
    ),
    "fewer-loadings": (lambda d: {"loadings": d["loadings"][:-1]}, r"loadings has .* keep"),
    "no-loadings": (lambda d: {"loadings": []}, r"loadings has 0 vectors"),
    "short-loading": (
        lambda d: {"loadings": [v[:-1] for v in d["loadings"]]},
        r"loadings\[0\] has 5 entries",
    ),
    "non-orthogonal": (
        lambda d: {"loadings": [d["loadings"][0]] * len(d["loadings"])},
        r"loadings\[0\] · loadings\[1\] = .*orthogonal",
    ),
    "means-short": (lambda d: {"means": d["means"][:-1]}, r"means has 5 entries"),
    "std-negative": (lambda d: {"stds": [-1.0, *d["stds"][1:]]}, r"stds\[0\]"),
    "score-range-overflows": (
        lambda d: {"score_min": -1e308, "score_max": 1e308},
        r"score_min.*finite difference",
    ),
    "min-above-max": (lambda d: {"score_min": 1.0, "score_max": 0.0}, r"score_min"),
    "n_features-0": (lambda d: {"n_features": 0}, r"n_features"),
    "danger-weights-huge": (lambda d: {"danger_weights": [1e300] * 6}, r"danger_weights"),
    "variance-threshold-2": (lambda d: {"variance_threshold": 2.0}, r"variance_threshold"),
    "score-map-unordered": (lambda d: {"score_map": [[1.0, 0.5], [0.0, 0.7]]}, r"score_map"),
    "feature-names-short": (
        lambda d: {"feature_names": list("abcde")},
        r"feature_names has 5 entries; n_features = 6",
    ),
    "feature-names-twice": (
        lambda d: {"feature_names": list("abcdea")},
        r"feature_names\[5\] = \"a\" appears twice",
    ),
    "feature-names-empty-name": (
        lambda d: {"feature_names": ["a", "b", " ", "d", "e", "f"]},
        r"feature_names\[2\] is empty",
    ),
}


def test_a_fitted_frame_and_a_degenerate_one_read_back(good: dict) -> None:
    assert fsapio.SafetyModel.from_json(json.dumps(good)).to_json() == json.dumps(
        good, separators=(",", ":")
    )
    flat = fsapio.SafetyModel.fit(np.ones((4, 3)))
    assert fsapio.SafetyModel.from_json(flat.to_json()) == flat
    paper = fsapio.runs.calibrated_frame(TINY)
    assert fsapio.SafetyModel.from_json(paper.to_json()) == paper


@pytest.mark.parametrize("case", list(BAD))
def test_from_json_names_the_bad_field(good: dict, case: str) -> None:
    change, pattern = BAD[case]
    with pytest.raises(fsapio.SafetyModelJsonError, match=rf"safety_model\.{pattern}"):
        fsapio.SafetyModel.from_json(edited(good, **change(good)))


# ------------------------------------------------------------------ column names
@pytest.fixture(scope="module")
def calibrated() -> fsapio.SafetyModel:
    return fsapio.runs.calibrated_frame(TINY)


def renamed(model: fsapio.SafetyModel, names: list[str] | None) -> fsapio.SafetyModel:
    data = json.loads(model.to_json())
    if names is None:
        del data["feature_names"]  # a frame written before frames stored names
    else:
        data["feature_names"] = names
    return fsapio.SafetyModel.from_json(json.dumps(data))


def test_the_frames_fsapio_fits_name_their_columns(calibrated) -> None:
    assert calibrated.feature_names == fsapio.INDICATOR_NAMES
    assert json.loads(calibrated.to_json())["feature_names"] == list(fsapio.INDICATOR_NAMES)
    # a fit on a bare matrix knows no names, and its JSON has none
    assert frame(8).feature_names == ()
    assert "feature_names" not in json.loads(frame(8).to_json())


@pytest.mark.parametrize("entry", list(ENTRY_POINTS))
def test_a_frame_with_other_columns_is_refused_everywhere(calibrated, entry: str) -> None:
    names = list(fsapio.INDICATOR_NAMES)
    names[0], names[4] = names[4], names[0]  # same width, degree where approach_rate is
    with pytest.raises(fsapio.InvalidArgumentError) as info:
        ENTRY_POINTS[entry](renamed(calibrated, names))
    message = str(info.value)
    assert message.startswith("safety_model: was fitted on the columns degree, "), message
    assert '(column 0: "degree" where the rows have "approach_rate")' in message


def test_evaluate_refuses_a_frame_with_other_columns(calibrated, recorded) -> None:
    names = [f"column_{k}" for k in range(8)]
    with pytest.raises(fsapio.InvalidArgumentError, match="safety_model: was fitted on"):
        fsapio.runs.evaluate(
            TINY,
            recorded.times,
            recorded.positions,
            recorded.velocities,
            renamed(calibrated, names),
        )


def test_a_frame_written_before_names_still_loads_and_runs(calibrated) -> None:
    old = renamed(calibrated, None)
    assert old.feature_names == ()
    named = fsapio.simulate(TINY, "fsa-apf", safety_model=calibrated, record=("scores",))
    unnamed = fsapio.simulate(TINY, "fsa-apf", safety_model=old, record=("scores",))
    np.testing.assert_array_equal(named.scores, unnamed.scores)
