"""The figures (fsapio.figures.plots), the animation and the proximity helpers behind them, on
short real runs of the paper scenario."""

from __future__ import annotations

import gc
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

import fsapio
from fsapio import metrics as proximity
from fsapio.figures import plots
from tests.support import proximity_reference as reference

SHORT = {"sim.duration": 20.0}
# Thresholds wide enough that 20 s of the paper scenario has drone and cylinder
# conflicts and drone collisions.
WIDE = {
    **SHORT,
    "metrics.conflict_distance": 40.0,
    "metrics.obstacle_conflict_distance": 400.0,
    "metrics.body_radius": 15.05,  # collisions at 30.1 m: the nearest start pair is 30.14 m apart
    # the paper's field: the default one keeps these wide separations, leaving no
    # conflict or collision for the proximity helpers to find
    "apf.field": "paper",
}


@pytest.fixture(scope="module")
def run() -> fsapio.SimResult:
    return fsapio.simulate(fsapio.Scenario.paper().with_parameters(SHORT), "fsa-pio")


@pytest.fixture(scope="module")
def crowded() -> fsapio.SimResult:
    return fsapio.simulate(fsapio.Scenario.paper().with_parameters(WIDE), "apf")


@pytest.fixture(scope="module")
def comparison() -> fsapio.Comparison:
    scenario = fsapio.Scenario.paper().with_parameters(SHORT)
    return fsapio.compare(scenario, controllers=("apf", "fsa-apf"), runs=2)


@pytest.fixture(scope="module")
def flight_log() -> fsapio.SimResult:
    """A recorded flight scored by evaluate: no obstacles, controller "external"."""
    times = np.arange(0.0, 10.0, 0.5)
    start = np.array([[0.0, 0.0, 50.0], [0.0, 40.0, 50.0], [200.0, 20.0, 50.0]])
    velocity = np.array([[10.0, 0.0, 0.0], [10.0, 0.0, 0.0], [-10.0, 0.0, 0.0]])
    positions = start + times[:, None, None] * velocity
    velocities = np.broadcast_to(velocity, positions.shape).copy()
    scenario = fsapio.Scenario(start, velocity, goals=positions[-1])
    return fsapio.evaluate(scenario, times, positions, velocities)


def png_size(path) -> tuple[int, int]:
    with Image.open(path) as image:
        assert image.format == "PNG"
        return image.size


# ---------------------------------------------------------------- proximity helpers
def test_conflict_and_collision_entries_match_the_metrics(crowded):
    conflicts = proximity.find_conflicts(crowded)
    collisions = proximity.find_collisions(crowded)
    metrics = crowded.metrics
    assert metrics["drone_conflicts"] > 0 and metrics["obstacle_conflicts"] > 0
    # (The collisions these wide bodies used to give were starts overlapping, which no
    # scenario may have now; the run may have none.)
    assert len(conflicts) == metrics["conflicts"]
    assert int(conflicts.with_obstacle.sum()) == metrics["obstacle_conflicts"]
    assert len(collisions) == metrics["collisions"]
    # every entry is below its threshold, at a recorded time
    drone = ~conflicts.with_obstacle
    assert np.all(conflicts.distance[drone] < WIDE["metrics.conflict_distance"])
    assert np.all(conflicts.distance[~drone] < WIDE["metrics.obstacle_conflict_distance"])
    assert np.all(conflicts.drone[drone] < conflicts.other[drone])
    np.testing.assert_array_equal(conflicts.time, crowded.times[conflicts.step])
    pair_mid = 0.5 * (
        crowded.positions[conflicts.step[drone], conflicts.drone[drone]]
        + crowded.positions[conflicts.step[drone], conflicts.other[drone]]
    )
    np.testing.assert_allclose(conflicts.position[drone], pair_mid)
    both = proximity.find_conflicts_and_collisions(crowded)
    for one, alone in zip(both, (conflicts, collisions), strict=True):
        np.testing.assert_array_equal(one.step, alone.step)
        np.testing.assert_array_equal(one.other, alone.other)
        np.testing.assert_array_equal(one.with_obstacle, alone.with_obstacle)


def test_no_conflicts_found_when_the_metrics_count_none(run):
    assert run.metrics["conflicts"] == 0
    assert len(proximity.find_conflicts(run)) == 0


def test_the_references_grid_and_brute_force_find_the_same_pairs(crowded, monkeypatch):
    # The NumPy reference's two paths agree, and the core's entries of a run match them.
    rng = np.random.default_rng(3)
    positions = rng.uniform(0.0, 120.0, (6, 90, 3))
    brute = reference.close_pairs(positions, 12.0)
    expected_min = reference.min_separation_per_step(positions)
    expected_events = reference.find_conflicts(crowded)
    monkeypatch.setattr(reference, "BRUTE_FORCE_MAX_DRONES", 0)
    grid = reference.close_pairs(positions, 12.0)
    assert len(brute[0]) > 0
    for a, b in zip(brute, grid, strict=True):
        np.testing.assert_allclose(a, b)
    np.testing.assert_allclose(reference.min_separation_per_step(positions), expected_min)
    events = reference.find_conflicts(crowded)
    np.testing.assert_array_equal(events.step, expected_events.step)
    np.testing.assert_array_equal(events.other, expected_events.other)
    core = proximity.find_conflicts(crowded)
    for name in ("step", "drone", "other", "with_obstacle"):
        np.testing.assert_array_equal(getattr(core, name), getattr(events, name))
    np.testing.assert_allclose(core.distance, events.distance, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(core.position, events.position)


def test_min_separation_and_clearance_agree_with_the_run(run):
    separation = proximity.min_separation_per_step(run.positions)
    clearance = proximity.min_clearance_per_step(run.positions, run.scenario.obstacles)
    assert separation.shape == clearance.shape == run.times.shape
    assert separation.min() == pytest.approx(run.metrics["min_separation"], rel=1e-9)
    # the metric only sees cylinders within R = 300 m (and reports R otherwise)
    radius = run.scenario.parameters()["safety.perception_radius"]
    assert min(clearance.min(), radius) == pytest.approx(run.metrics["min_obstacle_clearance"])


def test_cylinder_clearance_is_signed():
    cylinder = fsapio.Cylinder(0.0, 0.0, 10.0, 50.0)
    points = np.array([[20.0, 0, 25], [0, 0, 25], [8, 0, 25], [0, 0, 60], [13, 0, 54]])
    np.testing.assert_allclose(
        proximity.cylinder_clearance(points, [cylinder])[:, 0], [10.0, -10.0, -2.0, 10.0, 5.0]
    )


# ---------------------------------------------------------------- axes-level functions
@pytest.mark.parametrize(
    "draw",
    [plots.plot_top_view, plots.plot_scores, plots.plot_zone_timeline, plots.plot_separation],
)
def test_axes_functions_draw_on_a_given_axes_or_a_new_one(run, draw):
    figure = Figure()
    ax = figure.add_subplot()
    assert draw(run, ax=ax) is ax
    assert ax.get_xlabel().endswith("(s)") or ax.get_xlabel() == "x (m)"
    assert "paper" in ax.get_title() and "fsa-pio" in ax.get_title()
    assert ax.get_legend() is not None
    new = draw(run)
    assert new.figure is not figure
    plt.close(new.figure)


def test_plot_3d_needs_a_3d_axes(run):
    figure = Figure()
    ax = figure.add_subplot(projection="3d")
    assert plots.plot_3d(run, ax=ax) is ax
    assert ax.get_zlabel().startswith("z (m")
    with pytest.raises(TypeError, match="3-D Axes"):
        plots.plot_3d(run, ax=Figure().add_subplot())


def test_top_view_marks_the_conflicts(crowded):
    ax = plots.plot_top_view(crowded, ax=Figure().add_subplot())
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert f"conflict entry ({int(crowded.metrics['conflicts'])})" in labels
    assert f"collision entry ({int(crowded.metrics['collisions'])})" in labels
    assert ax.get_aspect() == 1.0


def test_plot_comparison_has_one_panel_per_metric(comparison):
    figure = plots.plot_comparison(comparison, metrics=["conflicts", "safety_score"])
    assert len(figure.axes) == 2
    assert [a.get_title() for a in figure.axes] == ["Conflicts (count)", "Safety score (0-1)"]
    plt.close(figure)
    figure = plots.plot_comparison(comparison, figure=Figure())
    assert len(figure.axes) == len(fsapio.TABLE3_METRICS)


@pytest.mark.parametrize(
    ("metrics", "error", "match"),
    [
        (["no_such_metric"], ValueError, "unknown metrics"),
        ([], ValueError, "at least one"),
        ("conflicts", TypeError, "sequence of metric names"),
    ],
)
def test_plot_comparison_rejects_bad_metrics(comparison, metrics, error, match):
    with pytest.raises(error, match=match):
        plots.plot_comparison(comparison, metrics=metrics, figure=Figure())


# ---------------------------------------------------------------- files
def test_save_run_figures_writes_five_pngs_of_the_documented_size(run, tmp_path):
    open_before = plt.get_fignums()
    paths = plots.save_run_figures(run, tmp_path / "figs")
    assert [p.name for p in paths] == [
        "top_view.png",
        "view_3d.png",
        "scores.png",
        "zones.png",
        "separation.png",
    ]
    width, height = plots.top_view_size(run)
    dpi = plots.FIGURE_DPI
    assert png_size(paths[0]) == (round(width * dpi), round(height * dpi))
    assert png_size(paths[1]) == (9 * dpi, 6 * dpi)
    for path in paths[2:]:
        assert png_size(path) == (9 * dpi, round(4.5 * dpi))
    assert plt.get_fignums() == open_before  # nothing left open
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == sorted(p.name for p in paths)


def test_saving_in_a_loop_keeps_no_figure_alive(run, tmp_path):
    def live_figures() -> int:
        gc.collect()
        return sum(isinstance(o, Figure) for o in gc.get_objects())

    plots.save_score_figures(run, tmp_path)
    before = live_figures()
    for _ in range(3):
        plots.save_score_figures(run, tmp_path)
    assert live_figures() == before


def test_save_run_figures_as_svg(run, tmp_path):
    paths = plots.save_run_figures(run, tmp_path, fmt="svg")
    assert [p.suffix for p in paths] == [".svg"] * 5
    for path in paths:
        assert ET.parse(path).getroot().tag.endswith("svg")


def test_save_score_figures_on_a_flight_log(flight_log, tmp_path):
    assert flight_log.controller == "external" and not flight_log.scenario.obstacles
    paths = plots.save_score_figures(flight_log, str(tmp_path))
    assert [p.name for p in paths] == ["scores.png", "zones.png", "separation.png"]
    assert all(png_size(p) == (900, 450) for p in paths)


def test_save_comparison_figure(comparison, tmp_path):
    path = plots.save_comparison_figure(comparison, tmp_path / "comparison.png")
    assert png_size(path) == (1240, 810)  # 4 × 3 panels of 3.1 × 2.4 in, 0.9 in title
    svg = plots.save_comparison_figure(comparison, tmp_path / "comparison.svg")
    assert ET.parse(svg).getroot().tag.endswith("svg")
    with pytest.raises(ValueError, match=r"path must end in \.png or \.svg"):
        plots.save_comparison_figure(comparison, tmp_path / "comparison.jpg")
    with pytest.raises(TypeError, match=r"comparison must be a fsapio\.Comparison"):
        plots.save_comparison_figure({"apf": {}}, tmp_path / "c.png")


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"fmt": "jpg"}, ValueError, "fmt must be one of 'png', 'svg'; got 'jpg'"),
        ({"fmt": 3}, TypeError, "fmt must be a str"),
        ({"out_dir": 5}, TypeError, "out_dir must be a str or os.PathLike"),
        ({"result": "run.npz"}, TypeError, "result must be a fsapio.SimResult"),
    ],
)
def test_save_functions_reject_bad_arguments(run, tmp_path, kwargs, error, match):
    arguments = {"result": run, "out_dir": tmp_path, "fmt": "png", **kwargs}
    for save in (plots.save_run_figures, plots.save_score_figures):
        with pytest.raises(error, match=match):
            save(**arguments)
    assert list(tmp_path.iterdir()) == []


def test_axes_functions_reject_bad_arguments(run):
    with pytest.raises(TypeError, match=r"result must be a fsapio\.SimResult"):
        plots.plot_scores(None)
    with pytest.raises(TypeError, match="ax must be a matplotlib Axes"):
        plots.plot_top_view(run, ax="left")


# ---------------------------------------------------------------- animation
def test_animate_writes_a_multi_frame_gif(run, tmp_path):
    path = plots.animate(run, tmp_path / "flight.gif", fps=10, max_frames=6)
    with Image.open(path) as gif:
        assert gif.format == "GIF" and gif.is_animated
        assert gif.n_frames == 6
        assert gif.info["duration"] == 100
    assert [p.name for p in tmp_path.iterdir()] == ["flight.gif"]


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"path": "flight.avi"}, ValueError, r"path must end in \.gif or \.mp4"),
        ({"path": 3}, TypeError, "path must be a str or os.PathLike"),
        ({"fps": 0}, ValueError, "fps must be > 0"),
        ({"fps": "fast"}, TypeError, "fps must be a number"),
        ({"max_frames": 2.5}, TypeError, "max_frames must be an int"),
        ({"max_frames": 0}, ValueError, "max_frames must be > 0"),
    ],
)
def test_animate_rejects_bad_arguments(run, tmp_path, kwargs, error, match):
    arguments = {"path": "flight.gif", **kwargs}
    if isinstance(arguments["path"], str):
        arguments["path"] = tmp_path / arguments["path"]
    with pytest.raises(error, match=match):
        plots.animate(run, **arguments)


def test_mp4_without_ffmpeg_is_a_clear_error(run, tmp_path, monkeypatch):
    monkeypatch.setattr("fsapio.figures.animation.shutil.which", lambda name: None)
    with pytest.raises(ValueError, match="needs ffmpeg on PATH"):
        plots.animate(run, tmp_path / "flight.mp4")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- scale
def test_a_large_swarm_is_thinned_and_quick(run, tmp_path):
    n, steps = 3000, 30
    rng = np.random.default_rng(0)
    start = np.stack([rng.uniform(0, 3000, n), rng.uniform(0, 3000, n), np.full(n, 50.0)], 1)
    velocity = np.tile([5.0, 0.0, 0.0], (n, 1))
    times = np.arange(steps) * 1.0
    positions = start + times[:, None, None] * velocity
    # 1 cm bodies: 3 000 uniform starts would otherwise overlap (no scenario may)
    scenario = fsapio.Scenario(
        start, velocity, goals=positions[-1], parameters={"metrics.body_radius": 0.01}
    )
    arrays = {
        "times": times,
        "positions": positions,
        "velocities": np.broadcast_to(velocity, positions.shape),
        "scores": rng.uniform(0, 1, (steps, n)),
        "zones": rng.integers(0, 3, (steps, n)).astype(np.int8),
        "indicators": np.zeros((steps, n, 8)),
    }
    big = fsapio.SimResult(arrays, {}, run.safety_model, scenario, "external", 0, 1)
    ax = plots.plot_top_view(big, ax=Figure().add_subplot())
    assert f"({plots.MAX_DRAWN_DRONES} of {n} drones drawn)" in ax.get_title()
    assert len(plots.save_run_figures(big, tmp_path)) == 5
    separation = proximity.min_separation_per_step(positions)
    nearest = min(
        np.min(np.linalg.norm(start[i + 1 :] - start[i], axis=1)) for i in range(0, n - 1)
    )
    np.testing.assert_allclose(separation, nearest)  # a rigid translation
