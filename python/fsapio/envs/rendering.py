"""The ``rgb_array`` render mode: one world seen from above, as an (H, W, 3) uint8 frame.

The picture is that of [`fsapio.figures.animate`][fsapio.figures.animate]: x, y in m at equal
aspect, the cylinders to scale (grey discs of their radius), the final targets as gold stars, the
drones as dots coloured by their zone (safe green, alert orange, high-risk red, the zone of the
observation's one-hot) and, once their episode has ended, drawn hollow (they still fly, under the
scenario's controller). The title gives the step, the time and the zone counts. The view is fitted
to the episode's start positions, targets and cylinders (5% margin and 5 m); a drone that leaves it
is not drawn.

Frames are drawn with matplotlib's Agg canvas (no display needed): the static part once
per episode, then only the dots and the title per frame.
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from fsapio import _fsapio
from fsapio._uninterrupted import uninterrupted
from fsapio.scenario import Scenario

#: The render modes of the environments (besides None).
RENDER_MODES = ("rgb_array",)
#: Frame size in inches and resolution: 8 × 6 in at 80 dpi, 640 × 480 pixels.
FRAME_INCHES, FRAME_DPI = (8.0, 6.0), 80


def check_render_mode(render_mode: object) -> str | None:
    """``render_mode`` if it is None or one of ``RENDER_MODES``, else an error naming it.

    Parameters
    ----------
    render_mode
        The value given.

    Returns
    -------
    str or None
        ``render_mode``.

    Raises
    ------
    InvalidArgumentError
        Another value, naming ``render_mode``.
    """
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise _fsapio.InvalidArgumentError(
            f"render_mode: {render_mode!r}; None or one of {', '.join(RENDER_MODES)}"
        )
    return None if render_mode is None else str(render_mode)


def view_extent(scenario: Scenario) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(low, high) corners (x, y) in m of the view of ``scenario``'s episode.

    Parameters
    ----------
    scenario
        The episode's scenario.

    Returns
    -------
    tuple of numpy.ndarray
        ``(low, high)``, each (2,), m.
    """
    points = [scenario.positions[:, :2], scenario.goals[:, :2]]
    points += [
        np.array(
            [
                [c.center_x - c.radius, c.center_y - c.radius],
                [c.center_x + c.radius, c.center_y + c.radius],
            ]
        )
        for c in scenario.obstacles
    ]
    everything = np.concatenate(points)
    low, high = everything.min(axis=0), everything.max(axis=0)
    margin = 0.05 * float((high - low).max()) + 5.0
    return low - margin, high + margin


class TopView:
    """The frames of one episode of one world (see the module docs).

    Parameters
    ----------
    scenario
        The episode's scenario (its extent, obstacles and targets).
    dt
        The time step, s (the caption's time is step · dt).
    heading
        The caption's first line.
    """

    def __init__(self, scenario: Scenario, dt: float, heading: str) -> None:
        with uninterrupted():  # see fsapio._uninterrupted: a cut import can abort at exit
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure

            from fsapio.figures._common import ZONE_COLORS, ZONE_LABELS, draw_cylinders
        self._dt = dt
        self._heading = heading
        self._labels = ZONE_LABELS
        self._palette = np.array([_rgba(c) for c in ZONE_COLORS])
        low, high = view_extent(scenario)
        figure = Figure(figsize=FRAME_INCHES, dpi=FRAME_DPI, layout="constrained")
        ax = figure.add_subplot()
        draw_cylinders(ax, scenario.obstacles)
        goals = scenario.goals
        ax.scatter(
            goals[:, 0],
            goals[:, 1],
            s=30,
            marker="*",
            color="gold",
            edgecolor="black",
            linewidth=0.4,
            zorder=3,
        )
        n = scenario.n_drones
        size = 30.0 if n <= 50 else max(2.0, 30.0 * np.sqrt(50.0 / n))
        start = scenario.positions
        self._dots = ax.scatter(start[:, 0], start[:, 1], s=size, linewidth=1.0, zorder=4)
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(
            handles=_legend(ZONE_COLORS, ZONE_LABELS),
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            fontsize="small",
        )
        self._ax = ax
        self._title = ax.set_title(f"{heading}\n")
        self._canvas = FigureCanvasAgg(figure)
        self._canvas.draw()  # lays the figure out with a two-line title
        figure.set_layout_engine("none")
        self._dots.set_animated(True)
        self._title.set_animated(True)
        self._canvas.draw()
        self._figure = figure
        self._background = self._canvas.copy_from_bbox(figure.bbox)

    def frame(
        self, positions: NDArray[Any], zones: NDArray[Any], active: NDArray[np.bool_], step: int
    ) -> NDArray[np.uint8]:
        """The frame of the drones at one step.

        Parameters
        ----------
        positions
            (N, 3), m.
        zones
            (N,) codes 0, 1, 2.
        active
            (N,) bool: still flying their episode.
        step
            The step index.

        Returns
        -------
        numpy.ndarray
            (H, W, 3) uint8.
        """
        colors = self._palette[np.asarray(zones, dtype=np.intp)]
        faces = colors.copy()
        faces[~active, 3] = 0.0  # hollow once the episode has ended
        self._dots.set_offsets(np.asarray(positions)[:, :2])
        self._dots.set_facecolor(faces)
        edges = np.where(active[:, None], np.array([0.0, 0.0, 0.0, 1.0]), colors)
        self._dots.set_edgecolor(cast(Any, edges))
        counts = np.bincount(np.asarray(zones, dtype=np.intp), minlength=3)
        zone_text = ", ".join(f"{k} {label}" for k, label in zip(counts, self._labels, strict=True))
        self._title.set_text(
            f"{self._heading}\nstep {step}, t = {step * self._dt:.1f} s — {zone_text}; "
            f"{int(active.sum())} of {len(active)} flying"
        )
        self._canvas.restore_region(self._background)
        self._figure.draw_artist(self._dots)
        self._figure.draw_artist(self._title)
        return np.asarray(self._canvas.buffer_rgba())[..., :3].copy()

    def pixel_of(self, x: float, y: float) -> tuple[int, int]:
        """(row, column) of the frame's pixel at (x, y), m.

        Parameters
        ----------
        x
            m.
        y
            m.

        Returns
        -------
        tuple of int
            ``(row, column)``.
        """
        column, up = self._ax.transData.transform((x, y))
        return int(self._canvas.get_width_height()[1] - up), int(column)


def _legend(colors: tuple[str, ...], labels: tuple[str, ...]) -> list[Any]:
    """The legend's entries: the zones (dots), an ended episode (hollow), the targets."""
    from matplotlib.lines import Line2D

    def dot(face: str, edge: str, label: str, marker: str = "o") -> Line2D:
        return Line2D(
            [],
            [],
            linestyle="",
            marker=marker,
            markerfacecolor=face,
            markeredgecolor=edge,
            label=label,
        )

    entries = [dot(c, "black", label) for c, label in zip(colors, labels, strict=True)]
    entries.append(dot("none", colors[0], "episode ended"))
    entries.append(dot("gold", "black", "final target", marker="*"))
    return entries


def _rgba(color: str) -> tuple[float, float, float, float]:
    from matplotlib.colors import to_rgba

    return to_rgba(color)


def zones_of(observations: NDArray[Any], zone_columns: slice) -> NDArray[np.intp]:
    """Zone codes from observation rows: the argmax of the zone one-hot.

    Parameters
    ----------
    observations
        (N, D) observation rows.
    zone_columns
        The columns of the zone one-hot.

    Returns
    -------
    numpy.ndarray
        (N,) codes 0, 1, 2.
    """
    return np.argmax(observations[:, zone_columns], axis=1)
