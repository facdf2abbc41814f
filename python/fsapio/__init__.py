"""fsapio — safety-assessment-driven collision avoidance for drone formations (FSA-PIO).

The method (``SPEC.md``): eight per-drone collision-risk indicators
(:func:`indicators`) are folded by PCA into one safety score in [0, 1]
(:func:`pca_score`, :class:`SafetyModel`), which puts each drone in a safe, alert or
high-risk zone (:func:`zones`).

Units throughout: metres, seconds, m/s.
"""

from fsapio._fsapio import InternalError, __version__
from fsapio.indicators import INDICATOR_NAMES, Indicators, indicators
from fsapio.safety import SafetyModel, pca_score, zones

__all__ = [
    "INDICATOR_NAMES",
    "Indicators",
    "InternalError",
    "SafetyModel",
    "__version__",
    "indicators",
    "pca_score",
    "zones",
]
