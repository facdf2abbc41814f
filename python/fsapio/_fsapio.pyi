"""Type stubs of the native module ``fsapio._fsapio``. Users call the wrappers in
``fsapio``, which convert, validate and document."""

from collections.abc import Callable
from typing import Any, Literal, final

import numpy as np
from numpy.typing import NDArray

# Every name the module exports (pyo3 fills ``__all__`` as each item is added; stubtest
# checks this list against it).
__all__ = [
    "CALIBRATION_NAMES",
    "CLOSEST_APPROACH_NAMES",
    "CONTROLLER_NAMES",
    "COORDINATE_LIMIT",
    "DANGER_HORIZON",
    "DEFAULT_MAX_RECORDING_BYTES",
    "GENERAL_FRAMES_JSON",
    "INDICATOR_NAMES",
    "MAX_SEED",
    "METRIC_NAMES",
    "OBSERVATION_FIELDS",
    "OBSTACLE_INDICATOR_NAMES",
    "PARAMETERS",
    "PERCEPTION_METRIC_NAMES",
    "PIO_DEFAULTS",
    "PIO_VARIANTS",
    "PSO_DEFAULTS",
    "RECORDED_ARRAYS",
    "SIZE_LIMITS",
    "CancelScope",
    "ConfigError",
    "EigenError",
    "EnvInUseError",
    "FsapioError",
    "InternalError",
    "InvalidArgumentError",
    "NonFiniteError",
    "OutOfRangeError",
    "SafetyModel",
    "SafetyModelJsonError",
    "Scenario",
    "ShapeError",
    "Simulation",
    "TooLargeError",
    "Worlds",
    "__version__",
    "assess_frame",
    "calibrate",
    "calibrate_on",
    "close_pairs",
    "contact_entries",
    "cylinder_clearance",
    "danger_labels",
    "default_frame",
    "evaluate",
    "first_overlap",
    "general_frame",
    "general_frame_mismatch",
    "indicator_row_names",
    "indicators",
    "lookahead_cost",
    "min_clearance_per_step",
    "min_separation_per_step",
    "optimise_direction",
    "pca_score",
    "pio_minimize",
    "pso_minimize",
    "recording_bytes",
    "run_batch_metrics",
    "scenario_from_toml",
    "scenario_to_toml",
    "simulate",
    "zones",
]

__version__: str
"""The package version (``fsapio-py``'s Cargo version)."""
COORDINATE_LIMIT: float
"""The bound on every coordinate (m), velocity component (m/s), gain and range that
fsapio accepts: 1e9, so that no metric overflows."""
MAX_SEED: int
"""The largest seed, 2**64 - 1 (seeds are u64 in the core)."""
SIZE_LIMITS: dict[str, int]
"""The largest count accepted per name (drones, obstacles, optimiser iterations,
population): a larger one is a TooLargeError naming it."""
PARAMETERS: tuple[
    tuple[str, str, float | int | bool | str, str, str, str, list[str], str | None, bool], ...
]
"""Every scenario parameter as the core declares it: (name, kind, default, unit, doc,
range, values, none, in_file); wrapped by ``fsapio.PARAMETERS``."""
PIO_VARIANTS: list[str]
"""The PIO variants by name ("improved", "canonical")."""
PIO_DEFAULTS: dict[str, float | int | str]
"""The core's defaults of PIO's parameters (``PioParams::default()``)."""
PSO_DEFAULTS: dict[str, float | int]
"""The core's defaults of PSO's parameters (``PsoParams::default()``)."""
INDICATOR_NAMES: list[str]

class FsapioError(Exception):
    """The base class of every error fsapio raises: the argument and input-file errors
    (each also a ValueError), InternalError and EnvInUseError."""

class InternalError(FsapioError):
    """A broken invariant inside the Rust core (a bug, never bad input: bad input is a
    ValueError or [`fsapio.ConfigError`][fsapio.ConfigError] naming the argument)."""

class ShapeError(FsapioError, ValueError):
    """An array with the wrong shape; the message names the argument, its shape and the
    expected one."""

class NonFiniteError(FsapioError, ValueError):
    """A NaN or infinity where a finite number is required; the message names the
    argument, row and column."""

class TooLargeError(FsapioError, ValueError):
    """A coordinate (m) or velocity component (m/s) beyond fsapio.COORDINATE_LIMIT, or a
    count (drones, obstacles, optimiser iterations or population) beyond its limit in
    fsapio.SIZE_LIMITS."""

class OutOfRangeError(FsapioError, ValueError):
    """A scalar parameter outside its allowed range; the message names the parameter and
    the range."""

class InvalidArgumentError(FsapioError, ValueError):
    """An argument that is invalid for another reason (unknown name, inconsistent
    lengths, …)."""

class EigenError(FsapioError, ValueError):
    """The eigendecomposition of the indicator covariance failed."""

class SafetyModelJsonError(FsapioError, ValueError):
    """A safety model's JSON that does not parse or is inconsistent."""

class EnvInUseError(FsapioError, RuntimeError):
    """A call on a fsapio environment (or its native Worlds) while another thread's call
    on it runs: an environment is not thread-safe."""

class ConfigError(FsapioError, ValueError):
    """A problem in an input file (scenario TOML, sweep TOML, flight log).

    ``str(err)`` is ``"FILE: KEY: PROBLEM"`` (KEY a dotted path such as
    ``drones.positions[2]``), or ``"FILE: PROBLEM"`` when key is None; the parts are the
    attributes ``file``, ``key`` and ``problem``.

    Parameters
    ----------
    file
        The file's name.
    key
        The dotted path of the key, or None.
    problem
        What is wrong.
    """

    file: str
    key: str | None
    problem: str
    def __init__(self, file: str, key: str | None, problem: str) -> None: ...

def indicator_row_names(columns: str, obstacles: bool) -> list[str]: ...
def indicators(
    positions: NDArray[np.float64],
    velocities: NDArray[np.float64],
    *,
    perception_radius: float,
    tau: float,
    k_r: float,
    d0: float,
    max_neighbors: int | None,
    obstacles: list[tuple[float, float, float, float]],
) -> tuple[dict[str, NDArray[np.float64]], float, float]: ...
def pca_score(matrix: NDArray[np.float64], variance_threshold: float) -> NDArray[np.float64]: ...
def zones(scores: NDArray[np.float64], theta1: float, theta2: float) -> NDArray[np.int8]: ...

_EntryColumns = tuple[
    NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.bool_], NDArray[np.float64]
]
_Cylinders = list[tuple[float, float, float, float]]

def contact_entries(
    positions: NDArray[np.float64],
    radii: NDArray[np.float64],
    cylinders: _Cylinders,
    *,
    conflict_distance: float,
    obstacle_conflict_distance: float,
) -> tuple[_EntryColumns, _EntryColumns]: ...
def close_pairs(
    positions: NDArray[np.float64], distance: float
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]: ...
def min_separation_per_step(positions: NDArray[np.float64]) -> NDArray[np.float64]: ...
def min_clearance_per_step(
    positions: NDArray[np.float64], cylinders: _Cylinders
) -> NDArray[np.float64]: ...
def cylinder_clearance(
    points: NDArray[np.float64], cylinders: _Cylinders
) -> NDArray[np.float64]: ...

_Cost = Callable[[NDArray[np.float64]], object]
_Bounds = tuple[NDArray[np.float64], NDArray[np.float64]]
_NativeResult = tuple[NDArray[np.float64], float, int, NDArray[np.float64], int]

def pio_minimize(
    fun: _Cost,
    x0: NDArray[np.float64],
    *,
    population: int,
    map_compass_iters: int,
    landmark_iters: int,
    map_compass_factor: float,
    variant: str,
    bounds: _Bounds | None,
    seed: int,
    init_spread: float,
    unit_sphere: bool,
    operators: str = ...,
    tolerance: float = ...,
) -> _NativeResult: ...
def pso_minimize(
    fun: _Cost,
    x0: NDArray[np.float64],
    *,
    population: int,
    iters: int,
    bounds: _Bounds | None,
    seed: int,
    init_spread: float,
    unit_sphere: bool,
) -> _NativeResult: ...
def lookahead_cost(
    positions: NDArray[np.float64],
    velocities: NDArray[np.float64],
    index: int,
    acceleration: NDArray[np.float64],
    safety_model: SafetyModel,
    *,
    perception_radius: float,
    tau: float,
    k_r: float,
    d0: float,
    horizon: float,
    v_max: float,
    a_max: float,
    obstacles: list[tuple[float, float, float, float]],
) -> float: ...
def optimise_direction(
    positions: NDArray[np.float64],
    velocities: NDArray[np.float64],
    index: int,
    acceleration: NDArray[np.float64],
    safety_model: SafetyModel,
    *,
    perception_radius: float,
    tau: float,
    k_r: float,
    d0: float,
    horizon: float,
    v_max: float,
    a_max: float,
    variant: str,
    seed: int,
    obstacles: list[tuple[float, float, float, float]],
) -> tuple[NDArray[np.float64], NDArray[np.float64], float, float, int]: ...

@final
class SafetyModel:
    @staticmethod
    def fit(
        matrix: NDArray[np.float64],
        variance_threshold: float,
        feature_names: list[str] | None = None,
    ) -> SafetyModel: ...
    def score(self, matrix: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def raw_score(self, matrix: NDArray[np.float64]) -> NDArray[np.float64]: ...
    @property
    def calibration(self) -> str: ...
    @property
    def feature_names(self) -> list[str]: ...
    @property
    def name(self) -> str: ...
    def with_name(self, name: str) -> SafetyModel: ...
    @property
    def score_map(self) -> NDArray[np.float64]: ...
    @property
    def danger_weights(self) -> NDArray[np.float64]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(json: str) -> SafetyModel: ...
    @property
    def n_features(self) -> int: ...
    @property
    def n_components(self) -> int: ...
    @property
    def variance_threshold(self) -> float: ...
    @property
    def means(self) -> NDArray[np.float64]: ...
    @property
    def stds(self) -> NDArray[np.float64]: ...
    @property
    def explained_variance_ratio(self) -> NDArray[np.float64]: ...
    @property
    def loadings(self) -> NDArray[np.float64]: ...
    @property
    def score_min(self) -> float: ...
    @property
    def score_max(self) -> float: ...

OBSTACLE_INDICATOR_NAMES: list[str]
CLOSEST_APPROACH_NAMES: list[str]
CONTROLLER_NAMES: list[str]

_Group = tuple[list[float], list[float], float, list[int], list[list[float]]]
_Cylinder = tuple[float, float, float, float]

@final
class Scenario:
    @staticmethod
    def paper(seed: int, perturbation: float) -> Scenario: ...
    @staticmethod
    def antipodal(n: int, radius: float, seed: int, noise: float) -> Scenario: ...
    @staticmethod
    def crossing(n: int, seed: int, perturbation: float) -> Scenario: ...
    @staticmethod
    def forest(n: int, n_obstacles: int, seed: int) -> Scenario: ...
    @staticmethod
    def corridor(n: int, gap: float, seed: int, perturbation: float) -> Scenario: ...
    @staticmethod
    def build(
        name: str,
        positions: NDArray[np.float64],
        velocities: NDArray[np.float64],
        groups: list[_Group],
        obstacles: list[_Cylinder],
        parameters: list[tuple[str, float | str]],
        radii: list[float | None] = ...,
        cooperative: list[bool] = ...,
    ) -> Scenario: ...
    def with_parameters(self, parameters: list[tuple[str, float | str]]) -> Scenario: ...
    def parameters(self) -> list[tuple[str, float]]: ...
    def choices(self) -> list[tuple[str, str]]: ...
    @property
    def groups(self) -> list[_Group]: ...
    @property
    def name(self) -> str: ...
    @property
    def indicator_names(self) -> list[str]: ...
    @property
    def n_drones(self) -> int: ...
    @property
    def positions(self) -> NDArray[np.float64]: ...
    @property
    def velocities(self) -> NDArray[np.float64]: ...
    @property
    def radii(self) -> NDArray[np.float64]: ...
    @property
    def own_radii(self) -> list[float | None]: ...
    @property
    def cooperative(self) -> NDArray[np.bool_]: ...
    @property
    def own_cooperative(self) -> list[bool]: ...
    @property
    def obstacles(self) -> list[_Cylinder]: ...
    @property
    def goals(self) -> NDArray[np.float64]: ...
    def targets_at(self, time: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Every drone's target position and velocity at time t (s): two (N, 3) arrays."""
    def unreachable_goals(self) -> list[tuple[int, int, float, float]]:
        """(i, j, distance, D_s) of the final targets closer than r_i + r_j + filter.margin."""

def scenario_from_toml(text: str, source: str) -> Scenario: ...
def scenario_to_toml(scenario: Scenario) -> str: ...

DEFAULT_MAX_RECORDING_BYTES: int
RECORDED_ARRAYS: list[str]
METRIC_NAMES: list[str]
"""Every metric a run can report (the keys of ``SimResult.metrics``), sorted; the
safety filter's shares are added to a filtered run's."""
PERCEPTION_METRIC_NAMES: list[str]
"""The metrics a run with imperfect information adds (docs/method.md §7), sorted."""

def simulate(
    scenario: Scenario,
    controller: str,
    seed: int,
    record_every: int,
    safety_model: SafetyModel | None = None,
    record: list[str] | None = None,
    max_recording_bytes: int | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> tuple[dict[str, NDArray[np.generic]], dict[str, float], SafetyModel]: ...
def evaluate(
    scenario: Scenario,
    safety_model: SafetyModel,
    times: NDArray[np.float64],
    positions: NDArray[np.float64],
    velocities: NDArray[np.float64],
) -> tuple[dict[str, NDArray[np.generic]], dict[str, float]]:
    """Scores recorded trajectories (T, N, 3) in a frame: arrays dict and metrics dict."""

def run_batch_metrics(
    jobs: list[tuple[Scenario, str, int]], safety_model: SafetyModel
) -> list[dict[str, float]]:
    """Runs (scenario, controller, seed) jobs in parallel in one frame; metrics per job."""

def recording_bytes(
    scenario: Scenario, record_every: int, record: list[str] | None = None
) -> int: ...
def first_overlap(
    positions: NDArray[np.float64], radii: NDArray[np.float64]
) -> tuple[int, int, float, float] | None:
    """The first pair (i, j, distance, r_i + r_j) of overlapping bodies, or None."""

@final
class Simulation:
    def __new__(
        cls,
        scenario: Scenario,
        controller: str,
        seed: int,
        safety_model: SafetyModel | None = None,
        progress: Callable[[int, int], object] | None = None,
    ) -> Simulation: ...
    def step(self, n: int) -> None: ...
    def set_accelerations(
        self, accelerations: NDArray[np.float64], filter: bool = False
    ) -> None: ...
    @property
    def filter_active(self) -> NDArray[np.bool_]: ...
    def metrics(self) -> dict[str, float]: ...
    @property
    def time(self) -> float: ...
    @property
    def step_index(self) -> int: ...
    @property
    def total_steps(self) -> int: ...
    @property
    def positions(self) -> NDArray[np.float64]: ...
    @property
    def velocities(self) -> NDArray[np.float64]: ...
    @property
    def accelerations(self) -> NDArray[np.float64]: ...
    @property
    def scores(self) -> NDArray[np.float64]: ...
    @property
    def zones(self) -> NDArray[np.int8]: ...
    @property
    def indicators(self) -> NDArray[np.float64]: ...
    @property
    def safety_model(self) -> SafetyModel: ...
    def get_state(self) -> str: ...
    def set_state(self, state: str) -> None: ...
    def copy(self) -> Simulation: ...
    def controller_command(self) -> NDArray[np.float64]: ...

OBSERVATION_FIELDS: list[str]

@final
class Worlds:
    def __new__(
        cls,
        scenarios: list[Scenario],
        seeds: list[int],
        controller: str,
        safety_model: SafetyModel,
        k: int,
        residual: bool,
        shield: bool,
    ) -> Worlds: ...
    def reset(self, worlds: list[tuple[int, Scenario, int]]) -> None: ...
    def step(
        self,
        actions: NDArray[np.float64],
        controlled: NDArray[np.bool_],
        resets: list[tuple[int, Scenario, int]],
    ) -> None: ...
    def undo_step(self) -> None: ...
    def observations(self) -> NDArray[np.float32]: ...
    def positions(self) -> NDArray[np.float64]: ...
    def signals(self) -> dict[str, NDArray[Any]]: ...
    @property
    def fields(self) -> list[tuple[str, int, int]]: ...
    @property
    def num_worlds(self) -> int: ...
    @property
    def n_drones(self) -> int: ...
    def world_state(self, index: int) -> str: ...

CALIBRATION_NAMES: list[str]
DANGER_HORIZON: float

def danger_labels(
    scenario: Scenario,
    times: NDArray[np.float64],
    positions: NDArray[np.float64],
    event: str = ...,
    horizon: float = ...,
) -> NDArray[np.bool_]: ...
def assess_frame(
    scenarios: list[Scenario], safety_model: SafetyModel
) -> dict[str, float | int | bool]: ...
def calibrate(
    scenario: Scenario, progress: Callable[[int, int], object] | None = None
) -> SafetyModel: ...
def calibrate_on(scenarios: list[Scenario], calibration: str) -> SafetyModel: ...
def default_frame(
    scenario: Scenario, progress: Callable[[int, int], object] | None = None
) -> SafetyModel: ...
def general_frame(scenario: Scenario) -> SafetyModel | None: ...
def general_frame_mismatch(scenario: Scenario) -> tuple[str, str, str] | None: ...

GENERAL_FRAMES_JSON: str

@final
class CancelScope:
    """Ctrl-C for threads that cannot see signals: every interruptible native call a
    thread makes inside ``with scope:`` raises KeyboardInterrupt at its next step once
    ``scope.cancel()`` is called, and so does every such call started afterwards."""

    def __init__(self) -> None: ...
    def cancel(self) -> None: ...
    @property
    def cancelled(self) -> bool: ...
    def __enter__(self) -> CancelScope: ...
    def __exit__(self, *exc: object) -> Literal[False]: ...
