"""A run's record: [`SimResult`][fsapio.SimResult], its file format
([`SimResult.save`][fsapio.SimResult.save], [`load`][fsapio.load]) and its tables."""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from fsapio import _fsapio
from fsapio._atomic import atomic_open
from fsapio._trajectory_table import trajectory_table
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario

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
