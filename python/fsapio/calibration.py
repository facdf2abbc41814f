"""The frozen frame a run scores in (docs/method.md §2a): the general frame shipped with
fsapio, or one calibrated on the scenario itself."""

from __future__ import annotations

from fsapio import _fsapio
from fsapio._progress import ProgressArg, check_progress, step_progress
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario


def calibrate(
    scenario: Scenario, *, calibration: str | None = None, progress: ProgressArg = None
) -> SafetyModel:
    """The frozen frame calibrated on ``scenario`` itself (docs/method.md §2a).

    Fitted on plain-APF calibration flights of it (the paper's field, no filter; the
    scenario and up to 7 copies with jittered starts, at most 4 million drone-steps). The
    frame is named ``"scenario:NAME"`` ([`SafetyModel.name`][fsapio.SafetyModel.name]). This
    is what a run scores in with ``safety.frame = "scenario"``, or when the general frame
    does not fit ([`default_frame`][fsapio.default_frame]).

    Parameters
    ----------
    scenario
        The scenario flown.
    calibration
        One of [`fsapio.CALIBRATION_NAMES`][fsapio.CALIBRATION_NAMES]; None: the scenario's
        ``safety.calibration``.
    progress
        Reports the flights' steps as [`simulate`][fsapio.simulate] does (by default a bar on
        a terminal once it has lasted 2 s).

    Returns
    -------
    SafetyModel
        The calibrated frame.

    Raises
    ------
    TypeError
        ``scenario`` is not a [`Scenario`][fsapio.Scenario].
    KeyboardInterrupt
        Ctrl-C, within about 50 ms.
    """
    check_progress(progress)
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    if calibration is not None:
        scenario = scenario.with_parameters({"safety.calibration": calibration})
    with step_progress(progress, f"{scenario.name} · calibration") as report:
        return SafetyModel(_fsapio.calibrate(scenario._native, report))


def calibrated_frame(scenario: Scenario) -> SafetyModel:
    """[`calibrate`][fsapio.calibrate] with the scenario's own ``safety.calibration`` (the name the
    scripts of ``benchmarks/`` and ``examples/`` use)."""
    return calibrate(scenario)


def general_frame(scenario: Scenario) -> SafetyModel | None:
    """The general frame shipped with fsapio for ``scenario``'s indicator rows.

    docs/method.md §2a "The general frame": fitted once by
    ``benchmarks/fit_general_frame.py`` on a library of generated scenarios, one frame per
    row layout. It does not fit when ``safety.columns`` and the obstacles give a layout it
    has no frame for, or when a parameter its meaning rests on (the indicators' constants,
    θ1, θ2, the conflict distances, ``safety.calibration``) differs from the value it was
    fitted with ([`general_frame_mismatch`][fsapio.general_frame_mismatch] names it).

    Parameters
    ----------
    scenario
        The scenario whose rows are scored.

    Returns
    -------
    SafetyModel or None
        The frame, or None when it does not fit.

    Raises
    ------
    TypeError
        ``scenario`` is not a [`Scenario`][fsapio.Scenario].
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    native = _fsapio.general_frame(scenario._native)
    return None if native is None else SafetyModel(native)


def general_frame_mismatch(scenario: Scenario) -> tuple[str, str, str] | None:
    """The first parameter that keeps the general frame from ``scenario``.

    Parameters
    ----------
    scenario
        The scenario.

    Returns
    -------
    tuple of str, or None
        ``(name, value the frame was fitted with, scenario's value)``, or None when the
        general frame fits.

    Raises
    ------
    TypeError
        ``scenario`` is not a [`Scenario`][fsapio.Scenario].
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    return _fsapio.general_frame_mismatch(scenario._native)


def default_frame(scenario: Scenario, *, progress: ProgressArg = None) -> SafetyModel:
    """The frame a run of ``scenario`` scores in when it is given none.

    What [`simulate`][fsapio.simulate], [`fsapio.Simulation`][fsapio.Simulation],
    [`evaluate`][fsapio.evaluate], [`fsapio.compare`][fsapio.compare] and the environments
    use: the general frame ([`general_frame`][fsapio.general_frame]) when ``safety.frame =
    "general"`` (the default) and it fits, else [`calibrate`][fsapio.calibrate] on the
    scenario. [`SafetyModel.name`][fsapio.SafetyModel.name] says which.

    Parameters
    ----------
    scenario
        The scenario.
    progress
        Reports a calibration's steps as [`simulate`][fsapio.simulate] does.

    Returns
    -------
    SafetyModel
        The frame.

    Raises
    ------
    TypeError
        ``scenario`` is not a [`Scenario`][fsapio.Scenario].
    """
    check_progress(progress)
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    with step_progress(progress, f"{scenario.name} · calibration") as report:
        return SafetyModel(_fsapio.default_frame(scenario._native, report))
