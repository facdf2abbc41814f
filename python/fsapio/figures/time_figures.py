"""Figures of the run over time: [`plot_scores`][fsapio.figures.plot_scores],
[`plot_zone_timeline`][fsapio.figures.plot_zone_timeline],
[`plot_separation`][fsapio.figures.plot_separation] (re-exported by ``fsapio.figures.plots``). Times
in s, lengths in m."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

from fsapio.figures._common import (
    COLLISION_COLOR,
    CONFLICT_COLOR,
    MAX_DRAWN_STEPS,
    ZONE_COLORS,
    ZONE_LABELS,
    axes_for,
    check_result,
    drawn_drones,
    drawn_steps,
    drone_colors,
    subset_note,
    threshold,
    title,
)
from fsapio.metrics import (
    min_clearance_per_step,
    min_separation_per_step,
    per_present_drones,
)
from fsapio.sim_result import SimResult, recorded


# ---------------------------------------------------------------- safety over time
def plot_scores(result: SimResult, ax: Axes | None = None) -> Axes:
    """Safety score (0 = safest, 1 = riskiest in the run's frozen frame) of each drone against
    time (s), over the zone bands: safe (score ≤ θ1), alert, high-risk (score ≥ θ2).

    Up to 10 drones each get a coloured curve; more are drawn as thin grey curves with the
    mean and the maximum over all drones on top.

    Parameters
    ----------
    result
        A run with scores recorded.
    ax
        The Axes to draw on; None: a new figure's.

    Returns
    -------
    Axes
        The Axes drawn on.
    """
    result = check_result(result)
    ax = axes_for(ax)
    theta1 = threshold(result, "safety.theta1")
    theta2 = threshold(result, "safety.theta2")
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
    times, scores = result.times, recorded(result, "scores")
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
                list(segments),
                colors="0.45",
                linewidths=0.4,
                alpha=0.35,
                label=f"drones{subset_note(n)}",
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
    """Drone × time (s) raster coloured by zone (safe, alert, high-risk), with each zone's
    share of drone-steps in the legend.

    A large run is shown in blocks of steps / drones, each coloured by its worst zone, so
    brief high-risk spells stay visible.

    Parameters
    ----------
    result
        A run with zones recorded.
    ax
        The Axes to draw on; None: a new figure's.

    Returns
    -------
    Axes
        The Axes drawn on.
    """
    result = check_result(result)
    ax = axes_for(ax)
    zones = np.asarray(recorded(result, "zones"), dtype=np.int8)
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
    """Smallest drone–drone separation and smallest drone–cylinder clearance at each recorded
    step (m, log scale; values below 0.1 m drawn at 0.1 m) against time (s).

    With the thresholds of the metrics: collision (2 r_body between drones, r_body to a
    cylinder) and conflict (``metrics.conflict_distance``,
    ``metrics.obstacle_conflict_distance``).

    Parameters
    ----------
    result
        A run with positions recorded.
    ax
        The Axes to draw on; None: a new figure's.

    Returns
    -------
    Axes
        The Axes drawn on.
    """
    result = check_result(result)
    ax = axes_for(ax)
    body = threshold(result, "metrics.body_radius")
    conflict = threshold(result, "metrics.conflict_distance")
    obstacle_conflict = threshold(result, "metrics.obstacle_conflict_distance")
    positions, times = recorded(result, "positions"), result.times
    steps = np.arange(len(times))
    if positions.shape[0] * positions.shape[1] > 20_000_000:  # a big swarm: sample steps
        steps = drawn_steps(len(times))
    floor = 0.1
    clearance = np.full(len(steps), np.inf)
    separation = per_present_drones(positions[steps], min_separation_per_step)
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
        color=COLLISION_COLOR,
        linestyle="--",
        linewidth=1,
        label=f"drone collision (2 r_body = {2 * body:g} m)",
    )
    ax.axhline(
        conflict,
        color=CONFLICT_COLOR,
        linestyle="--",
        linewidth=1,
        label=f"drone conflict ({conflict:g} m)",
    )
    if result.scenario.obstacles:
        obstacles = result.scenario.obstacles
        clearance = per_present_drones(
            positions[steps], lambda p: min_clearance_per_step(p, obstacles)
        )
        ax.plot(
            times[steps],
            np.maximum(clearance, floor),
            color="#8c564b",
            linewidth=1.4,
            label="min cylinder clearance",
        )
        ax.axhline(
            body,
            color=COLLISION_COLOR,
            linestyle=":",
            linewidth=1.3,
            label=f"cylinder collision (r_body = {body:g} m)",
        )
        ax.axhline(
            obstacle_conflict,
            color=CONFLICT_COLOR,
            linestyle=":",
            linewidth=1.3,
            label=f"cylinder conflict ({obstacle_conflict:g} m)",
        )
    ax.set_yscale("log")
    if len(times) > 1:
        ax.set_xlim(times[0], times[-1])
    ax.set_xlabel("time (s)")
    floored = np.any(separation < floor) or (
        bool(result.scenario.obstacles) and np.any(clearance < floor)
    )
    ax.set_ylabel("distance (m, log scale" + ("; < 0.1 m drawn at 0.1)" if floored else ")"))
    ax.set_title(title(result, "Separation"))
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    return ax
