"""fsapio — safety-assessment-driven collision avoidance for drone formations (FSA-PIO).

The method (``SPEC.md``): eight per-drone collision-risk indicators
(:func:`indicators`) are folded by PCA into one safety score in [0, 1]
(:func:`pca_score`, :class:`SafetyModel`), which puts each drone in a safe, alert or
high-risk zone (:func:`zones`). High-risk drones refine their direction with
pigeon-inspired optimisation (:func:`pio_minimize`; :func:`pso_minimize` is the
baseline), which works on any function of a vector; :func:`optimise_direction` runs
the controllers' PIO refinement of one drone's direction on a snapshot, with the
look-ahead cost :func:`lookahead_cost`.

Units throughout: metres, seconds, m/s.
"""

from fsapio._config_error import ConfigError
from fsapio._fsapio import InternalError, __version__
from fsapio.comparison import TABLE3_METRICS, Comparison, compare
from fsapio.indicators import INDICATOR_NAMES, OBSTACLE_INDICATOR_NAMES, Indicators, indicators
from fsapio.lookahead import Refinement, lookahead_cost, optimise_direction
from fsapio.obstacles import Cylinder
from fsapio.optimizers import PIO_VARIANTS, OptimizeResult, pio_minimize, pso_minimize
from fsapio.safety import SafetyModel, pca_score, zones
from fsapio.scenario import PARAMETER_NAMES, SCENARIO_NAMES, Formation, Scenario
from fsapio.simulation import (
    CONTROLLER_NAMES,
    DEFAULT_MAX_RECORDING_BYTES,
    RECORDED_ARRAYS,
    SimResult,
    evaluate,
    load,
    recording_bytes,
    simulate,
)
from fsapio.stepping import Simulation

__all__ = [
    "CONTROLLER_NAMES",
    "DEFAULT_MAX_RECORDING_BYTES",
    "INDICATOR_NAMES",
    "OBSTACLE_INDICATOR_NAMES",
    "PARAMETER_NAMES",
    "PIO_VARIANTS",
    "RECORDED_ARRAYS",
    "SCENARIO_NAMES",
    "TABLE3_METRICS",
    "Comparison",
    "ConfigError",
    "Cylinder",
    "Formation",
    "Indicators",
    "InternalError",
    "OptimizeResult",
    "Refinement",
    "SafetyModel",
    "Scenario",
    "SimResult",
    "Simulation",
    "__version__",
    "compare",
    "evaluate",
    "indicators",
    "load",
    "lookahead_cost",
    "optimise_direction",
    "pca_score",
    "pio_minimize",
    "pso_minimize",
    "recording_bytes",
    "simulate",
    "zones",
]
