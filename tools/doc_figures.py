"""The figures of the method, zones, scenario-file, learning-environment and benchmark
pages, drawn from the library itself (and, for the benchmarks, from the numbers
``make bench`` wrote into ``benchmarks/RESULTS.md``). Run by hand or by
``make docs-figures``, never by the tests:

    python tools/doc_figures.py [--out docs/figures]

Writes ``method_score_zones.png``, ``zones_danger.png``, ``scenarios.png``,
``envs_frames.png`` and ``benchmarks.png`` (palette PNGs, each well under 150 KB), then
prints each file's size and the time taken. Everything is seeded: a rerun on the same
build draws the same pictures.
"""

from __future__ import annotations

import argparse
import io
import re
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from PIL import Image

import fsapio
from fsapio import envs
from fsapio.figures import ZONE_COLORS, ZONE_LABELS, plot_scores, plot_zone_timeline

ROOT = Path(__file__).resolve().parents[1]
DPI = 100
MAX_BYTES = 150_000


def save(figure: Figure, path: Path) -> Path:
    """Writes ``figure`` as a 256-colour palette PNG (a quarter of matplotlib's RGBA
    size for these flat-coloured plots) and checks its size."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI)
    plt.close(figure)
    buffer.seek(0)
    image = Image.open(buffer).convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT)
    image.save(path, optimize=True)
    size = path.stat().st_size
    if size > MAX_BYTES:
        raise SystemExit(f"{path}: {size} bytes, over the {MAX_BYTES}-byte budget")
    return path


def draw_cylinders(ax: plt.Axes, scenario: fsapio.Scenario) -> None:
    for cylinder in scenario.obstacles:
        ax.add_patch(
            Circle((cylinder.center_x, cylinder.center_y), cylinder.radius, color="0.6", zorder=1)
        )


def method_score_zones(out: Path) -> Path:
    """The paper scenario under fsa-pio, Monte-Carlo instance 1, in the frame
    ``fsapio.simulate`` picks by default (the title names it):
    where each drone was in each zone (top view), its score against time over the zone
    bands, and the zone timeline."""
    result = fsapio.simulate(fsapio.Scenario.paper(seed=1), controller="fsa-pio", seed=1)
    figure_title = f"paper scenario, instance 1, fsa-pio, frame {result.frame!r}"
    figure = plt.figure(figsize=(12, 7.2))
    grid = figure.add_gridspec(2, 2, height_ratios=(1, 1.25))
    top = figure.add_subplot(grid[0, :])
    draw_cylinders(top, result.scenario)
    steps = np.arange(0, len(result.times), 5)
    positions, zones = result.positions[steps], result.zones[steps]
    for code in (0, 1, 2):
        mask = zones == code
        share = 100 * (result.zones == code).mean()
        top.scatter(
            positions[..., 0][mask],
            positions[..., 1][mask],
            s=3 if code == 0 else 8,
            color=ZONE_COLORS[code],
            label=f"{ZONE_LABELS[code]}: {share:.1f}% of drone-steps",
            zorder=2 + code,
        )
    top.set_aspect("equal")
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title("Where each drone was in each zone (every 5th step; grey: the cylinders)")
    top.legend(loc="upper right", fontsize=8, markerscale=2)
    plot_scores(result, ax=figure.add_subplot(grid[1, 0]))
    plot_zone_timeline(result, ax=figure.add_subplot(grid[1, 1]))
    figure.suptitle(figure_title)
    figure.tight_layout()
    return save(figure, out / "method_score_zones.png")


def zones_danger(out: Path) -> Path:
    """What the zones mean (docs/method.md §2a): the frozen frame's score of danger and
    other drone-steps on plain-APF Monte-Carlo runs of the paper scenario (seeds 1–10),
    in the frame ``fsapio.assess_frame`` tests by default (``fsapio.default_frame`` of
    the nominal geometry, ``perturbation=0``; its name is in the title): the same
    numbers as that test. Plain APF is the paper's literal field (``apf.field =
    "paper"``), the flight every frame is calibrated and tested on."""
    nominal = fsapio.Scenario.paper(perturbation=0.0)
    frame = fsapio.default_frame(nominal)
    theta1 = float(nominal.parameters()["safety.theta1"])
    theta2 = float(nominal.parameters()["safety.theta2"])
    danger_scores, other_scores = [], []
    for seed in range(1, 11):
        scenario = fsapio.Scenario.paper(seed=seed).with_parameters({"apf.field": "paper"})
        result = fsapio.simulate(scenario, controller="apf", safety_model=frame)
        danger = fsapio.danger_labels(scenario, result.times, result.positions)
        danger_scores.append(result.scores[danger])
        other_scores.append(result.scores[~danger])
    danger_all, other_all = np.concatenate(danger_scores), np.concatenate(other_scores)
    if danger_all.size == 0:
        raise SystemExit("zones_danger: no danger drone-step to draw")
    recall = float((danger_all >= theta2).mean())
    share = float((np.concatenate([danger_all, other_all]) >= theta2).mean())
    figure, ax = plt.subplots(figsize=(9, 4.2))
    bins = np.linspace(0, 1, 51)
    ax.hist(other_all, bins=bins, color="0.55", label=f"other drone-steps ({other_all.size})")
    ax.hist(
        danger_all,
        bins=bins,
        color=ZONE_COLORS[2],
        alpha=0.8,
        label=f"danger drone-steps ({danger_all.size}): "
        f"in conflict within {fsapio.DANGER_HORIZON:g} s",
    )
    ax.set_yscale("log")
    for theta, name in ((theta1, "θ1"), (theta2, "θ2")):
        ax.axvline(theta, color="k", linestyle="--", linewidth=1)
        ax.annotate(
            f" {name} = {theta:g}",
            (theta, 1),
            xycoords=("data", "axes fraction"),
            va="top",
            fontsize=9,
        )
    ax.set_xlabel("safety score in the frozen frame (0 safest, 1 riskiest)")
    ax.set_ylabel("drone-steps (log)")
    ax.set_title(
        f"plain APF, paper scenario, seeds 1–10, frame {frame.name!r}:\n"
        f"the high-risk zone (≥ θ2) holds {100 * recall:.1f}% of the danger drone-steps "
        f"and {100 * share:.1f}% of all",
        fontsize=10,
    )
    ax.legend(fontsize=8, loc="upper center")
    figure.tight_layout()
    return save(figure, out / "zones_danger.png")


def scenarios(out: Path) -> Path:
    """Top views of the built-in scenarios with their default options: starts, goals
    (each drone's final target), the straight line between them, and the cylinders;
    the long scenarios get whole rows, at equal aspect everywhere."""
    layout = {
        "paper": (0, slice(None)),
        "crossing": (1, 0),
        "corridor": (1, 1),
        "antipodal": (2, 0),
        "forest": (2, 1),
    }
    names = [name for name in fsapio.SCENARIO_NAMES if name in layout]
    figure = plt.figure(figsize=(12, 10))
    grid = figure.add_gridspec(3, 2, height_ratios=(0.6, 0.8, 1.5))
    for name in names:
        row, column = layout[name]
        ax = figure.add_subplot(grid[row, column])
        scenario = fsapio.Scenario.named(name)
        draw_cylinders(ax, scenario)
        start, goal = scenario.positions, scenario.goals
        for a, b in zip(start, goal, strict=True):
            ax.plot([a[0], b[0]], [a[1], b[1]], color="tab:blue", linewidth=0.6, alpha=0.5)
        ax.scatter(start[:, 0], start[:, 1], s=12, color="tab:blue", label="start", zorder=3)
        ax.scatter(
            goal[:, 0], goal[:, 1], s=30, marker="*", color="tab:purple", label="goal", zorder=3
        )
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(
            f"{name}: {scenario.n_drones} drones, {len(scenario.obstacles)} cylinders",
            fontsize=10,
        )
        ax.set_xlabel("x (m)", fontsize=8)
        ax.set_ylabel("y (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        if name == "paper":
            ax.legend(fontsize=8, loc="upper right")
    figure.suptitle("The built-in scenarios (default options, seed 0), seen from above")
    figure.tight_layout()
    return save(figure, out / "scenarios.png")


def envs_frames(out: Path) -> Path:
    """Three ``render_mode="rgb_array"`` frames of one episode of the PettingZoo env:
    twelve antipodal drones flown by fsa-apf (residual mode, zero residual) through the
    CBF shield, at the start, at the step with the most drones out of the safe zone,
    and after it."""
    env = envs.parallel_env(
        "antipodal",
        scenario_options={"n": 12, "radius": 100.0, "noise": 1.0},
        action="residual",
        shield="cbf",
        render_mode="rgb_array",
    )
    observations, _ = env.reset(seed=0)
    zone = env.fields["zone"]
    frames = [(0, env.render())]
    best, best_frame, step = -1, None, 0
    later = None
    while env.agents:
        rows = np.stack([observations[a] for a in env.agents])
        unsafe = int((np.argmax(rows[:, zone], axis=1) > 0).sum())
        if unsafe > best:
            best, best_frame, best_step = unsafe, env.render(), step
        if best_frame is not None and step == best_step + 60:
            later = (step, env.render())
        observations, *_ = env.step({a: np.zeros(3) for a in env.agents})
        step += 1
    env.close()
    if best_frame is None or best <= 0:
        raise SystemExit("envs_frames: no drone left the safe zone")
    frames.append((best_step, best_frame))
    if later is not None:
        frames.append(later)
    figure, axes = plt.subplots(1, len(frames), figsize=(5.5 * len(frames), 5.6))
    for ax, (index, frame) in zip(axes, frames, strict=True):
        ax.imshow(frame)
        ax.set_axis_off()
        ax.set_title(f"step {index}", fontsize=10)
    figure.suptitle(
        'fsapio.envs.parallel_env("antipodal", render_mode="rgb_array"): env.render() '
        f"at three steps ({best} of 12 drones out of the safe zone in the middle one)",
        fontsize=10,
    )
    figure.tight_layout()
    return save(figure, out / "envs_frames.png")


def _table(text: str, header: str) -> list[list[str]]:
    """The whitespace-separated rows after ``header`` in ``text``, up to a blank or
    non-numeric line."""
    start = text.index(header)
    rows = []
    for line in text[start:].splitlines()[1:]:
        parts = line.split()
        if not parts or not re.fullmatch(r"[0-9.e+]+", parts[0]):
            if rows:
                break
            continue
        rows.append(parts)
    return rows


def benchmarks(out: Path) -> Path:
    """Two tables of ``benchmarks/RESULTS.md`` drawn: the indicators and PCA score of a
    snapshot (fsapio vs the NumPy reference) and one simulator step of the antipodal
    swarm per controller, both against the swarm size."""
    text = (ROOT / "benchmarks" / "RESULTS.md").read_text(encoding="utf-8")
    # rows "N  wall (cpu)  wall (cpu)  ratio ...": the first five numbers of each
    safety = [
        [float(x) for x in re.findall(r"\d+(?:\.\d+)?", " ".join(r))[:5]]
        for r in _table(text, "fsapio ms (cpu)")
    ]
    n = np.array([r[0] for r in safety])
    fsapio_ms = np.array([r[1] for r in safety])
    numpy_ms = np.array([r[3] for r in safety])
    simulator = _table(text, "N controller    ms/step")
    figure, (left, right) = plt.subplots(1, 2, figsize=(12, 4.4))
    left.loglog(n, fsapio_ms, "o-", label="fsapio (Rust)")
    left.loglog(n, numpy_ms, "s--", label="NumPy reference")
    for x, a, b in zip(n, fsapio_ms, numpy_ms, strict=True):
        left.annotate(f"{b / a:.0f}×", (x, np.sqrt(a * b)), ha="center", fontsize=8)
    left.set_xlabel("drones N")
    left.set_ylabel("ms per snapshot (best of the repeats)")
    left.set_title("Indicators + PCA score of one snapshot", fontsize=10)
    left.legend(fontsize=8)
    controllers = sorted({r[1] for r in simulator}, key=[r[1] for r in simulator].index)
    for controller in controllers:
        rows = [r for r in simulator if r[1] == controller]
        right.loglog(
            [float(r[0]) for r in rows],
            [float(r[2]) for r in rows],
            "o-",
            label=controller,
            markersize=4,
        )
    right.set_xlabel("drones N")
    right.set_ylabel("ms per step (frame given)")
    right.set_title("One simulator step of the antipodal swarm", fontsize=10)
    right.legend(fontsize=8, ncol=2)
    machine = re.search(r"^machine: (.*)$", text, re.MULTILINE)
    figure.suptitle(
        "benchmarks/RESULTS.md (make bench"
        + (f"; {machine.group(1).split(',')[-1].strip()}" if machine else "")
        + ", a shared machine: compare within a panel)",
        fontsize=10,
    )
    figure.tight_layout()
    return save(figure, out / "benchmarks.png")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    for draw in (method_score_zones, zones_danger, scenarios, envs_frames, benchmarks):
        began = time.perf_counter()
        path = draw(args.out)
        print(f"{path}: {path.stat().st_size / 1000:.0f} KB, {time.perf_counter() - began:.1f} s")
    print(f"all figures: {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
