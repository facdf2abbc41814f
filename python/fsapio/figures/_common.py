"""What the figures and the animation share: zone colours, how many drones and steps
are drawn, titles, argument checks."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Circle

from fsapio.sim_result import SimResult

MAX_DRAWN_DRONES = 200
"""Above this many drones, a fixed-seed random subset of trajectories / score curves is drawn."""
MAX_DRAWN_STEPS = 2000
"""Curves are drawn through at most this many evenly spaced recorded steps."""
FORMATS = ("png", "svg")
"""The file formats of the save functions."""
FIGURE_DPI = 100
"""Resolution of saved PNG figures, dots per inch."""
#: Size of the run figures but the top view and the 3-D view, inches.
FIGSIZE = (9.0, 4.5)
#: Size of the 3-D view, inches.
VIEW_3D_FIGSIZE = (9.0, 6.0)
#: Markers and threshold lines of collisions and conflicts.
COLLISION_COLOR, CONFLICT_COLOR = "#d62728", "#ff7f0e"
ZONE_COLORS = ("#2ca02c", "#ff9f1c", "#d62728")
"""The colours of the safe, alert and high-risk zones (zone codes 0, 1, 2)."""
ZONE_LABELS = ("safe", "alert", "high-risk")
"""The names of the zones, by zone code."""


def check_result(result: object) -> SimResult:
    """``result`` if it is a [`fsapio.SimResult`][fsapio.SimResult], else a ``TypeError``."""
    if not isinstance(result, SimResult):
        raise TypeError(f"result must be a fsapio.SimResult; got {type(result).__name__}")
    return result


def title(result: SimResult, what: str) -> str:
    """``"<what> — <scenario>, <controller>, seed <seed>"``."""
    return f"{what} — {result.scenario.name}, {result.controller}, seed {result.seed}"


def drawn_drones(n: int, limit: int | None = None) -> np.ndarray:
    """Indices of the drones drawn: all up to ``limit`` (default
    ``MAX_DRAWN_DRONES``), else that many chosen at random with a fixed seed (an
    index stride would alias with a lattice formation), in increasing order."""
    limit = MAX_DRAWN_DRONES if limit is None else limit
    if n <= limit:
        return np.arange(n)
    return np.sort(np.random.default_rng(0).choice(n, size=limit, replace=False))


def drawn_steps(t_count: int, limit: int | None = None) -> np.ndarray:
    """Indices of the recorded steps drawn: at most ``limit`` (default
    ``MAX_DRAWN_STEPS``), evenly spaced, first and last included."""
    limit = MAX_DRAWN_STEPS if limit is None else limit
    if t_count <= limit:
        return np.arange(t_count)
    return np.unique(np.linspace(0, t_count - 1, limit).round().astype(int))


def drone_colors(count: int) -> np.ndarray:
    """(count, 4) RGBA: tab10 up to 10 drones, a continuous map beyond."""
    from matplotlib import colormaps

    if count <= 10:
        return colormaps["tab10"](np.arange(count))
    return colormaps["turbo"](np.linspace(0, 1, count))


def axes_for(
    ax: Axes | None,
    projection: str | None = None,
    figsize: tuple[float, float] = FIGSIZE,
) -> Axes:
    """``ax`` checked (a ``TypeError`` if it is not an Axes, or not 3-D when
    ``projection="3d"``), or the Axes of a new pyplot figure of ``figsize`` (in) when
    ``ax`` is None."""
    if ax is None:
        import matplotlib.pyplot as plt  # only when the user asks for a new figure

        return plt.figure(figsize=figsize, layout="constrained").add_subplot(projection=projection)
    if not isinstance(ax, Axes):
        raise TypeError(f"ax must be a matplotlib Axes or None; got {type(ax).__name__}")
    if projection == "3d" and getattr(ax, "name", "") != "3d":
        raise TypeError("ax must be a 3-D Axes (projection='3d')")
    return ax


def subset_note(n: int) -> str:
    """For a title: empty when every drone is drawn, else "(k of n drones drawn)"."""
    shown = len(drawn_drones(n))
    return "" if shown == n else f" ({shown} of {n} drones drawn)"


def threshold(result: SimResult, name: str) -> float:
    """The scenario parameter ``name`` (a dotted name) as a float."""
    return float(result.scenario.parameters()[name])


def draw_cylinders(ax: Axes, obstacles, label: str | None = None) -> None:
    """The cylinders seen from above, to scale: grey discs of their radius (m). The first
    carries ``label`` for the legend."""
    for k, cyl in enumerate(obstacles):
        ax.add_patch(
            Circle(
                (cyl.center_x, cyl.center_y),
                cyl.radius,
                facecolor="0.6",
                edgecolor="0.25",
                zorder=1,
                label=label if k == 0 else None,
            )
        )
