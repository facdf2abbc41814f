"""The tables of a [`Comparison`][fsapio.Comparison]: its plain-data form
([`Comparison.to_dict`][fsapio.Comparison.to_dict]), its CSV and its Arrow table; and the
names of its statistics."""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from fsapio._comparison_text import metric_unit
from fsapio.statistics import BOOTSTRAP_SEED, N_RESAMPLES, min_bootstrap_runs, nan_to_none

if TYPE_CHECKING:
    from fsapio.comparison import Comparison

PAIRED_TEST = "two-sided Wilcoxon signed-rank (zero differences dropped)"
"""The paired test of [`Comparison`][fsapio.Comparison]
([`fsapio.statistics.wilcoxon_p`][fsapio.statistics.wilcoxon_p])."""

MULTIPLICITY = "Holm across the metrics of each controller"
"""The family of [`fsapio.statistics.holm`][fsapio.statistics.holm] in a
[`Comparison`][fsapio.Comparison]: for each controller, its tests against the baseline over the
metrics both report."""

INTERVAL_NAMES = {"bca": "BCa bootstrap", "percentile": "percentile bootstrap", "t": "Student t"}


def comparison_dict(comparison: Comparison) -> dict[str, Any]:
    """[`Comparison.to_dict`][fsapio.Comparison.to_dict]."""
    metrics = sorted({m for stats in comparison.intervals.values() for m in stats})
    return {
        "scenario": comparison.scenario,
        "runs": comparison.runs,
        "seed": comparison.seed,
        "frame": comparison.frame,
        "interval": comparison.interval,
        "interval_name": INTERVAL_NAMES[comparison.interval],
        "confidence": comparison.confidence,
        "bootstrap": {
            "resamples": N_RESAMPLES,
            "seed": BOOTSTRAP_SEED,
            "min_runs": min_bootstrap_runs(comparison.confidence),
        },
        "units": {m: metric_unit(m) for m in metrics},
        "controllers": {
            c: {
                m: {
                    "mean": nan_to_none(i.mean),
                    "low": nan_to_none(i.low),
                    "high": nan_to_none(i.high),
                    "n": i.n,
                    "note": i.note or None,
                }
                for m, i in stats.items()
            }
            for c, stats in comparison.intervals.items()
        },
        "baseline": comparison.baseline,
        "paired_test": PAIRED_TEST if comparison.baseline is not None else None,
        "multiplicity": MULTIPLICITY if comparison.baseline is not None else None,
        "paired": {
            c: {
                m: {
                    "difference": nan_to_none(t.difference),
                    "low": nan_to_none(t.low),
                    "high": nan_to_none(t.high),
                    "note": t.note or None,
                    "p_value": nan_to_none(t.p_value),
                    "p_floor": nan_to_none(t.p_floor),
                    "at_floor": t.at_floor,
                    "p_holm": nan_to_none(t.p_holm),
                    "n": t.n,
                    "n_nonzero": t.n_nonzero,
                }
                for m, t in tests.items()
            }
            for c, tests in comparison.paired.items()
        },
        "per_run": {
            c: [{m: nan_to_none(float(v)) for m, v in run.items()} for run in runs]
            for c, runs in comparison.per_run.items()
        },
    }


def write_comparison_csv(comparison: Comparison, path: str | os.PathLike[str]) -> Path:
    """[`Comparison.to_csv`][fsapio.Comparison.to_csv]."""
    path = Path(path)
    temporary = path.with_name(path.name + ".part")
    with open(temporary, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            ["controller", "metric", "unit", "mean", "low", "high", "interval", "runs",
             "baseline", "difference", "difference_low", "difference_high", "p_value",
             "p_floor", "p_holm"]
        )  # fmt: skip
        for controller, stats in comparison.intervals.items():
            for metric, found in stats.items():
                test = comparison.paired.get(controller, {}).get(metric)
                pair = (
                    [test.difference, test.low, test.high, test.p_value, test.p_floor,
                     test.p_holm]
                    if test is not None
                    else [math.nan] * 6
                )  # fmt: skip
                writer.writerow(
                    [controller, metric, metric_unit(metric), repr(found.mean),
                     repr(found.low), repr(found.high), comparison.interval, comparison.runs,
                     comparison.baseline or "", *map(repr, pair)]
                )  # fmt: skip
    os.replace(temporary, path)
    return path


def comparison_arrow(comparison: Comparison) -> Any:
    """[`Comparison.to_arrow`][fsapio.Comparison.to_arrow]."""
    import pyarrow as pa

    metrics = sorted({m for runs in comparison.per_run.values() for run in runs for m in run})
    rows = [(c, k, run) for c, runs in comparison.per_run.items() for k, run in enumerate(runs)]
    columns: dict[str, Any] = {
        "controller": pa.array([c for c, _, _ in rows], type=pa.string()),
        "run": pa.array([k for _, k, _ in rows], type=pa.int64()),
        "seed": pa.array([comparison.seed + k for _, k, _ in rows], type=pa.uint64()),
    }
    for m in metrics:
        columns[m] = pa.array([run.get(m) for _, _, run in rows], type=pa.float64())
    return pa.table(columns)
