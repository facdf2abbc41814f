"""The comparison chart: [`plot_comparison`][fsapio.figures.plot_comparison] (re-exported by
``fsapio.figures.plots``)."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from fsapio._comparison_text import metric_unit
from fsapio._fsapio import InvalidArgumentError
from fsapio.comparison import TABLE3_METRICS, Comparison
from fsapio.figures._common import drone_colors

#: The kinds of [`plot_comparison`][fsapio.figures.plot_comparison].
COMPARISON_KINDS: tuple[str, ...] = ("auto", "means", "differences")


def _comparison_metrics(comparison: Comparison, metrics: Sequence[str] | None) -> list[str]:
    available = set.intersection(*(set(s) for s in comparison.summary.values()))
    if metrics is None:
        return [m for m, _ in TABLE3_METRICS if m in available]
    if isinstance(metrics, str) or not all(isinstance(m, str) for m in metrics):
        raise TypeError("metrics must be a sequence of metric names (str) or None")
    unknown = [m for m in metrics if m not in available]
    if unknown:
        raise InvalidArgumentError(
            f"unknown metrics {unknown}; the comparison has {', '.join(sorted(available))}"
        )
    if not metrics:
        raise InvalidArgumentError("metrics must name at least one metric")
    return list(metrics)


def _jitter(count: int, spread: float = 0.12) -> np.ndarray:
    """Fixed horizontal offsets of ``count`` run dots (reproducible figures)."""
    if count <= 1:
        return np.zeros(count)
    return np.linspace(-spread, spread, count)


def _panel(
    ax: Axes,
    labels: Sequence[str],
    centres: Sequence[float],
    bounds: Sequence[tuple[float, float]],
    notes: Sequence[str],
    runs: Sequence[np.ndarray],
    colors: Sequence[Any],
    non_negative: bool = False,
) -> None:
    """One metric: per column its runs (faint dots), its estimate (a dot) and interval
    (a bar; a hollow dot and the reason where there is none). The axis spans the data
    with a margin, not from zero: the panel shows differences, not magnitudes (one
    value throughout gets a band around it, hardly below it when ``non_negative``)."""
    x = np.arange(len(labels))
    for k, (centre, (low, high), note, values) in enumerate(
        zip(centres, bounds, notes, runs, strict=True)
    ):
        ax.scatter(x[k] + _jitter(len(values)), values, s=9, color=colors[k], alpha=0.35,
                   linewidths=0, zorder=2)  # fmt: skip
        if math.isnan(low) or math.isnan(high):
            ax.scatter([x[k]], [centre], s=36, facecolors="white", edgecolors=colors[k],
                       linewidths=1.2, zorder=3)  # fmt: skip
            ax.annotate(note or "n/a", (x[k], centre), xytext=(0, 7), textcoords="offset points",
                        ha="center", fontsize="x-small", color="0.3")  # fmt: skip
        else:
            error = [[centre - low], [high - centre]]
            ax.errorbar([x[k]], [centre], yerr=error, fmt="o", color=colors[k], markersize=5,
                        capsize=4, linewidth=1.2, zorder=3)  # fmt: skip
    shown = np.concatenate(
        [np.asarray(centres, float), *[np.asarray(b, float) for b in bounds], *runs]
    )
    shown = shown[np.isfinite(shown)]
    if len(shown) and np.ptp(shown) == 0.0:
        # every run of every column the same value: a unit band around it, so that the
        # one value reads as exact rather than as an invisible spread
        value = float(shown[0])
        half = max(abs(value) * 0.1, 1.0 if float(value).is_integer() else 1e-9)
        ax.set_ylim(value - (0.1 * half if non_negative else half), value + half)
    else:
        ax.margins(y=0.15)
    ax.set_xticks(x, labels, rotation=30 if len(labels) > 4 else 0, fontsize="small")
    ax.set_xlim(-0.6, len(labels) - 0.4)
    ax.tick_params(axis="y", labelsize="small")
    ax.grid(True, axis="y", alpha=0.3)


def plot_comparison(
    comparison: Comparison,
    metrics: Sequence[str] | None = None,
    figure: Figure | None = None,
    *,
    kind: str = "auto",
) -> Figure:
    """One small panel per metric of a comparison.

    Each panel's axis spans its data, not from zero (a bar from zero would hide differences
    a few percent wide); a sample without an interval is a hollow dot labelled with the
    reason (``no spread``, ``n < 6``). The numbers are in
    [`Comparison.to_text`][fsapio.Comparison.to_text].

    Parameters
    ----------
    comparison
        From [`fsapio.compare`][fsapio.compare].
    metrics
        The metrics drawn (default: the Table 3 columns,
        [`TABLE3_METRICS`][fsapio.TABLE3_METRICS]).
    figure
        Draws on it when given, else on a new pyplot figure.
    kind
        ``"means"``: per controller, the mean over the runs with its confidence interval (an
        error bar) over the runs themselves (faint dots). ``"differences"`` (needs a
        baseline): per controller, the mean paired difference to the baseline with its
        interval over the per-seed differences, a dashed line at 0. ``"auto"`` (default):
        differences with a baseline, means without.

    Returns
    -------
    matplotlib.figure.Figure
        The figure drawn on.
    """
    if not isinstance(comparison, Comparison):
        raise TypeError(f"comparison must be a fsapio.Comparison; got {type(comparison).__name__}")
    if kind not in COMPARISON_KINDS:
        raise InvalidArgumentError(
            f"kind must be one of {', '.join(COMPARISON_KINDS)}; got {kind!r}"
        )
    if kind == "auto":
        kind = "differences" if comparison.paired else "means"
    if kind == "differences" and not comparison.paired:
        raise InvalidArgumentError(
            'kind="differences" needs a comparison with a baseline (baseline=...)'
        )
    names = _comparison_metrics(comparison, metrics)
    labels = dict(TABLE3_METRICS)
    columns = min(4, len(names))
    rows = math.ceil(len(names) / columns)
    if figure is None:
        import matplotlib.pyplot as plt

        figure = plt.figure(figsize=(3.1 * columns, 2.4 * rows + 1.1), layout="constrained")
    elif not isinstance(figure, Figure):
        raise TypeError(f"figure must be a matplotlib Figure or None; got {type(figure).__name__}")
    controllers = comparison.controllers
    colors = drone_colors(max(len(controllers), 1))
    color_of = dict(zip(controllers, colors, strict=False))
    shown = (
        [c for c in controllers if c != comparison.baseline]
        if kind == "differences"
        else list(controllers)
    )
    for k, name in enumerate(names):
        ax = figure.add_subplot(rows, columns, k + 1)
        values = {c: np.array([r[name] for r in comparison.per_run[c]], float) for c in controllers}
        if kind == "differences":
            assert comparison.baseline is not None
            tests = [comparison.paired[c][name] for c in shown]
            base = values[comparison.baseline]
            _panel(ax, shown, [t.difference for t in tests], [(t.low, t.high) for t in tests],
                   [t.note for t in tests], [values[c] - base for c in shown],
                   [color_of[c] for c in shown])  # fmt: skip
            ax.axhline(0.0, color="0.4", linewidth=0.8, linestyle="--", zorder=1)
        else:
            found = [comparison.intervals[c][name] for c in shown]
            counted = metric_unit(name) in ("count", "share", "drones")
            _panel(ax, shown, [f.mean for f in found], [(f.low, f.high) for f in found],
                   [f.note for f in found], [values[c] for c in shown],
                   [color_of[c] for c in shown], non_negative=counted)  # fmt: skip
        unit = metric_unit(name)
        title = labels.get(name, name)
        if unit and f"({unit}" not in title:
            title += f" ({unit})"
        ax.set_title(title, fontsize="medium")
    what = (
        f"mean difference to {comparison.baseline} (dots: the seeds' differences)"
        if kind == "differences"
        else "mean (dots: the runs)"
    )
    heading = (
        f"{comparison.scenario}: {what} with its {comparison.interval_label}, "
        f"{comparison.runs} runs (seed {comparison.seed}+)\n{comparison.frame_label}"
    )
    width = max(60, int(28 * columns))
    figure.suptitle(
        "\n".join(textwrap.fill(line, width) for line in heading.splitlines()), fontsize="medium"
    )
    return figure
