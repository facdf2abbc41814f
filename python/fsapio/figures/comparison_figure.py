"""The comparison chart: :func:`plot_comparison` (re-exported by :mod:`fsapio.figures.plots`)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from fsapio.comparison import TABLE3_METRICS, Comparison
from fsapio.figures._common import (
    drone_colors,
)


# ---------------------------------------------------------------- comparison
def _comparison_metrics(comparison: Comparison, metrics: Sequence[str] | None) -> list[str]:
    available = set.intersection(*(set(s) for s in comparison.summary.values()))
    if metrics is None:
        return [m for m, _ in TABLE3_METRICS if m in available]
    if isinstance(metrics, str) or not all(isinstance(m, str) for m in metrics):
        raise TypeError("metrics must be a sequence of metric names (str) or None")
    unknown = [m for m in metrics if m not in available]
    if unknown:
        raise ValueError(
            f"unknown metrics {unknown}; the comparison has {', '.join(sorted(available))}"
        )
    if not metrics:
        raise ValueError("metrics must name at least one metric")
    return list(metrics)


def plot_comparison(
    comparison: Comparison, metrics: Sequence[str] | None = None, figure: Figure | None = None
) -> Figure:
    """One small panel per metric (default: the Table 3 columns, :data:`TABLE3_METRICS`),
    each with one bar per controller: the mean over the runs with its confidence
    interval as an error bar (the numbers are in :meth:`Comparison.to_markdown`).
    Panels have their own scales (the metrics differ by orders of magnitude). Draws
    on ``figure`` when given, else a new pyplot figure."""
    if not isinstance(comparison, Comparison):
        raise TypeError(f"comparison must be a fsapio.Comparison; got {type(comparison).__name__}")
    names = _comparison_metrics(comparison, metrics)
    labels = dict(TABLE3_METRICS)
    columns = min(4, len(names))
    rows = math.ceil(len(names) / columns)
    if figure is None:
        import matplotlib.pyplot as plt

        figure = plt.figure(figsize=(3.1 * columns, 2.4 * rows + 0.9), layout="constrained")
    elif not isinstance(figure, Figure):
        raise TypeError(f"figure must be a matplotlib Figure or None; got {type(figure).__name__}")
    controllers = comparison.controllers
    colors = drone_colors(max(len(controllers), 1))
    x = np.arange(len(controllers))
    for k, name in enumerate(names):
        ax = figure.add_subplot(rows, columns, k + 1)
        means = [comparison.mean(c, name) for c in controllers]
        bounds = [comparison.interval_of(c, name) for c in controllers]
        # The interval (a bootstrap one is asymmetric) as error bars; none where the
        # sample has no interval (fewer than 2 runs, or no spread).
        errors = np.array(
            [
                [max(m - low, 0.0), max(high - m, 0.0)]
                for m, (low, high) in zip(means, bounds, strict=True)
            ]
        ).T
        errors = np.nan_to_num(errors)
        ax.bar(
            x,
            means,
            yerr=errors,
            color=colors[: len(controllers)],
            capsize=4,
            edgecolor="black",
            linewidth=0.5,
            error_kw={"linewidth": 1},
        )
        if not any(means) and not errors.any():
            ax.set_ylim(0.0, 1.0)
            ax.text(0.5, 0.5, "0 for every controller", transform=ax.transAxes,
                    ha="center", va="center", color="0.35")  # fmt: skip
        elif all(m >= 0 for m in means):  # a CI reaching below 0 is cut at 0
            ax.set_ylim(bottom=0.0)
        ax.set_title(labels.get(name, name), fontsize="medium")
        ax.set_xticks(x, controllers, rotation=30 if len(controllers) > 4 else 0, fontsize="small")
        ax.tick_params(axis="y", labelsize="small")
        ax.grid(True, axis="y", alpha=0.3)
        ax.margins(x=0.15)
    figure.suptitle(
        f"{comparison.scenario}: mean and {comparison.interval_label} over {comparison.runs} runs "
        f"(seed {comparison.seed})"
    )
    return figure
