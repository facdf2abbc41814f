"""Running a scenario: [`simulate`][fsapio.simulate] and [`evaluate`][fsapio.evaluate]; the
result they return is [`fsapio.sim_result`][fsapio.SimResult]'s and the frame they score in
[`fsapio.calibration`][fsapio.default_frame]'s (both re-exported here)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import ArrayLike

from fsapio import _fsapio
from fsapio._arrays import as_float_array
from fsapio._limits import MAX_SEED
from fsapio._progress import ProgressArg, check_progress, step_progress
from fsapio.calibration import (
    calibrate,
    calibrated_frame,
    default_frame,
    general_frame,
    general_frame_mismatch,
)
from fsapio.orca import simulate_orca
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario
from fsapio.sim_result import (
    DEFAULT_MAX_RECORDING_BYTES,
    RECORDED_ARRAYS,
    SimResult,
    load,
    recorded,
)
from fsapio.simulation import warn_unreachable_goals

__all__ = [
    "CONTROLLER_NAMES",
    "DEFAULT_MAX_RECORDING_BYTES",
    "RECORDED_ARRAYS",
    "SimResult",
    "calibrate",
    "calibrated_frame",
    "default_frame",
    "evaluate",
    "general_frame",
    "general_frame_mismatch",
    "load",
    "recorded",
    "recording_bytes",
    "simulate",
]

CONTROLLER_NAMES: tuple[str, ...] = (*_fsapio.CONTROLLER_NAMES, "orca")
"""The controllers [`simulate`][fsapio.simulate] knows (``"orca"`` needs the optional pyrvo
package: ``pip install fsapio[orca]``)."""


def evaluate(
    scenario: Scenario,
    times: ArrayLike,
    positions: ArrayLike,
    velocities: ArrayLike,
    safety_model: SafetyModel | None = None,
) -> SimResult:
    """Scores a trajectory fsapio did not fly (an outside method, a recorded flight).

    The indicators, scores and zones of every step and the metrics of docs/method.md §6
    are computed as for a run of fsapio's own.

    Parameters
    ----------
    scenario
        Supplies the obstacles, targets, body radii
        ([`Scenario.radii`][fsapio.Scenario.radii]: the collisions count pairs closer
        than r_i + r_j), thresholds and parameters for its N drones.
    times
        (T,) strictly increasing, s.
    positions
        (T, N, 3), m.
    velocities
        (T, N, 3), m/s.
    safety_model
        The frame of the scores (default: [`default_frame`][fsapio.default_frame], the general frame
        unless the scenario asks otherwise — never a frame fitted on the trajectory itself).

    Returns
    -------
    SimResult
        Controller ``"external"``, seed 0, every step recorded.

    Raises
    ------
    TypeError
        ``scenario`` is not a [`Scenario`][fsapio.Scenario].
    ValueError
        Arrays of the wrong shape or with non-finite values, ``times`` not strictly
        increasing, or a ``safety_model`` that does not fit; each names the argument.

    Examples
    --------
    A run fsapio flew, scored again from its trajectory alone, in its own frame:

    >>> import numpy as np, fsapio
    >>> scenario = fsapio.Scenario.antipodal(n=4)
    >>> run = fsapio.simulate(scenario)
    >>> scored = fsapio.evaluate(scenario, run.times, run.positions, run.velocities,
    ...                          safety_model=run.safety_model)
    >>> scored.controller, bool(np.array_equal(scored.scores, run.scores))
    ('external', True)
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    model = default_frame(scenario) if safety_model is None else safety_model
    arrays, metrics = _fsapio.evaluate(
        scenario._native,
        model._native,
        as_float_array(times, "times"),
        as_float_array(positions, "positions"),
        as_float_array(velocities, "velocities"),
    )
    return SimResult(arrays, metrics, model, scenario, "external", 0, 1)


def _record_names(record: str | Iterable[str]) -> list[str]:
    """The array names of ``record`` ("all", or names from
    [`RECORDED_ARRAYS`][fsapio.RECORDED_ARRAYS])."""
    if isinstance(record, str):
        if record == "all":
            return list(RECORDED_ARRAYS)
        record = (record,)
    try:
        names = list(record)
    except TypeError:
        raise TypeError(
            f"record must be 'all' or a sequence of array names; got {type(record).__name__}"
        ) from None
    for name in names:
        if name not in RECORDED_ARRAYS:
            raise _fsapio.InvalidArgumentError(
                f"record: unknown array {name!r}; the arrays are {', '.join(RECORDED_ARRAYS)}"
            )
    return names


def recording_bytes(
    scenario: Scenario | str, record_every: int = 1, record: str | Iterable[str] = "all"
) -> int:
    """The exact size in bytes of the arrays [`simulate`][fsapio.simulate] would record.

    ``(⌊steps/record_every⌋ + 1) · (8 + N·(24 p + 24 v + 8 s + 1 z + 8 M i))`` for the
    arrays kept (p, v, s, z, i are 1 when positions, velocities, scores, zones,
    indicators are recorded; M the width of the scenario's indicator rows: 8 or 10, 9 or
    12 with the closest-approach columns).

    Parameters
    ----------
    scenario
        A [`Scenario`][fsapio.Scenario] or a built-in name.
    record_every
        As for [`simulate`][fsapio.simulate].
    record
        As for [`simulate`][fsapio.simulate].

    Returns
    -------
    int
        Bytes.
    """
    if isinstance(scenario, str):
        scenario = Scenario.named(scenario)
    every = _check_record_every(record_every)
    return int(_fsapio.recording_bytes(scenario._native, every, _record_names(record)))


def _check_record_every(record_every: object) -> int:
    if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)):
        raise TypeError(f"record_every must be an int; got {type(record_every).__name__}")
    if record_every < 1:
        raise _fsapio.InvalidArgumentError(f"record_every must be at least 1; got {record_every}")
    return int(record_every)


def simulate(
    scenario: Scenario | str,
    controller: str = "fsa-apf",
    seed: int = 0,
    record_every: int = 1,
    safety_model: SafetyModel | None = None,
    *,
    record: str | Iterable[str] = "all",
    max_recording_bytes: int = DEFAULT_MAX_RECORDING_BYTES,
    progress: ProgressArg = None,
) -> SimResult:
    """Simulates ``scenario`` under ``controller`` and records the run.

    The GIL is released while Rust simulates; Ctrl-C (during the calibration too) raises
    ``KeyboardInterrupt`` within about 50 ms. ``"orca"`` runs in pyrvo and reports no
    progress.

    Parameters
    ----------
    scenario
        A [`Scenario`][fsapio.Scenario], or a built-in name (one of
        [`SCENARIO_NAMES`][fsapio.SCENARIO_NAMES]) with its default options.
    controller
        One of [`CONTROLLER_NAMES`][fsapio.CONTROLLER_NAMES].
    seed
        Seeds the controller's random stream (the scenario's own perturbations are fixed
        when the scenario is built).
    record_every
        Every ``record_every``-th step is recorded (steps 0, k, 2k, …); the metrics always
        cover every step.
    safety_model
        The frozen frame for the scores; by default [`default_frame`][fsapio.default_frame]: the
        general frame shipped with fsapio (no calibration flight), or — with ``safety.frame =
        "scenario"``, or parameters the general frame was not fitted for — a calibration on
        plain-APF flights of the scenario first ([`calibrate`][fsapio.calibrate], at most 4 million
        drone-steps). The result's [`SimResult.frame`][fsapio.SimResult.frame] names the frame used.
        A given frame must have the columns of the scenario's indicator rows (8 or 10 with the
        paper's columns, 9 or 12 with the closest-approach columns; ``safety.columns``).
    record
        ``"all"`` or the names of the per-drone arrays to keep, from
        [`RECORDED_ARRAYS`][fsapio.RECORDED_ARRAYS] (``times`` always; the others are
        ``None`` in the result), e.g. ``record=("positions",)`` for a big swarm.
    max_recording_bytes
        The budget, in bytes, the recording's exact size
        ([`recording_bytes`][fsapio.recording_bytes]) is checked against before anything
        runs (default [`DEFAULT_MAX_RECORDING_BYTES`][fsapio.DEFAULT_MAX_RECORDING_BYTES],
        2 GiB).
    progress
        Progress in steps of the calibration flights and of the run: by default (None) a
        bar on standard error once the call has lasted 2 s, and only when standard error
        is a terminal; ``False`` never, ``True`` always, or a callable
        ``report(done, total)`` called from this thread about every 50 ms and once at the
        end (an exception it raises stops the run and is raised here).

    Returns
    -------
    SimResult
        The recorded arrays, the metrics of docs/method.md §6 and what reproduces the run.

    Raises
    ------
    ValueError
        An unknown scenario name or controller, a ``safety_model`` of the wrong width
        (naming ``safety_model``), or a recording larger than ``max_recording_bytes``
        (stating the estimate and the budget).
    KeyboardInterrupt
        Ctrl-C during the calibration or the run.

    Examples
    --------
    >>> import fsapio
    >>> result = fsapio.simulate(fsapio.Scenario.antipodal(n=4), controller="fsa-pio")
    >>> result.positions.shape[1:]
    (4, 3)
    >>> result.metrics["collisions"]
    0.0
    """
    check_progress(progress)
    if isinstance(scenario, str):
        scenario = Scenario.named(scenario)
    if not isinstance(scenario, Scenario):
        raise TypeError(
            f"scenario must be a fsapio.Scenario or a built-in name; got {type(scenario).__name__}"
        )
    if not isinstance(controller, str) or controller not in CONTROLLER_NAMES:
        raise _fsapio.InvalidArgumentError(
            f"unknown controller {controller!r}; the controllers are {', '.join(CONTROLLER_NAMES)}"
        )
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise _fsapio.InvalidArgumentError(f"seed must be a non-negative int; got {seed!r}")
    if seed > MAX_SEED:
        raise _fsapio.InvalidArgumentError(
            f"seed must be in [0, 2**64 - 1 = {MAX_SEED}]; got {seed}"
        )
    every = _check_record_every(record_every)
    if safety_model is not None and not isinstance(safety_model, SafetyModel):
        raise TypeError("safety_model must be a fsapio.SafetyModel")
    names = _record_names(record)
    if isinstance(max_recording_bytes, bool) or not isinstance(
        max_recording_bytes, (int, np.integer)
    ):
        raise TypeError(
            f"max_recording_bytes must be an int; got {type(max_recording_bytes).__name__}"
        )
    if max_recording_bytes < 0:
        raise _fsapio.InvalidArgumentError(
            f"max_recording_bytes must be >= 0; got {max_recording_bytes}"
        )
    budget = min(int(max_recording_bytes), 2**64 - 1)
    if controller == "orca":
        estimate = recording_bytes(scenario, every, names)
        if estimate > budget:
            raise _fsapio.InvalidArgumentError(
                f"max_recording_bytes: the recording would take {estimate} bytes but the "
                f"budget is {budget} bytes; record fewer arrays, raise record_every, "
                "or raise max_recording_bytes"
            )
        times, positions, velocities = simulate_orca(scenario)
        result = evaluate(scenario, times, positions, velocities, safety_model)
        thinned = {name: getattr(result, name)[::every] for name in ("times", *names)}
        return SimResult(
            thinned, result.metrics, result.safety_model, scenario, "orca", int(seed), every
        )
    warn_unreachable_goals(scenario, controller)
    native_model = None if safety_model is None else safety_model._native
    with step_progress(progress, f"{scenario.name} · {controller}") as report:
        arrays, metrics, model = _fsapio.simulate(
            scenario._native, controller, int(seed), every, native_model, names, budget, report
        )
    return SimResult(arrays, metrics, SafetyModel(model), scenario, controller, int(seed), every)
