"""Figures of a run and of a comparison (matplotlib); ``docs/figures.md`` shows each.

Axes-level functions take ``ax=None`` (a new pyplot figure) and return what they drew
on, for notebooks: :func:`plot_top_view`, :func:`plot_3d`, :func:`plot_scores`,
:func:`plot_zone_timeline`, :func:`plot_separation`; :func:`plot_comparison` returns a
Figure. File-level functions build figures without pyplot (no global state, nothing
left open), write each file atomically and return the paths: :func:`save_run_figures`,
:func:`save_score_figures`, :func:`save_comparison_figure`; :func:`animate` (from
:mod:`fsapio.animation`) writes a GIF or MP4.

Large swarms: at most :data:`MAX_DRAWN_DRONES` trajectories (evenly chosen indices) and
:data:`MAX_DRAWN_STEPS` points per curve are drawn; separations and conflict points are
computed from every recorded step of every drone (:mod:`fsapio.proximity`). Units:
metres, seconds.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Patch
from matplotlib.ticker import MaxNLocator

from fsapio._atomic import atomic_path
from fsapio._figure_common import (
    FIGURE_DPI,
    FORMATS,
    MAX_DRAWN_DRONES,
    MAX_DRAWN_STEPS,
    ZONE_COLORS,
    ZONE_LABELS,
    check_result,
    drawn_drones,
    drawn_steps,
    drone_colors,
    title,
)
from fsapio.animation import animate
from fsapio.comparison import TABLE3_METRICS, Comparison
from fsapio.proximity import (
    find_collisions,
    find_conflicts,
    min_clearance_per_step,
    min_separation_per_step,
)
from fsapio.simulation import SimResult

__all__ = [
    "FIGURE_DPI",
    "FORMATS",
    "MAX_DRAWN_DRONES",
    "MAX_DRAWN_STEPS",
    "ZONE_COLORS",
    "ZONE_LABELS",
    "animate",
    "plot_3d",
    "plot_comparison",
    "plot_scores",
    "plot_separation",
    "plot_top_view",
    "plot_zone_timeline",
    "save_comparison_figure",
    "save_run_figures",
    "save_score_figures",
]

_FIGSIZE = (9.0, 4.5)  # inches: every run figure but the top view
_COLLISION, _CONFLICT = "#d62728", "#ff7f0e"


# ---------------------------------------------------------------- argument checks
def _check_fmt(fmt: object) -> str:
    if not isinstance(fmt, str):
        raise TypeError(f"fmt must be a str; got {type(fmt).__name__}")
    if fmt not in FORMATS:
        raise ValueError(f"fmt must be one of {', '.join(map(repr, FORMATS))}; got {fmt!r}")
    return fmt


def _check_dir(out_dir: object) -> Path:
    if not isinstance(out_dir, (str, os.PathLike)):
        raise TypeError(f"out_dir must be a str or os.PathLike; got {type(out_dir).__name__}")
    return Path(out_dir)


def _axes(ax: Axes | None, projection: str | None = None) -> Axes:
    if ax is None:
        import matplotlib.pyplot as plt  # only when the user asks for a new figure

        return plt.figure(figsize=_FIGSIZE, layout="constrained").add_subplot(projection=projection)
    if not isinstance(ax, Axes):
        raise TypeError(f"ax must be a matplotlib Axes or None; got {type(ax).__name__}")
    if projection == "3d" and getattr(ax, "name", "") != "3d":
        raise TypeError("ax must be a 3-D Axes (projection='3d')")
    return ax


# ---------------------------------------------------------------- shared pieces
def _subset_note(n: int) -> str:
    shown = len(drawn_drones(n))
    return "" if shown == n else f" ({shown} of {n} drones drawn)"


def _threshold(result: SimResult, name: str) -> float:
    return float(result.scenario.parameters()[name])


# ---------------------------------------------------------------- spatial views
def plot_top_view(result: SimResult, ax: Axes | None = None) -> Axes:
    """Trajectories seen from above (x, y in m, equal aspect): one line per drone,
    cylinders drawn to scale as grey discs, starts (○) and goals (★) marked, and the
    points where a pair entered conflict (orange ×) or collision (red ✖) — the
    pair's midpoint, or the drone for a cylinder (:func:`fsapio.proximity.find_conflicts`)."""
    result = check_result(result)
    ax = _axes(ax)
    positions = result.positions
    drones, steps = drawn_drones(positions.shape[1]), drawn_steps(len(positions))
    for k, cyl in enumerate(result.scenario.obstacles):
        ax.add_patch(
            Circle(
                (cyl.center_x, cyl.center_y),
                cyl.radius,
                facecolor="0.6",
                edgecolor="0.25",
                zorder=1,
                label="cylinder (to scale)" if k == 0 else None,
            )
        )
    segments = np.swapaxes(positions[np.ix_(steps, drones)][..., :2], 0, 1)
    lines = LineCollection(
        segments,
        colors=drone_colors(len(drones)),
        linewidths=1.2,
        zorder=2,
        label="trajectories (a colour per drone)",
    )
    ax.add_collection(lines)
    ax.scatter(
        *positions[0, drones, :2].T,
        s=22,
        marker="o",
        facecolor="white",
        edgecolor="black",
        zorder=3,
        label="start",
    )
    goals = result.scenario.goals[drones]
    ax.scatter(
        *goals[:, :2].T,
        s=70,
        marker="*",
        color="gold",
        edgecolor="black",
        linewidth=0.6,
        zorder=3,
        label="goal",
    )
    conflicts, collisions = find_conflicts(result), find_collisions(result)
    ax.scatter(
        *conflicts.position[:, :2].T,
        s=60,
        marker="X",
        color=_CONFLICT,
        edgecolor="black",
        linewidth=0.5,
        zorder=4,
        label=f"conflict entry ({len(conflicts)})",
    )
    ax.scatter(
        *collisions.position[:, :2].T,
        s=110,
        marker="X",
        color=_COLLISION,
        edgecolor="black",
        linewidth=0.8,
        zorder=5,
        label=f"collision entry ({len(collisions)})",
    )
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title(result, "Top view") + _subset_note(positions.shape[1]))
    ax.legend(loc="best", fontsize="small", framealpha=0.85)
    ax.grid(True, alpha=0.3)
    return ax


def _cylinder_surface(ax: Axes, cyl, first: bool) -> None:
    angle = np.linspace(0, 2 * np.pi, 25)
    height = np.array([0.0, cyl.height])
    a, h = np.meshgrid(angle, height)
    x = cyl.center_x + cyl.radius * np.cos(a)
    y = cyl.center_y + cyl.radius * np.sin(a)
    ax.plot_surface(x, y, h, color="0.55", alpha=0.35, linewidth=0, shade=False)
    ax.plot(
        x[1], y[1], h[1], color="0.3", linewidth=0.8, label="cylinder (to scale)" if first else None
    )


def plot_3d(result: SimResult, ax: Axes | None = None) -> Axes:
    """3-D trajectories (x, y, z in m, equal scale on the three axes), cylinders as
    translucent vertical surfaces with their top rim, starts and goals marked.
    ``ax`` must be a 3-D Axes when given."""
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    result = check_result(result)
    ax = _axes(ax, projection="3d")
    positions = result.positions
    drones, steps = drawn_drones(positions.shape[1]), drawn_steps(len(positions))
    for k, cyl in enumerate(result.scenario.obstacles):
        _cylinder_surface(ax, cyl, k == 0)
    segments = np.swapaxes(positions[np.ix_(steps, drones)], 0, 1)
    ax.add_collection3d(
        Line3DCollection(
            segments, colors=drone_colors(len(drones)), linewidths=1.0, label="trajectories"
        )
    )
    ax.scatter(
        *positions[0, drones].T,
        s=14,
        facecolor="white",
        edgecolor="black",
        depthshade=False,
        label="start",
    )
    ax.scatter(
        *result.scenario.goals[drones].T,
        s=50,
        marker="*",
        color="gold",
        edgecolor="black",
        linewidth=0.5,
        depthshade=False,
        label="goal",
    )
    corners = [positions[:, drones].reshape(-1, 3)]
    corners += [
        np.array(
            [
                [c.center_x - c.radius, c.center_y - c.radius, 0.0],
                [c.center_x + c.radius, c.center_y + c.radius, c.height],
            ]
        )
        for c in result.scenario.obstacles
    ]
    everything = np.concatenate(corners)
    low, high = everything.min(axis=0), everything.max(axis=0)
    low[2] = 0.0
    # x and y to scale; y widened to at least 40 % of x, and z exaggerated to at
    # least 30 % of the horizontal extent (said in the label), so a long flat route
    # is not a line.
    span = np.maximum(high - low, 1.0)
    centre = 0.5 * (low + high)
    span[1] = max(span[1], 0.4 * span[0])
    span[0] = max(span[0], 0.4 * span[1])
    ax.set_xlim(centre[0] - span[0] / 2, centre[0] + span[0] / 2)
    ax.set_ylim(centre[1] - span[1] / 2, centre[1] + span[1] / 2)
    ax.set_zlim(low[2], low[2] + span[2])
    stretch = max(1.0, 0.3 * max(span[0], span[1]) / span[2])
    ax.set_box_aspect((span[0], span[1], span[2] * stretch))
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)" if stretch == 1.0 else f"z (m, ×{stretch:.2g} vertical)")
    ax.set_title(title(result, "3-D view") + _subset_note(positions.shape[1]))
    ax.legend(loc="upper left", fontsize="small")
    return ax


# ---------------------------------------------------------------- safety over time
def plot_scores(result: SimResult, ax: Axes | None = None) -> Axes:
    """Safety score (0 = safest, 1 = riskiest in the run's frozen frame) of each drone
    against time (s), over the zone bands: safe (score ≤ θ1), alert, high-risk
    (score ≥ θ2). Up to 10 drones each get a coloured curve; more are drawn as thin
    grey curves with the mean and the maximum over all drones on top."""
    result = check_result(result)
    ax = _axes(ax)
    theta1 = _threshold(result, "safety.theta1")
    theta2 = _threshold(result, "safety.theta2")
    bands = ((0.0, theta1), (theta1, theta2), (theta2, 1.0))
    for (low, high), color, label, rule in zip(
        bands,
        ZONE_COLORS,
        ZONE_LABELS,
        (f"≤ θ1 = {theta1:g}", "θ1–θ2", f"≥ θ2 = {theta2:g}"),
        strict=True,
    ):
        ax.axhspan(
            low, high, color=color, alpha=0.13, linewidth=0, label=f"{label} zone {rule}".rstrip()
        )
    times, scores = result.times, result.scores
    steps = drawn_steps(len(times))
    n = scores.shape[1]
    if n <= 10:
        for i, color in zip(range(n), drone_colors(n), strict=True):
            ax.plot(times[steps], scores[steps, i], color=color, linewidth=1.1, label=f"drone {i}")
    else:
        drones = drawn_drones(n)
        segments = np.stack(
            [
                np.broadcast_to(times[steps], (len(drones), len(steps))),
                scores[np.ix_(steps, drones)].T,
            ],
            axis=-1,
        )
        ax.add_collection(
            LineCollection(
                segments,
                colors="0.45",
                linewidths=0.4,
                alpha=0.35,
                label=f"drones{_subset_note(n)}",
            )
        )
        if n:
            ax.plot(
                times[steps],
                scores[steps].mean(axis=1),
                color="black",
                linewidth=1.6,
                label="mean over drones",
            )
            ax.plot(
                times[steps],
                scores[steps].max(axis=1),
                color="#7b1fa2",
                linewidth=1.2,
                label="max over drones",
            )
    ax.set_xlim(times[0], times[-1]) if len(times) > 1 else None
    ax.set_ylim(0.0, 1.0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("safety score (0 safe … 1 risky)")
    ax.set_title(title(result, "Safety score"))
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    return ax


def _block_max(zones: np.ndarray, axis: int, limit: int) -> np.ndarray:
    """Zones thinned along ``axis`` to at most ``limit`` blocks, each its worst zone."""
    size = zones.shape[axis]
    if size <= limit:
        return zones
    edges = np.linspace(0, size, limit + 1).round().astype(int)
    return np.maximum.reduceat(zones, edges[:-1], axis=axis)


def plot_zone_timeline(result: SimResult, ax: Axes | None = None) -> Axes:
    """Drone × time (s) raster coloured by zone (safe, alert, high-risk), with each
    zone's share of drone-steps in the legend. A large run is shown in blocks of
    steps / drones, each coloured by its worst zone, so brief high-risk spells stay
    visible."""
    result = check_result(result)
    ax = _axes(ax)
    zones = np.asarray(result.zones, dtype=np.int8)
    times = result.times
    raster = _block_max(_block_max(zones, 0, MAX_DRAWN_STEPS), 1, 1000).T
    n = zones.shape[1]
    end = times[-1] if len(times) > 1 else times[0] + 1.0
    ax.imshow(
        raster,
        aspect="auto",
        interpolation="nearest",
        origin="lower",
        cmap=ListedColormap(ZONE_COLORS),
        vmin=-0.5,
        vmax=2.5,
        extent=(times[0], end, -0.5, n - 0.5),
    )
    share = [float(np.mean(zones == z)) if zones.size else 0.0 for z in range(3)]
    ax.legend(
        handles=[
            Patch(color=c, label=f"{label} ({100 * s:.1f} %)")
            for c, label, s in zip(ZONE_COLORS, ZONE_LABELS, share, strict=True)
        ],
        loc="center left",
        bbox_to_anchor=(1.01, 0.5),
        fontsize="small",
    )
    if n <= 20:
        ax.set_yticks(range(n))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("drone")
    ax.set_title(title(result, "Zones"))
    return ax


def plot_separation(result: SimResult, ax: Axes | None = None) -> Axes:
    """Smallest drone–drone separation and smallest drone–cylinder clearance at each
    recorded step (m, log scale; values below 0.1 m drawn at 0.1 m) against time
    (s), with the thresholds of the metrics: collision (2 r_body between drones,
    r_body to a cylinder) and conflict (``metrics.conflict_distance``,
    ``metrics.obstacle_conflict_distance``)."""
    result = check_result(result)
    ax = _axes(ax)
    body = _threshold(result, "metrics.body_radius")
    conflict = _threshold(result, "metrics.conflict_distance")
    obstacle_conflict = _threshold(result, "metrics.obstacle_conflict_distance")
    positions, times = result.positions, result.times
    steps = np.arange(len(times))
    if positions.shape[0] * positions.shape[1] > 20_000_000:  # a big swarm: sample steps
        steps = drawn_steps(len(times))
    floor = 0.1
    separation = min_separation_per_step(positions[steps], start_distance=conflict)
    if positions.shape[1] >= 2:
        ax.plot(
            times[steps],
            np.maximum(separation, floor),
            color="#1f77b4",
            linewidth=1.4,
            label="min drone–drone separation",
        )
    ax.axhline(
        2 * body,
        color=_COLLISION,
        linestyle="--",
        linewidth=1,
        label=f"drone collision (2 r_body = {2 * body:g} m)",
    )
    ax.axhline(
        conflict,
        color=_CONFLICT,
        linestyle="--",
        linewidth=1,
        label=f"drone conflict ({conflict:g} m)",
    )
    if result.scenario.obstacles:
        clearance = min_clearance_per_step(positions[steps], result.scenario.obstacles)
        ax.plot(
            times[steps],
            np.maximum(clearance, floor),
            color="#8c564b",
            linewidth=1.4,
            label="min cylinder clearance",
        )
        ax.axhline(
            body,
            color=_COLLISION,
            linestyle=":",
            linewidth=1.3,
            label=f"cylinder collision (r_body = {body:g} m)",
        )
        ax.axhline(
            obstacle_conflict,
            color=_CONFLICT,
            linestyle=":",
            linewidth=1.3,
            label=f"cylinder conflict ({obstacle_conflict:g} m)",
        )
    ax.set_yscale("log")
    if len(times) > 1:
        ax.set_xlim(times[0], times[-1])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance (m, log scale)")
    ax.set_title(title(result, "Separation"))
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    return ax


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
    each with one bar per controller: the mean over the runs with its 95% confidence
    interval as an error bar. Panels have their own scales (the metrics differ by
    orders of magnitude). Draws on ``figure`` when given, else a new pyplot figure."""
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
        errors = [comparison.ci95(c, name) for c in controllers]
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
        if all(m >= 0 for m in means):  # a CI reaching below 0 is cut at 0
            ax.set_ylim(bottom=0.0, top=None if any(means) or any(errors) else 1.0)
        ax.set_title(labels.get(name, name), fontsize="medium")
        ax.set_xticks(x, controllers, rotation=30 if len(controllers) > 3 else 0, fontsize="small")
        ax.tick_params(axis="y", labelsize="small")
        ax.grid(True, axis="y", alpha=0.3)
        ax.margins(x=0.15)
    figure.suptitle(
        f"{comparison.scenario}: mean ± 95% CI over {comparison.runs} runs (seed {comparison.seed})"
    )
    return figure


# ---------------------------------------------------------------- files
def _top_view_size(result: SimResult) -> tuple[float, float]:
    """Figure size (in) for the top view: 10 in wide, height following the extent."""
    xy = result.positions[..., :2].reshape(-1, 2)
    span = np.ptp(xy, axis=0) if len(xy) else np.ones(2)
    ratio = (span[1] + 1.0) / (span[0] + 1.0)
    return 10.0, float(np.clip(8.5 * ratio + 1.6, 3.6, 9.0))


def _save(figure: Figure, path: Path, fmt: str) -> Path:
    with atomic_path(path) as tmp:
        figure.savefig(tmp, format=fmt, dpi=FIGURE_DPI)
    figure.clear()
    return path


_RUN_FIGURES = {
    "top_view": (plot_top_view, None),
    "view_3d": (plot_3d, "3d"),
    "scores": (plot_scores, None),
    "zones": (plot_zone_timeline, None),
    "separation": (plot_separation, None),
}


def _save_figures(result: object, out_dir: object, fmt: object, stems: Sequence[str]) -> list[Path]:
    result = check_result(result)
    directory, fmt = _check_dir(out_dir), _check_fmt(fmt)
    paths = []
    for stem in stems:
        draw, projection = _RUN_FIGURES[stem]
        size = _top_view_size(result) if stem == "top_view" else _FIGSIZE
        if stem == "view_3d":
            size = (9.0, 6.0)
        figure = Figure(figsize=size, layout="constrained")
        draw(result, figure.add_subplot(projection=projection))
        paths.append(_save(figure, directory / f"{stem}.{fmt}", fmt))
    return paths


def save_run_figures(
    result: SimResult, out_dir: str | os.PathLike[str], fmt: str = "png"
) -> list[Path]:
    """Writes ``top_view``, ``view_3d``, ``scores``, ``zones`` and ``separation`` (each
    ``.png`` at :data:`FIGURE_DPI` or ``.svg``) into ``out_dir`` (created if needed);
    returns their paths in that order."""
    return _save_figures(result, out_dir, fmt, list(_RUN_FIGURES))


def save_score_figures(
    result: SimResult, out_dir: str | os.PathLike[str], fmt: str = "png"
) -> list[Path]:
    """For a scored flight log (:func:`fsapio.evaluate`; obstacles optional): writes
    ``scores``, ``zones`` and ``separation`` into ``out_dir``; returns their paths."""
    return _save_figures(result, out_dir, fmt, ["scores", "zones", "separation"])


def save_comparison_figure(comparison: Comparison, path: str | os.PathLike[str]) -> Path:
    """Writes :func:`plot_comparison` to ``path``; the suffix (``.png`` or ``.svg``)
    picks the format."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike; got {type(path).__name__}")
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ValueError(
            f"path must end in {' or '.join('.' + f for f in FORMATS)}; got {path.name!r}"
        )
    figure = Figure(layout="constrained")
    plot_comparison(comparison, figure=figure)
    columns = min(4, len(figure.axes)) or 1
    rows = math.ceil(len(figure.axes) / columns)
    figure.set_size_inches(3.1 * columns, 2.4 * rows + 0.9)
    return _save(figure, path, fmt)
