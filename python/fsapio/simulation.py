"""Running a scenario: :func:`simulate`, its :class:`SimResult`, and :func:`load`."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float_array
from fsapio._atomic import atomic_open
from fsapio.orca import simulate_orca
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario

#: The controllers :func:`simulate` knows ("orca" needs the optional pyrvo package).
CONTROLLER_NAMES: tuple[str, ...] = (*_fsapio.CONTROLLER_NAMES, "orca")

_ARRAYS = ("times", "positions", "velocities", "scores", "zones", "indicators")
_FORMAT = "fsapio.SimResult/1"


class SimResult:
    """A run: recorded arrays (every ``record_every``-th step, the initial state
    included) and the run's metrics.

    ``times`` (T,) s; ``positions``, ``velocities`` (T, N, 3); ``scores`` (T, N) in
    [0, 1]; ``zones`` (T, N) int8; ``indicators`` (T, N, M) with M = 8, or 10 with the
    two obstacle columns when the scenario has obstacles; ``metrics`` a dict of floats;
    ``safety_model`` the frozen frame the scores were computed in; ``scenario``,
    ``controller``, ``seed`` and ``record_every`` what reproduces the run.
    """

    def __init__(
        self,
        arrays: dict[str, NDArray[np.generic]],
        metrics: dict[str, float],
        safety_model: SafetyModel,
        scenario: Scenario,
        controller: str,
        seed: int,
        record_every: int,
    ) -> None:
        self.times: NDArray[np.float64] = arrays["times"]
        self.positions: NDArray[np.float64] = arrays["positions"]
        self.velocities: NDArray[np.float64] = arrays["velocities"]
        self.scores: NDArray[np.float64] = arrays["scores"]
        self.zones: NDArray[np.int8] = arrays["zones"]
        self.indicators: NDArray[np.float64] = arrays["indicators"]
        self.metrics = dict(metrics)
        self.safety_model = safety_model
        self.scenario = scenario
        self.controller = controller
        self.seed = seed
        self.record_every = record_every

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the run to an ``.npz`` file: the arrays, and as JSON the metrics,
        the scenario (:meth:`Scenario.to_dict`), controller, seed, ``record_every``, the
        safety frame and the fsapio version. The file is written under a temporary
        name and renamed, so an interrupted save never leaves a truncated file."""
        path = Path(path)
        metadata = {
            "format": _FORMAT,
            "fsapio_version": _fsapio.__version__,
            "scenario": self.scenario.to_dict(),
            "controller": self.controller,
            "seed": self.seed,
            "record_every": self.record_every,
            "metrics": self.metrics,
            "safety_model": self.safety_model.to_json(),
        }
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        with atomic_open(path, "wb") as handle:
            np.savez_compressed(handle, metadata=np.array(json.dumps(metadata)), **arrays)
        return path

    def __repr__(self) -> str:
        t, n = self.scores.shape
        return (
            f"SimResult(scenario={self.scenario.name!r}, controller={self.controller!r}, "
            f"seed={self.seed}, steps={t}, drones={n})"
        )


def load(path: str | os.PathLike[str]) -> SimResult:
    """Reads a run written by :meth:`SimResult.save`."""
    with np.load(path, allow_pickle=False) as data:
        if "metadata" not in data.files:
            raise ValueError(f"{path}: not a fsapio result (no metadata)")
        metadata = json.loads(str(data["metadata"]))
        if metadata.get("format") != _FORMAT:
            raise ValueError(f"{path}: unknown format {metadata.get('format')!r}")
        missing = [name for name in _ARRAYS if name not in data.files]
        if missing:
            raise ValueError(f"{path}: missing arrays {missing}")
        arrays = {name: data[name] for name in _ARRAYS}
    return SimResult(
        arrays,
        metadata["metrics"],
        SafetyModel.from_json(metadata["safety_model"]),
        Scenario.from_dict(metadata["scenario"]),
        metadata["controller"],
        int(metadata["seed"]),
        int(metadata["record_every"]),
    )


def calibrated_frame(scenario: Scenario) -> SafetyModel:
    """The scenario's default frozen frame: fitted on a plain-APF run of it."""
    steps = round(scenario.parameters()["sim.duration"] / scenario.parameters()["sim.dt"])
    return simulate(scenario, "apf", record_every=max(steps, 1)).safety_model


def evaluate(
    scenario: Scenario,
    times: ArrayLike,
    positions: ArrayLike,
    velocities: ArrayLike,
    safety_model: SafetyModel | None = None,
) -> SimResult:
    """Scores a trajectory fsapio did not fly (an outside method, a recorded flight):
    ``times`` (T,) strictly increasing, ``positions`` and ``velocities`` (T, N, 3) for
    the N drones of ``scenario``, which supplies the obstacles, targets, thresholds
    and parameters. Returns a :class:`SimResult` (controller "external") with the
    indicators, scores and zones of every step and the metrics of SPEC.md §6, in
    ``safety_model`` (default: the scenario's calibrated frame)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a fsapio.Scenario; got {type(scenario).__name__}")
    model = calibrated_frame(scenario) if safety_model is None else safety_model
    arrays, metrics = _fsapio.evaluate(
        scenario._native,
        model._native,
        as_float_array(times, "times"),
        as_float_array(positions, "positions"),
        as_float_array(velocities, "velocities"),
    )
    return SimResult(arrays, metrics, model, scenario, "external", 0, 1)


def simulate(
    scenario: Scenario | str,
    controller: str = "fsa-apf",
    seed: int = 0,
    record_every: int = 1,
    safety_model: SafetyModel | None = None,
) -> SimResult:
    """Simulates ``scenario`` (a :class:`Scenario`, or a built-in name with its default
    options) under ``controller`` (one of :data:`CONTROLLER_NAMES`).

    ``seed`` seeds the controller's random stream (the scenario's own perturbations are
    fixed when the scenario is built). ``safety_model`` is the frozen frame for the
    scores; by default it is calibrated on a plain-APF run of the same scenario, so
    that runs of different controllers on one scenario are scored alike. The GIL is
    released while Rust simulates.
    """
    if isinstance(scenario, str):
        scenario = Scenario.named(scenario)
    if not isinstance(scenario, Scenario):
        raise TypeError(
            f"scenario must be a fsapio.Scenario or a built-in name; got {type(scenario).__name__}"
        )
    if not isinstance(controller, str) or controller not in CONTROLLER_NAMES:
        raise ValueError(
            f"unknown controller {controller!r}; the controllers are {', '.join(CONTROLLER_NAMES)}"
        )
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative int; got {seed!r}")
    if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)):
        raise TypeError(f"record_every must be an int; got {type(record_every).__name__}")
    if record_every < 1:
        raise ValueError(f"record_every must be at least 1; got {record_every}")
    if safety_model is not None and not isinstance(safety_model, SafetyModel):
        raise TypeError("safety_model must be a fsapio.SafetyModel")
    if controller == "orca":
        times, positions, velocities = simulate_orca(scenario)
        result = evaluate(scenario, times, positions, velocities, safety_model)
        every = int(record_every)
        thinned = {name: getattr(result, name)[::every] for name in _ARRAYS}
        return SimResult(
            thinned, result.metrics, result.safety_model, scenario, "orca", int(seed), every
        )
    native_model = None if safety_model is None else safety_model._native
    arrays, metrics, model = _fsapio.simulate(
        scenario._native, controller, int(seed), int(record_every), native_model
    )
    return SimResult(
        arrays, metrics, SafetyModel(model), scenario, controller, int(seed), int(record_every)
    )
