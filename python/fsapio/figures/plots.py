"""Figures of a run and of a comparison (matplotlib); ``docs/figures.md`` shows each.

Axes-level functions take ``ax=None`` (a new pyplot figure) and return what they drew
on, for notebooks: [`plot_top_view`][fsapio.figures.plot_top_view],
[`plot_3d`][fsapio.figures.plot_3d], [`plot_scores`][fsapio.figures.plot_scores],
[`plot_zone_timeline`][fsapio.figures.plot_zone_timeline],
[`plot_separation`][fsapio.figures.plot_separation];
[`plot_comparison`][fsapio.figures.plot_comparison] returns a Figure. File-level functions build
figures without pyplot (no global state, nothing left open), write each file atomically and return
the paths: [`save_run_figures`][fsapio.figures.save_run_figures],
[`save_score_figures`][fsapio.figures.save_score_figures],
[`save_comparison_figure`][fsapio.figures.save_comparison_figure];
[`animate`][fsapio.figures.animate] (from ``fsapio.figures.animation``) writes a GIF or MP4. The
drawing lives in ``fsapio.figures.spatial_figures``, ``fsapio.figures.time_figures`` and
``fsapio.figures.comparison_figure``; this module gathers them and writes the files.

Large swarms: at most ``MAX_DRAWN_DRONES`` trajectories (a fixed-seed random subset) and
``MAX_DRAWN_STEPS`` points per curve are drawn; separations and conflict points are
computed from every recorded step of every drone ([`fsapio.metrics`][fsapio.metrics]). Units:
metres, seconds.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

from matplotlib.figure import Figure

from fsapio._atomic import atomic_path
from fsapio._fsapio import InvalidArgumentError
from fsapio.comparison import Comparison
from fsapio.figures._common import (
    FIGSIZE,
    FIGURE_DPI,
    FORMATS,
    MAX_DRAWN_DRONES,
    MAX_DRAWN_STEPS,
    VIEW_3D_FIGSIZE,
    ZONE_COLORS,
    ZONE_LABELS,
    check_result,
)
from fsapio.figures.animation import animate
from fsapio.figures.comparison_figure import plot_comparison
from fsapio.figures.spatial_figures import plot_3d, plot_top_view, top_view_size
from fsapio.figures.time_figures import plot_scores, plot_separation, plot_zone_timeline
from fsapio.metrics import ProximityEvents, find_collisions, find_conflicts
from fsapio.sim_result import SimResult

__all__ = [
    "FIGURE_DPI",
    "FORMATS",
    "MAX_DRAWN_DRONES",
    "MAX_DRAWN_STEPS",
    "ZONE_COLORS",
    "ZONE_LABELS",
    "ProximityEvents",
    "animate",
    "find_collisions",
    "find_conflicts",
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


# ---------------------------------------------------------------- argument checks
def _check_fmt(fmt: object) -> str:
    if not isinstance(fmt, str):
        raise TypeError(f"fmt must be a str; got {type(fmt).__name__}")
    if fmt not in FORMATS:
        raise InvalidArgumentError(
            f"fmt must be one of {', '.join(map(repr, FORMATS))}; got {fmt!r}"
        )
    return fmt


def _check_dir(out_dir: object) -> Path:
    if not isinstance(out_dir, (str, os.PathLike)):
        raise TypeError(f"out_dir must be a str or os.PathLike; got {type(out_dir).__name__}")
    return Path(out_dir)


# ---------------------------------------------------------------- files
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
        size = {"top_view": top_view_size(result), "view_3d": VIEW_3D_FIGSIZE}.get(stem, FIGSIZE)
        figure = Figure(figsize=size, layout="constrained")
        draw(result, figure.add_subplot(projection=projection))
        paths.append(_save(figure, directory / f"{stem}.{fmt}", fmt))
    return paths


def save_run_figures(
    result: SimResult, out_dir: str | os.PathLike[str], fmt: str = "png"
) -> list[Path]:
    """Writes ``top_view``, ``view_3d``, ``scores``, ``zones`` and ``separation`` into
    ``out_dir``.

    Parameters
    ----------
    result
        A run (positions, scores and zones recorded).
    out_dir
        Created if needed.
    fmt
        ``"png"`` (at ``FIGURE_DPI``) or ``"svg"``.

    Returns
    -------
    list of Path
        The files, in that order.
    """
    return _save_figures(result, out_dir, fmt, list(_RUN_FIGURES))


def save_score_figures(
    result: SimResult, out_dir: str | os.PathLike[str], fmt: str = "png"
) -> list[Path]:
    """For a scored flight log: writes ``scores``, ``zones`` and ``separation`` into
    ``out_dir``.

    Parameters
    ----------
    result
        From [`fsapio.evaluate`][fsapio.evaluate] (obstacles optional).
    out_dir
        Created if needed.
    fmt
        ``"png"`` or ``"svg"``.

    Returns
    -------
    list of Path
        The files, in that order.
    """
    return _save_figures(result, out_dir, fmt, ["scores", "zones", "separation"])


def save_comparison_figure(comparison: Comparison, path: str | os.PathLike[str]) -> Path:
    """Writes [`plot_comparison`][fsapio.figures.plot_comparison] to ``path``.

    Parameters
    ----------
    comparison
        From [`fsapio.compare`][fsapio.compare].
    path
        The suffix (``.png`` or ``.svg``) picks the format.

    Returns
    -------
    Path
        ``path``.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike; got {type(path).__name__}")
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise InvalidArgumentError(
            f"path must end in {' or '.join('.' + f for f in FORMATS)}; got {path.name!r}"
        )
    figure = Figure(layout="constrained")
    plot_comparison(comparison, figure=figure)
    columns = min(4, len(figure.axes)) or 1
    rows = math.ceil(len(figure.axes) / columns)
    figure.set_size_inches(3.1 * columns, 2.4 * rows + 0.9)
    return _save(figure, path, fmt)
