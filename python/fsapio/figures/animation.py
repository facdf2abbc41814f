"""An animation of a run seen from above: [`animate`][fsapio.figures.animate] (also
``fsapio.figures.animate``)."""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterable
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from fsapio._atomic import atomic_path
from fsapio._fsapio import InvalidArgumentError
from fsapio.figures._common import (
    ZONE_COLORS,
    ZONE_LABELS,
    check_result,
    draw_cylinders,
    drawn_drones,
    drawn_steps,
    title,
)
from fsapio.sim_result import SimResult, recorded

#: Suffixes [`animate`][fsapio.figures.animate] writes: GIF (pillow) and MP4 (needs ffmpeg on PATH).
ANIMATION_SUFFIXES = (".gif", ".mp4")
#: Above this many drones, a fixed-seed random subset of them is animated.
MAX_ANIMATED_DRONES = 2000
#: Resolution of the animation's frames, dots per inch (frames are 10 in wide: 800 px).
ANIMATION_DPI = 80


def _check_positive(value: object, name: str, integer: bool) -> float:
    kinds = (int, np.integer) if integer else (int, float, np.integer, np.floating)
    if isinstance(value, bool) or not isinstance(value, kinds):
        kind = "an int" if integer else "a number"
        raise TypeError(f"{name} must be {kind}; got {type(value).__name__}")
    if not (np.isfinite(value) and value > 0):
        raise InvalidArgumentError(f"{name} must be > 0; got {value!r}")
    return float(value)


def _write_gif(path: Path, frames: Iterable[np.ndarray], fps: float) -> None:
    """An endlessly looping GIF (pillow), each RGBA frame reduced to its own 256-colour palette
    (fast octree, no dithering: flat colours stay flat)."""
    from PIL import Image

    images = [
        Image.fromarray(frame[..., :3]).quantize(
            colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE
        )
        for frame in frames
    ]
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=max(20, round(1000 / fps)),
        loop=0,
    )


def _write_mp4(path: Path, frames: Iterable[np.ndarray], fps: float) -> None:
    """H.264 MP4 through an ``ffmpeg`` subprocess fed raw RGBA frames."""
    process = None
    try:
        for frame in frames:
            if process is None:
                height, width = frame.shape[:2]
                command = [
                    "ffmpeg",
                    "-loglevel",
                    "error",
                    "-y",
                    "-f",
                    "rawvideo",
                    "-pix_fmt",
                    "rgba",
                    "-s",
                    f"{width}x{height}",
                    "-r",
                    f"{fps:g}",
                    "-i",
                    "-",
                    "-vf",
                    "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                    "-pix_fmt",
                    "yuv420p",
                    "-vcodec",
                    "libx264",
                    "-f",
                    "mp4",
                    str(path),
                ]
                process = subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
            assert process.stdin is not None  # Popen(stdin=PIPE)
            process.stdin.write(np.ascontiguousarray(frame).tobytes())
    finally:
        if process is not None:
            _, errors = process.communicate()
            if process.returncode != 0:
                raise InvalidArgumentError(
                    f"ffmpeg failed: {errors.decode(errors='replace').strip()}"
                )


def _extent(result: SimResult) -> tuple[np.ndarray, np.ndarray]:
    points = [recorded(result, "positions")[..., :2].reshape(-1, 2), result.scenario.goals[:, :2]]
    points += [
        np.array(
            [
                [c.center_x - c.radius, c.center_y - c.radius],
                [c.center_x + c.radius, c.center_y + c.radius],
            ]
        )
        for c in result.scenario.obstacles
    ]
    everything = np.concatenate(points)
    low, high = everything.min(axis=0), everything.max(axis=0)
    margin = 0.05 * (high - low).max() + 5.0
    return low - margin, high + margin


def animate(
    result: SimResult, path: str | os.PathLike[str], fps: float = 20, max_frames: int = 400
) -> Path:
    """Writes an animation of ``result`` seen from above (x, y in m, equal aspect).

    The drones are dots coloured by zone (safe, alert, high-risk) over their faint
    trajectories and the cylinders (to scale), the time in the title. At most
    ``MAX_ANIMATED_DRONES`` drones (a fixed-seed random subset) and ``MAX_DRAWN_DRONES``
    faint trajectories are drawn. The file appears only once complete.

    Parameters
    ----------
    result
        A run with positions and zones recorded.
    path
        Ending in ``.gif`` (written with pillow) or ``.mp4`` (needs ``ffmpeg`` on PATH).
    fps
        Frames per second.
    max_frames
        At most this many evenly spaced recorded steps are shown (first and last
        included).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ValueError
        ``.mp4`` without ``ffmpeg`` on PATH, or another suffix.
    """
    result = check_result(result)
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike; got {type(path).__name__}")
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise InvalidArgumentError(f"path must end in .gif or .mp4; got {path.name!r}")
    fps = _check_positive(fps, "fps", integer=False)
    max_frames = int(_check_positive(max_frames, "max_frames", integer=True))
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise InvalidArgumentError(
            f"{path.name}: writing .mp4 needs ffmpeg on PATH; write a .gif instead"
        )

    every = drawn_drones(recorded(result, "positions").shape[1], MAX_ANIMATED_DRONES)
    positions, zones = (
        recorded(result, "positions")[:, every],
        np.asarray(recorded(result, "zones"))[:, every],
    )
    times, n = result.times, len(every)
    low, high = _extent(result)
    span = high - low
    height = float(np.clip(7.8 * span[1] / span[0] + 1.3, 2.6, 8.0))
    figure = Figure(figsize=(10.0, height), dpi=ANIMATION_DPI, layout="constrained")
    ax = figure.add_subplot()
    draw_cylinders(ax, result.scenario.obstacles)
    faint = np.swapaxes(positions[np.ix_(drawn_steps(len(times)), drawn_drones(n))][..., :2], 0, 1)
    ax.add_collection(LineCollection(faint, colors="0.75", linewidths=0.6, zorder=2))
    goals = result.scenario.goals[every]
    ax.scatter(
        goals[:, 0],
        goals[:, 1],
        s=40,
        marker="*",
        color="gold",
        edgecolor="black",
        linewidth=0.4,
        zorder=3,
    )
    size = 40.0 if n <= 50 else max(2.0, 40.0 * np.sqrt(50.0 / n))
    palette = np.array(ZONE_COLORS)
    dots = ax.scatter(
        positions[0, :, 0],
        positions[0, :, 1],
        s=size,
        c=palette[zones[0]],
        edgecolor="black",
        linewidth=0.3 if n <= 200 else 0.0,
        zorder=4,
    )
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    handles = [
        Line2D(
            [],
            [],
            linestyle="",
            marker="o",
            markerfacecolor=c,
            markeredgecolor="black",
            label=label,
        )
        for c, label in zip(ZONE_COLORS, ZONE_LABELS, strict=True)
    ]
    handles.append(
        Line2D(
            [], [], linestyle="", marker="*", color="gold", markeredgecolor="black", label="goal"
        )
    )
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    heading = ax.set_title("")
    frames = drawn_steps(len(times), max_frames)
    total = recorded(result, "positions").shape[1]
    note = "" if n == total else f" ({n} of {total} drones)"

    def show(step: int) -> None:
        dots.set_offsets(positions[step, :, :2])
        dots.set_facecolor(palette[zones[step]])
        counts = np.bincount(zones[step].astype(np.intp), minlength=3)
        heading.set_text(
            f"{title(result, 'Flight')}{note}\nt = {times[step]:.1f} s — "
            + ", ".join(f"{k} {label}" for k, label in zip(counts, ZONE_LABELS, strict=True))
        )

    # Blitting: the static picture is rendered once; each frame redraws only the dots
    # and the title over it.
    canvas = FigureCanvasAgg(figure)
    show(frames[0])
    canvas.draw()  # lays the figure out with a two-line title
    figure.set_layout_engine("none")
    dots.set_animated(True)
    heading.set_animated(True)
    canvas.draw()
    background = canvas.copy_from_bbox(figure.bbox)

    def rendered(step: int) -> np.ndarray:
        canvas.restore_region(background)
        show(step)
        figure.draw_artist(dots)
        figure.draw_artist(heading)
        return np.asarray(canvas.buffer_rgba())

    with atomic_path(path) as tmp:
        if suffix == ".gif":
            _write_gif(tmp, (rendered(step) for step in frames), fps)
        else:
            _write_mp4(tmp, (rendered(step) for step in frames), fps)
    figure.clear()
    return path
