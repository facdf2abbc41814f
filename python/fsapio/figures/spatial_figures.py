"""Figures of where the drones flew: [`plot_top_view`][fsapio.figures.plot_top_view] and
[`plot_3d`][fsapio.figures.plot_3d] (re-exported by ``fsapio.figures.plots``). Lengths in m."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.ticker import MaxNLocator

from fsapio.figures._common import (
    COLLISION_COLOR,
    CONFLICT_COLOR,
    VIEW_3D_FIGSIZE,
    axes_for,
    check_result,
    draw_cylinders,
    drawn_drones,
    drawn_steps,
    drone_colors,
    subset_note,
    title,
)
from fsapio.metrics import find_conflicts_and_collisions
from fsapio.sim_result import SimResult, recorded

# Up to this many conflict (or collision) markers are drawn full size.
_FEW_EVENTS = 100


# ---------------------------------------------------------------- spatial views
def plot_top_view(result: SimResult, ax: Axes | None = None) -> Axes:
    """Trajectories seen from above (x, y in m, equal aspect).

    One line per drone, cylinders drawn to scale as grey discs, starts (○) and goals (★)
    marked, and the points where a pair entered conflict (orange ×) or collision (red ✖) —
    the pair's midpoint, or the drone for a cylinder
    ([`fsapio.metrics.find_conflicts`][fsapio.metrics.find_conflicts]).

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
    ax = axes_for(ax, figsize=top_view_size(result))
    positions = recorded(result, "positions")
    drones, steps = drawn_drones(positions.shape[1]), drawn_steps(len(positions))
    draw_cylinders(ax, result.scenario.obstacles, label="cylinder (to scale)")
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
        positions[0, drones, 0],
        positions[0, drones, 1],
        s=22,
        marker="o",
        facecolor="white",
        edgecolor="black",
        zorder=3,
        label="start",
    )
    goals = result.scenario.goals[drones]
    ax.scatter(
        goals[:, 0],
        goals[:, 1],
        s=70,
        marker="*",
        color="gold",
        edgecolor="black",
        linewidth=0.6,
        zorder=3,
        label="goal",
    )
    conflicts, collisions = find_conflicts_and_collisions(result)
    for events, size, color, zorder, what in (
        (conflicts, 60.0, CONFLICT_COLOR, 4, "conflict"),
        (collisions, 110.0, COLLISION_COLOR, 5, "collision"),
    ):
        crowd = len(events) > _FEW_EVENTS  # many markers: smaller, no edges
        ax.scatter(
            events.position[:, 0],
            events.position[:, 1],
            s=size * np.sqrt(_FEW_EVENTS / len(events)) if crowd else size,
            marker="X",
            color=color,
            edgecolor="none" if crowd else "black",
            linewidth=0.6,
            zorder=zorder,
            label=f"{what} entry ({len(events)})",
        )
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title(result, "Top view") + subset_note(positions.shape[1]))
    ax.legend(loc="best", fontsize="small", framealpha=0.85)
    ax.grid(True, alpha=0.3)
    return ax


def top_view_size(result: SimResult) -> tuple[float, float]:
    """Figure size (in) for the top view: 10 in wide, height following the extent."""
    xy = recorded(result, "positions")[..., :2].reshape(-1, 2)
    span = np.ptp(xy, axis=0) if len(xy) else np.ones(2)
    ratio = (span[1] + 1.0) / (span[0] + 1.0)
    return 10.0, float(np.clip(8.5 * ratio + 1.6, 3.6, 9.0))


def _cylinder_surface(ax: Any, cyl, first: bool) -> None:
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
    """3-D trajectories (x, y, z in m, equal scale on the three axes), cylinders as translucent
    vertical surfaces with their top rim, starts and goals marked.

    Parameters
    ----------
    result
        A run with positions recorded.
    ax
        A 3-D Axes to draw on; None: a new figure's.

    Returns
    -------
    Axes
        The Axes drawn on.
    """
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    result = check_result(result)
    # An Axes3D; typed Any since mpl_toolkits carries no type information.
    ax3d: Any = axes_for(ax, projection="3d", figsize=VIEW_3D_FIGSIZE)
    positions = recorded(result, "positions")
    drones, steps = drawn_drones(positions.shape[1]), drawn_steps(len(positions))
    for k, cyl in enumerate(result.scenario.obstacles):
        _cylinder_surface(ax3d, cyl, k == 0)
    segments = np.swapaxes(positions[np.ix_(steps, drones)], 0, 1)
    ax3d.add_collection3d(
        Line3DCollection(
            segments, colors=drone_colors(len(drones)), linewidths=1.0, label="trajectories"
        )
    )
    ax3d.scatter(
        *positions[0, drones].T,
        s=14,
        facecolor="white",
        edgecolor="black",
        depthshade=False,
        label="start",
    )
    ax3d.scatter(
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
    ax3d.set_xlim(centre[0] - span[0] / 2, centre[0] + span[0] / 2)
    ax3d.set_ylim(centre[1] - span[1] / 2, centre[1] + span[1] / 2)
    ax3d.set_zlim(low[2], low[2] + span[2])
    stretch = max(1.0, 0.3 * max(span[0], span[1]) / span[2])
    ax3d.set_box_aspect((span[0], span[1], span[2] * stretch))
    for axis in (ax3d.xaxis, ax3d.yaxis, ax3d.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    ax3d.set_xlabel("x (m)")
    ax3d.set_ylabel("y (m)")
    ax3d.set_zlabel("z (m)" if stretch == 1.0 else f"z (m, ×{stretch:.2g} vertical)")
    ax3d.set_title(title(result, "3-D view") + subset_note(positions.shape[1]))
    ax3d.legend(loc="upper left", fontsize="small")
    return ax3d
