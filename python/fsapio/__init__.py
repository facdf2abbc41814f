"""fsapio — safety-assessment-driven collision avoidance for drone formations (FSA-PIO).

The method (``docs/method.md``): eight per-drone collision-risk indicators
([`indicators`][fsapio.indicators]) are folded by PCA into one safety score in [0, 1]
([`pca_score`][fsapio.pca_score], [`SafetyModel`][fsapio.SafetyModel]), which puts each drone in a
safe, alert or high-risk zone ([`zones`][fsapio.zones]). High-risk drones refine their direction
with pigeon-inspired optimisation ([`pio_minimize`][fsapio.pio_minimize];
[`pso_minimize`][fsapio.pso_minimize] is the baseline), which works on any function of a vector;
[`optimise_direction`][fsapio.optimise_direction] runs the controllers' PIO refinement of one
drone's direction on a snapshot, with the look-ahead cost [`lookahead_cost`][fsapio.lookahead_cost].
[`sweep`][fsapio.sweep] runs parameter sweeps and Monte-Carlo studies, locally or on a Dask cluster.

Units throughout: metres, seconds, m/s. Coordinates and velocity components must be
finite and within ±[`COORDINATE_LIMIT`][fsapio.COORDINATE_LIMIT] (1e9), and so must every gain and
range (``k_r``, ``d0``, ``perception_radius``, every scenario parameter), so that no metric
overflows.
"""

from fsapio import _numpy_api, scenario_file  # noqa: F401  (_numpy_api: see its docs)
from fsapio._fsapio import (
    COORDINATE_LIMIT,
    ConfigError,
    EigenError,
    FsapioError,
    InternalError,
    InvalidArgumentError,
    NonFiniteError,
    OutOfRangeError,
    SafetyModelJsonError,
    ShapeError,
    TooLargeError,
    __version__,
)
from fsapio._limits import SIZE_LIMITS
from fsapio.assessment import (
    CALIBRATION_NAMES,
    DANGER_HORIZON,
    FrameAssessment,
    assess_frame,
    calibrate_on,
    danger_labels,
)
from fsapio.comparison import TABLE3_METRICS, Comparison, compare
from fsapio.indicators import INDICATOR_NAMES, OBSTACLE_INDICATOR_NAMES, Indicators, indicators
from fsapio.lookahead import Refinement, lookahead_cost, optimise_direction
from fsapio.obstacles import Cylinder
from fsapio.optimizers import PIO_VARIANTS, OptimizeResult, pio_minimize, pso_minimize
from fsapio.runs import (
    CONTROLLER_NAMES,
    DEFAULT_MAX_RECORDING_BYTES,
    RECORDED_ARRAYS,
    SimResult,
    calibrate,
    default_frame,
    evaluate,
    general_frame,
    general_frame_mismatch,
    load,
    recording_bytes,
    simulate,
)
from fsapio.safety import SafetyModel, pca_score, zones
from fsapio.scenario import (
    CHOICE_NAMES,
    CHOICE_VALUES,
    PARAMETER_NAMES,
    PARAMETERS,
    SCENARIO_NAMES,
    Formation,
    Parameter,
    Scenario,
)
from fsapio.simulation import Simulation, unreachable_goals
from fsapio.sweeps.runner import SweepResult, sweep
from fsapio.sweeps.spec import SweepSpec, load_sweep
from fsapio.sweeps.store import SweepError

__all__ = [
    "CALIBRATION_NAMES",
    "CHOICE_NAMES",
    "CHOICE_VALUES",
    "CONTROLLER_NAMES",
    "COORDINATE_LIMIT",
    "DANGER_HORIZON",
    "DEFAULT_MAX_RECORDING_BYTES",
    "INDICATOR_NAMES",
    "OBSTACLE_INDICATOR_NAMES",
    "PARAMETERS",
    "PARAMETER_NAMES",
    "PIO_VARIANTS",
    "RECORDED_ARRAYS",
    "SCENARIO_NAMES",
    "SIZE_LIMITS",
    "TABLE3_METRICS",
    "Comparison",
    "ConfigError",
    "Cylinder",
    "EigenError",
    "Formation",
    "FrameAssessment",
    "FsapioError",
    "Indicators",
    "InternalError",
    "InvalidArgumentError",
    "NonFiniteError",
    "OptimizeResult",
    "OutOfRangeError",
    "Parameter",
    "Refinement",
    "SafetyModel",
    "SafetyModelJsonError",
    "Scenario",
    "ShapeError",
    "SimResult",
    "Simulation",
    "SweepError",
    "SweepResult",
    "SweepSpec",
    "TooLargeError",
    "__version__",
    "assess_frame",
    "calibrate",
    "calibrate_on",
    "compare",
    "danger_labels",
    "default_frame",
    "evaluate",
    "general_frame",
    "general_frame_mismatch",
    "indicators",
    "load",
    "load_sweep",
    "lookahead_cost",
    "optimise_direction",
    "pca_score",
    "pio_minimize",
    "pso_minimize",
    "recording_bytes",
    "scenario_file",
    "simulate",
    "sweep",
    "unreachable_goals",
    "zones",
]
