"""Running a scenario: [`simulate`][fsapio.simulate], its [`SimResult`][fsapio.SimResult], and
[`load`][fsapio.load]."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float_array
from fsapio._atomic import atomic_open
from fsapio._limits import MAX_SEED
from fsapio._progress import ProgressArg, check_progress, step_progress
from fsapio._trajectory_table import trajectory_table
from fsapio.orca import simulate_orca
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario
from fsapio.simulation import warn_unreachable_goals

CONTROLLER_NAMES: tuple[str, ...] = (*_fsapio.CONTROLLER_NAMES, "orca")
"""The controllers [`simulate`][fsapio.simulate] knows (``"orca"`` needs the optional pyrvo
package: ``pip install fsapio[orca]``)."""

_ARRAYS = ("times", "positions", "velocities", "scores", "zones", "indicators")
_FORMAT = "fsapio.SimResult/1"

RECORDED_ARRAYS: tuple[str, ...] = tuple(_fsapio.RECORDED_ARRAYS)
"""The per-drone arrays a run can record (``simulate(..., record=...)``); ``times``
(s) is always recorded."""
DEFAULT_MAX_RECORDING_BYTES: int = int(_fsapio.DEFAULT_MAX_RECORDING_BYTES)
"""The default recording budget of [`simulate`][fsapio.simulate], in bytes (2 GiB)."""


class SimResult:
    """A run: recorded arrays (every ``record_every``-th step, the initial state included)
    and the run's metrics.

    Built by [`simulate`][fsapio.simulate], [`evaluate`][fsapio.evaluate] and
    [`load`][fsapio.load]; its attributes are ``times`` (T,) s; ``positions``,
    ``velocities`` (T, N, 3) m and m/s; ``scores`` (T, N) in [0, 1]; ``zones`` (T, N)
    int8; ``indicators`` (T, N, M), the columns of ``safety_model.feature_names`` (the
    eight indicators, the two obstacle columns when the scenario has obstacles, then the
    closest-approach columns of ``safety.columns``); ``metrics``; ``safety_model`` (its
    name: [`frame`][fsapio.SimResult.frame]); ``scenario``, ``controller``, ``seed`` and
    ``record_every``, what reproduces the run; and ``record``, the names of the per-drone arrays
    recorded — an array left out of the recording (``simulate(..., record=("positions",))``) is
    ``None``.

    Parameters
    ----------
    arrays
        ``"times"`` and the recorded per-drone arrays, by name.
    metrics
        The run's metrics (docs/method.md §6), floats by name.
    safety_model
        The frozen frame the scores were computed in.
    scenario
        The scenario flown.
    controller
        The controller's name (``"external"`` for [`evaluate`][fsapio.evaluate]).
    seed
        The controller's seed.
    record_every
        The recording interval, in steps.
    """

    def __init__(
        self,
        arrays: dict[str, NDArray[Any]],
        metrics: dict[str, float],
        safety_model: SafetyModel,
        scenario: Scenario,
        controller: str,
        seed: int,
        record_every: int,
    ) -> None:
        self.times: NDArray[np.float64] = arrays["times"]
        self.positions: NDArray[np.float64] | None = arrays.get("positions")
        self.velocities: NDArray[np.float64] | None = arrays.get("velocities")
        self.scores: NDArray[np.float64] | None = arrays.get("scores")
        self.zones: NDArray[np.int8] | None = arrays.get("zones")
        self.indicators: NDArray[np.float64] | None = arrays.get("indicators")
        self.record: tuple[str, ...] = tuple(name for name in RECORDED_ARRAYS if name in arrays)
        self.metrics = dict(metrics)
        self.safety_model = safety_model
        self.scenario = scenario
        self.controller = controller
        self.seed = seed
        self.record_every = record_every

    @property
    def frame(self) -> str:
        """The name of the frame the scores are in ([`SafetyModel.name`][fsapio.SafetyModel.name]:
        ``"general-1"``, ``"scenario:paper"``, …)."""
        return self.safety_model.name

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the run to an ``.npz`` file.

        The file holds the arrays, and as JSON the metrics, the scenario
        ([`Scenario.to_dict`][fsapio.Scenario.to_dict]), controller, seed, ``record_every``,
        the safety frame and the fsapio version. It is written under a temporary name and
        renamed, so an interrupted save never leaves a truncated file.

        Parameters
        ----------
        path
            The file to write (replaced if it exists).

        Returns
        -------
        Path
            ``path``.
        """
        path = Path(path)
        metadata = {
            "format": _FORMAT,
            "fsapio_version": _fsapio.__version__,
            "scenario": self.scenario.to_dict(),
            "controller": self.controller,
            "seed": self.seed,
            "record_every": self.record_every,
            "record": list(self.record),
            "metrics": self.metrics,
            "frame": self.frame,
            "safety_model": self.safety_model.to_json(),
        }
        arrays = {name: getattr(self, name) for name in ("times", *self.record)}
        with atomic_open(path, "wb") as handle:
            np.savez_compressed(handle, metadata=np.array(json.dumps(metadata)), **arrays)
        return path

    def to_arrow(self) -> Any:
        """The recorded arrays as a ``pyarrow.Table`` in long form.

        One row per recorded step and drone (step-major), columns ``t`` (s), ``id`` (the drone's
        index), then what the run recorded: ``x``, ``y``, ``z`` (m), ``vx``, ``vy``, ``vz``
        (m/s), ``score``, ``zone`` (0 safe, 1 alert, 2 high-risk) and one column per indicator
        ([`fsapio.INDICATOR_NAMES`][fsapio.INDICATOR_NAMES], then the obstacle columns). Its
        ``t, id, x, y, z`` (and velocity) columns form a flight log that
        [`fsapio.flight_log`][fsapio.flight_log] and ``fsapio score`` read (``score`` and
        ``zone`` they ignore; select the columns before writing, as other names are refused).

        Returns
        -------
        pyarrow.Table
            T·N rows.
        """
        return trajectory_table(self)

    def to_pandas(self) -> Any:
        """[`to_arrow`][fsapio.SimResult.to_arrow] as a ``pandas.DataFrame``.

        Returns
        -------
        pandas.DataFrame
            T·N rows.

        Raises
        ------
        ImportError
            Without pandas (it is optional), saying so.
        """
        import importlib.util

        if importlib.util.find_spec("pandas") is None:
            raise ImportError(
                "SimResult.to_pandas needs pandas (pip install pandas); "
                "SimResult.to_arrow gives the same table without it"
            ) from None
        return self.to_arrow().to_pandas()

    def __repr__(self) -> str:
        t, n = len(self.times), self.scenario.n_drones
        return (
            f"SimResult(scenario={self.scenario.name!r}, controller={self.controller!r}, "
            f"seed={self.seed}, steps={t}, drones={n})"
        )


def recorded(result: SimResult, name: str) -> NDArray[Any]:
    """The per-drone array ``name`` (one of [`RECORDED_ARRAYS`][fsapio.RECORDED_ARRAYS]) of
    ``result``; a ``ValueError`` naming it if the run left it out of its recording."""
    array = getattr(result, name)
    if array is None:
        raise _fsapio.InvalidArgumentError(
            f"the run did not record {name} (recorded: {', '.join(result.record) or 'nothing'}); "
            f"simulate it with record including {name!r}"
        )
    return array


def load(path: str | os.PathLike[str]) -> SimResult:
    """Reads a run written by [`SimResult.save`][fsapio.SimResult.save].

    Parameters
    ----------
    path
        The ``.npz`` file.

    Returns
    -------
    SimResult
        The run as it was saved.

    Raises
    ------
    ValueError
        The file is not such a run — truncated, corrupt, empty, another format — naming
        the file.
    OSError
        The file cannot be opened (missing, unreadable, a directory): ``open``'s own error.

    Examples
    --------
    >>> import os, tempfile, numpy as np, fsapio
    >>> run = fsapio.simulate(fsapio.Scenario.antipodal(n=4))
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     again = fsapio.load(run.save(os.path.join(folder, "run.npz")))
    >>> bool(np.array_equal(again.positions, run.positions))
    True
    """
    # The file is opened here, not by np.load: np.load leaks its handle when the zip
    # directory is unreadable (a truncated file), a ResourceWarning per bad file.
    with open(path, "rb") as handle:  # the file system's own words if it cannot
        try:
            return _load(path, handle)
        except MemoryError:
            raise
        except ValueError as error:
            if str(error).startswith(f"{path}: "):
                raise
            problem = str(error)
        except Exception as error:
            # Damaged bytes surface from zipfile (BadZipFile, bad CRC, a seek to an
            # offset the damaged directory names: OSError), zlib, the .npy header
            # parser (tokenize.TokenError, SyntaxError), json, the metadata keys...
            problem = f"{type(error).__name__}: {error}"
    raise _fsapio.InvalidArgumentError(
        f"{path}: not a readable fsapio result (an .npz written by SimResult.save); the "
        f"file is truncated, corrupt or of another kind ({' '.join(problem.split())})"
    ) from None


#: The shape of each recorded array: T snapshots, N drones (the scenario's), M columns.
_SHAPES = {
    "times": ("T",),
    "positions": ("T", "N", 3),
    "velocities": ("T", "N", 3),
    "scores": ("T", "N"),
    "zones": ("T", "N"),
    "indicators": ("T", "N", "M"),
}


def _require_consistent_shapes(
    path: str | os.PathLike[str], arrays: Mapping[str, np.ndarray], n: int
) -> None:
    """Every array of a saved result agrees on T (the snapshots) and on N = ``n`` (the
    scenario's drones): an ``InvalidArgumentError`` naming the file and the array
    otherwise (a file cut or edited by hand)."""
    sizes: dict[str, int] = {"N": n}
    for name, array in arrays.items():
        expected = _SHAPES.get(name)
        if expected is None:
            continue
        problem = array.ndim != len(expected)
        for axis, size in enumerate(expected):
            if problem:
                break
            if isinstance(size, int):
                problem = array.shape[axis] != size
            else:
                problem = sizes.setdefault(size, array.shape[axis]) != array.shape[axis]
        if problem:
            want = ", ".join(
                str(sizes.get(x, x)) if isinstance(x, str) else str(x) for x in expected
            )
            raise _fsapio.InvalidArgumentError(
                f"{path}: {name} has shape {array.shape}; expected ({want}) to match the "
                f"other arrays and the scenario's {n} drones (the file was cut or edited)"
            )


def _load(path: str | os.PathLike[str], handle: BinaryIO) -> SimResult:
    # np.load reads anything that is neither a zip nor an .npy as a pickle and then
    # advises allow_pickle, which is unsafe; every .npz begins with a zip header.
    if handle.read(2) != b"PK":
        raise _fsapio.InvalidArgumentError("not a zip archive, which every .npz is")
    handle.seek(0)
    return _load_archive(path, handle)


def _load_archive(path: str | os.PathLike[str], handle: BinaryIO) -> SimResult:
    with np.load(handle, allow_pickle=False) as data:
        if "metadata" not in data.files:
            raise _fsapio.InvalidArgumentError(f"{path}: not a fsapio result (no metadata)")
        metadata = json.loads(str(data["metadata"]))
        if metadata.get("format") != _FORMAT:
            raise _fsapio.InvalidArgumentError(f"{path}: unknown format {metadata.get('format')!r}")
        recorded = ("times", *metadata.get("record", RECORDED_ARRAYS))
        missing = [name for name in recorded if name not in data.files]
        if missing:
            raise _fsapio.InvalidArgumentError(f"{path}: missing arrays {missing}")
        arrays = {name: data[name] for name in recorded}
    scenario = Scenario.from_dict(metadata["scenario"])
    _require_consistent_shapes(path, arrays, len(scenario.positions))
    return SimResult(
        arrays,
        metadata["metrics"],
        SafetyModel.from_json(metadata["safety_model"]),
        scenario,
        metadata["controller"],
        int(metadata["seed"]),
        int(metadata["record_every"]),
    )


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
