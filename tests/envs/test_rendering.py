"""render_mode="rgb_array": the top view of a world, drones coloured by zone, the
cylinders to scale."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgb

import fsapio
from fsapio import envs
from fsapio.figures import ZONE_COLORS
from fsapio.obstacles import Cylinder

from .conftest import FAMILY


def _rgb(color: str) -> np.ndarray:
    return np.round(np.array(to_rgb(color)) * 255).astype(int)


def test_parallel_env_frames_show_each_drone_in_its_zone_colour(make_env) -> None:
    env = make_env(render_mode="rgb_array", action="residual", max_steps=300)
    _obs, _ = env.reset(seed=2)
    frames = []
    for step in range(140):
        if step % 35 == 0:
            frame = env.render()
            assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8
            frames.append(frame)
            positions = env._worlds.positions()[0]
            zones = np.argmax(env._worlds.observations()[0][:, env.fields["zone"]], axis=1)
            for (x, y, _), zone in zip(positions, zones, strict=True):
                row, col = env._view.pixel_of(x, y)
                # the dot's centre has its zone's colour (drawn over everything else)
                assert np.abs(frame[row, col].astype(int) - _rgb(ZONE_COLORS[zone])).max() <= 2
        env.step({a: np.zeros(3) for a in env.agents})
    assert len({f.tobytes() for f in frames}) == len(frames)  # the drones moved


def test_cylinders_are_drawn_to_scale() -> None:
    """A 30 m cylinder's grey disc covers π (30 m × pixels per metre)² pixels."""
    scenario = fsapio.Scenario(
        np.array([[-100.0, 0.0, 10.0], [-100.0, 40.0, 10.0]]),
        np.zeros((2, 3)),
        goals=np.array([[100.0, 0.0, 10.0], [100.0, 40.0, 10.0]]),
        obstacles=[Cylinder(0.0, 20.0, 30.0, 50.0)],
    )
    env = envs.parallel_env(scenario, render_mode="rgb_array")
    env.reset(seed=0)
    image = env.render()
    view = env._view
    r0, c0 = view.pixel_of(0.0, 20.0)
    left, right = view.pixel_of(-30.0, 20.0)[1], view.pixel_of(30.0, 20.0)[1]
    pixels_per_metre = (right - left) / 60.0
    grey = np.all(np.abs(image.astype(int) - 153) <= 3, axis=2)
    expected = np.pi * (30.0 * pixels_per_metre) ** 2
    assert grey.sum() == pytest.approx(expected, rel=0.12)
    assert grey[r0, c0]


def test_vector_and_single_envs_render_one_frame_per_world(frame) -> None:
    vec = envs.vector_env(
        "antipodal", 3, scenario_options=FAMILY, safety_model=frame, render_mode="rgb_array"
    )
    vec.reset(seed=0)
    frames = vec.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    assert all(f.shape == (480, 640, 3) for f in frames)
    assert not np.array_equal(frames[0], frames[1])  # two instances, two pictures
    single = envs.FsapioEnv(
        "antipodal", scenario_options=FAMILY, safety_model=frame, render_mode="rgb_array"
    )
    single.reset(seed=0)
    assert np.array_equal(single.render(), frames[0])  # world 0 of seed 0 either way


def test_render_mode_none_and_bad_ones(make_env) -> None:
    env = make_env()
    env.reset(seed=0)
    assert env.render() is None
    with pytest.raises(fsapio.InvalidArgumentError, match="render_mode"):
        make_env(render_mode="human")
    with pytest.raises(fsapio.InvalidArgumentError, match="reset"):
        make_env(render_mode="rgb_array").render()
