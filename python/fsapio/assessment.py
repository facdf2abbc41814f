"""What the zones mean (docs/method.md §2a): danger labels and the test of a frame.

A drone-step is **danger** when the drone is in a conflict (another drone closer than
``metrics.conflict_distance``, or an obstacle clearance below
``metrics.obstacle_conflict_distance``) at some step within the next
[`DANGER_HORIZON`][fsapio.DANGER_HORIZON] = 3 s. The test of a frame: on Monte-Carlo plain-APF runs
not used to fit it, the high-risk zone (score ≥ θ2) must catch at least 90% of danger drone-steps
(recall) while holding at most 10% of all drone-steps (share); [`assess_frame`][fsapio.assess_frame]
reports recall, precision, share and the raw score's ROC AUC.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float, as_float_array
from fsapio._limits import check_runs
from fsapio.calibration import calibrate, default_frame
from fsapio.safety import SafetyModel
from fsapio.scenario import NOMINAL_OPTIONS, SCENARIO_NAMES, Scenario

DANGER_HORIZON: float = float(_fsapio.DANGER_HORIZON)
"""T_c, s: the look-ahead of the danger label (a drone-step is danger when the drone is
in a conflict within the next T_c)."""
CALIBRATION_NAMES: tuple[str, ...] = tuple(_fsapio.CALIBRATION_NAMES)
"""The values of ``safety.calibration`` (the first, ``"danger-weighted"``, is the
default)."""
#: The test of docs/method.md §2a: recall at least this …
REQUIRED_RECALL: float = 0.9
#: … and share at most this.
MAX_SHARE: float = 0.1


def danger_labels(
    scenario: Scenario,
    times: ArrayLike,
    positions: ArrayLike,
    *,
    event: str = "in-conflict",
    horizon: float = DANGER_HORIZON,
) -> NDArray[np.bool_]:
    """(T, N) danger labels of a recorded trajectory in ``scenario``'s obstacles and
    conflict thresholds (docs/method.md §2a).

    Parameters
    ----------
    scenario
        Supplies the obstacles and the conflict thresholds.
    times
        (T,) strictly increasing, s.
    positions
        (T, N, 3), m.
    event
        ``"in-conflict"``: a drone-step is danger when the drone is in a conflict within
        the next ``horizon``; ``"entry"`` counts only a pair's entry into conflict (a
        rising edge, as the ``conflicts`` metric does) instead of being in one.
    horizon
        T_c, s: the look-ahead of the label (default
        [`DANGER_HORIZON`][fsapio.DANGER_HORIZON]).

    Returns
    -------
    numpy.ndarray
        (T, N) bool.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    return _fsapio.danger_labels(
        scenario._native,
        as_float_array(times, "times"),
        as_float_array(positions, "positions"),
        event,
        as_float(horizon, "horizon"),
    )


class FrameAssessment:
    """The test of a frame on plain-APF runs.

    Its attributes: ``auc`` (raw score vs danger), ``recall``, ``precision``, ``share``
    (of the high-risk zone), ``danger_safe`` (danger drone-steps scored ≤ θ1), the counts
    ``drone_steps``, ``danger_steps`` and ``high_risk_steps``, and ``passes``; ``frame``
    and ``calibration`` name the frame tested ([`SafetyModel.name`][fsapio.SafetyModel.name]).

    Parameters
    ----------
    scenario
        The scenario's name.
    runs
        The number of runs the measures pool.
    frame
        The frame tested.
    values
        The measures, by attribute name.
    """

    def __init__(
        self, scenario: str, runs: int, frame: SafetyModel, values: dict[str, Any]
    ) -> None:
        self.scenario = scenario
        self.runs = runs
        self.frame: str = frame.name
        self.calibration: str = frame.calibration
        self.auc: float = values["auc"]
        self.recall: float = values["recall"]
        self.precision: float = values["precision"]
        self.share: float = values["share"]
        self.danger_safe: float = values["danger_safe"]
        self.drone_steps: int = values["drone_steps"]
        self.danger_steps: int = values["danger_steps"]
        self.high_risk_steps: int = values["high_risk_steps"]
        self.passes: bool = values["passes"]

    def as_dict(self) -> dict[str, Any]:
        """Everything as plain data.

        Returns
        -------
        dict
            The attributes by name.
        """
        return dict(vars(self))

    def __str__(self) -> str:
        def pct(x: float) -> str:
            return "–" if math.isnan(x) else f"{100 * x:.1f}%"

        auc = "–" if math.isnan(self.auc) else f"{self.auc:.3f}"
        verdict = "passes" if self.passes else "fails"
        return (
            f"{self.scenario} ({self.frame}, {self.calibration}, {self.runs} runs): AUC {auc}, "
            f"recall {pct(self.recall)}, precision {pct(self.precision)}, "
            f"share {pct(self.share)}, danger called safe {pct(self.danger_safe)} "
            f"({self.danger_steps} danger of {self.drone_steps} drone-steps) — {verdict}"
        )

    def __repr__(self) -> str:
        return f"FrameAssessment({self})"


def _instances(
    scenario: Scenario | Sequence[Scenario] | str, runs: int, seed: int, options: dict[str, Any]
):
    if isinstance(scenario, str):
        if scenario not in SCENARIO_NAMES:
            raise _fsapio.InvalidArgumentError(
                f"unknown scenario {scenario!r}; the built-in scenarios are "
                f"{', '.join(SCENARIO_NAMES)}"
            )
        tests = [Scenario.named(scenario, seed=seed + k, **options) for k in range(runs)]
        fixed = NOMINAL_OPTIONS.get(scenario, {})
        nominal = Scenario.named(scenario, seed=0, **{**options, **fixed})
        return scenario, nominal, tests
    if isinstance(scenario, Scenario):
        if options:
            raise TypeError("scenario options are only for built-in scenario names")
        return scenario.name, scenario, [scenario]
    if (
        isinstance(scenario, Sequence)
        and scenario
        and all(isinstance(s, Scenario) for s in scenario)
    ):
        if options:
            raise TypeError("scenario options are only for built-in scenario names")
        instances = [s for s in scenario if isinstance(s, Scenario)]
        return instances[0].name, instances[0], instances
    raise TypeError(
        "scenario must be a fsapio.Scenario, a non-empty sequence of them or a built-in name; "
        f"got {type(scenario).__name__}"
    )


def assess_frame(
    scenario: Scenario | Sequence[Scenario] | str,
    safety_model: SafetyModel | None = None,
    *,
    runs: int = 10,
    seed: int = 1,
    calibration: str | None = None,
    **scenario_options: Any,
) -> FrameAssessment:
    """The test of docs/method.md §2a of a frame on ``runs`` plain-APF Monte-Carlo runs.

    For a built-in name, run k is ``Scenario.named(name, seed=seed + k,
    **scenario_options)``. Runs in parallel in Rust (GIL released).

    Parameters
    ----------
    scenario
        A built-in name (run k as above); a given [`Scenario`][fsapio.Scenario] is flown
        once, as is, and a sequence of them each once.
    safety_model
        The frame to test. Without it, the frame those runs would score in
        ([`fsapio.default_frame`][fsapio.default_frame] of the nominal geometry, seed 0, as
        [`fsapio.compare`][fsapio.compare] picks it): the general frame, which no built-in scenario
        was used to fit, or — with ``safety.frame = "scenario"`` in the scenario options'
        parameters, or with ``calibration`` given — a frame calibrated on the nominal
        geometry (for ``forest``, whose geometry is the seed, the seed-0 forest), so with
        ``seed ≥ 1`` no test run was used to fit it. For a sequence of scenarios, the
        first one's default frame: give ``safety_model`` to test a frame fitted
        elsewhere.
    runs
        The number of Monte-Carlo runs.
    seed
        The seed of the first run.
    calibration
        One of [`CALIBRATION_NAMES`][fsapio.CALIBRATION_NAMES]: asks for the per-scenario
        calibration with it.
    **scenario_options
        Options of the built-in scenario (``n``, ``perturbation``, …).

    Returns
    -------
    FrameAssessment
        The measures and whether the frame passes.
    """
    runs = check_runs(runs)  # the limit of compare's, before any instance is built
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise _fsapio.InvalidArgumentError(f"seed must be a non-negative int; got {seed!r}")
    name, nominal, tests = _instances(scenario, int(runs), int(seed), scenario_options)
    if safety_model is None:
        if calibration is not None:
            safety_model = calibrate(nominal, calibration=calibration)
        else:
            safety_model = default_frame(nominal)
    elif not isinstance(safety_model, SafetyModel):
        raise TypeError("safety_model must be a fsapio.SafetyModel")
    values = _fsapio.assess_frame([t._native for t in tests], safety_model._native)
    return FrameAssessment(name, len(tests), safety_model, values)


def calibrate_on(
    scenarios: Sequence[Scenario], calibration: str = CALIBRATION_NAMES[0]
) -> SafetyModel:
    """A frame fitted on plain-APF flights of the given scenarios, e.g. on Monte-Carlo
    instances of a scenario instead of the jittered copies ``safety.calibration`` flies.

    Parameters
    ----------
    scenarios
        A non-empty sequence of [`Scenario`][fsapio.Scenario].
    calibration
        ``"danger-weighted"`` or ``"danger-anchored"`` (docs/zones.md); one of
        [`CALIBRATION_NAMES`][fsapio.CALIBRATION_NAMES].

    Returns
    -------
    SafetyModel
        The calibrated frame.

    Raises
    ------
    TypeError
        ``scenarios`` is empty or holds something else than scenarios.
    """
    scenarios = list(scenarios)
    if not scenarios or not all(isinstance(s, Scenario) for s in scenarios):
        raise TypeError("scenarios must be a non-empty sequence of fsapio.Scenario")
    return SafetyModel(_fsapio.calibrate_on([s._native for s in scenarios], calibration))
