"""The environments by name: Gymnasium's make / make_vec and the PettingZoo-style
modules, checked with Gymnasium's and PettingZoo's own test functions."""

from __future__ import annotations

import importlib
import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import fsapio
from fsapio import envs

from .conftest import FAMILY

with warnings.catch_warnings():
    # pettingzoo.test imports its classic envs through their deprecated creation API.
    warnings.simplefilter("ignore", DeprecationWarning)
    from pettingzoo.test import api_test, parallel_api_test


def test_every_builtin_scenario_has_an_id() -> None:
    for name in fsapio.SCENARIO_NAMES:
        spec = gymnasium.spec(f"fsapio/{name}-v0")
        assert spec.kwargs == {"scenario": name}
        assert spec.vector_entry_point == "fsapio.envs.vector:FsapioVectorEnv"
    envs.register_envs()  # a second registration changes nothing (and does not warn)


def test_make_vec_is_the_native_vector_env(frame) -> None:
    vec = gymnasium.make_vec(
        "fsapio/antipodal-v0", num_envs=3, scenario_options=FAMILY, safety_model=frame
    )
    assert isinstance(vec, envs.FsapioVectorEnv)
    assert vec.metadata["autoreset_mode"] is AutoresetMode.NEXT_STEP
    assert vec.spec is not None and vec.spec.id == "fsapio/antipodal-v0"
    same = gymnasium.make_vec(
        "fsapio/antipodal-v0",
        num_envs=2,
        scenario_options=FAMILY,
        safety_model=frame,
        autoreset_mode=AutoresetMode.SAME_STEP,
    )
    assert same.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    obs, _ = vec.reset(seed=0)
    assert obs.shape[:2] == (3, 6)


def test_sync_make_vec_of_single_envs_matches_the_native_one(frame) -> None:
    options = {"scenario_options": FAMILY, "safety_model": frame, "max_steps": 30}
    native = gymnasium.make_vec("fsapio/antipodal-v0", num_envs=2, **options)
    sync = gymnasium.make_vec(
        "fsapio/antipodal-v0", num_envs=2, vectorization_mode="sync", **options
    )
    assert isinstance(sync, SyncVectorEnv)
    a, _ = native.reset(seed=4)
    b, _ = sync.reset(seed=4)
    assert np.array_equal(a, b)
    rng = np.random.default_rng(0)
    for _ in range(30):  # up to the truncation at 30
        actions = rng.uniform(-2, 2, size=(2, 6, 3))
        x, y = native.step(actions), sync.step(actions)
        assert np.array_equal(x[0], y[0])
        np.testing.assert_allclose(x[1], y[1], rtol=1e-12)
        assert np.array_equal(x[2], y[2]) and np.array_equal(x[3], y[3])
    assert x[3].all()
    # the next step resets both (next-step autoreset): no reward, nothing done; the new
    # episodes' seeds come from each one's own generator, so they need not agree
    for x in (native.step(actions), sync.step(actions)):
        assert not x[1].any() and not x[2].any() and not x[3].any()


# Gymnasium's checker says an infinite Box bound is "probably too" low or high: the
# unbounded fields are unbounded on purpose (fsapio.envs.observations).
@pytest.mark.filterwarnings("ignore:.*Box observation space (minimum|maximum) value is")
def test_make_single_env_passes_gymnasium_check_env(frame) -> None:
    env = gymnasium.make(
        "fsapio/antipodal-v0", scenario_options=FAMILY, safety_model=frame, max_steps=40
    )
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=1)
    assert obs.shape == env.observation_space.shape == (6, env.unwrapped.fields["indicators"].stop)
    terminated = truncated = False
    steps = 0
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        steps += 1
        assert isinstance(reward, float) and info["drone_rewards"].shape == (6,)
    assert truncated and steps == 40
    with pytest.raises(fsapio.InvalidArgumentError, match="call reset"):
        env.unwrapped.step(np.zeros((6, 3)))
    with pytest.raises(fsapio.ShapeError, match=r"action has shape \(3,\)"):
        env.reset(seed=2)
        env.unwrapped.step(np.zeros(3))


def test_module_id_form_imports_fsapio_itself() -> None:
    code = (
        "import gymnasium, sys\n"
        "assert 'fsapio' not in sys.modules\n"
        "v = gymnasium.make_vec('fsapio.envs:fsapio/antipodal-v0', num_envs=2,\n"
        "                       scenario_options={'n': 3, 'radius': 30.0})\n"
        "print(type(v).__name__, v.reset(seed=0)[0].shape)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True
    )
    # M = 9: the eight indicators and closest_approach (the default safety.columns)
    assert out.stdout.split() == ["FsapioVectorEnv", "(2,", "3,", f"{14 + 7 * 4 + 9})"]


@pytest.mark.parametrize("name", fsapio.SCENARIO_NAMES)
def test_pettingzoo_style_modules(name) -> None:
    module = importlib.import_module(f"fsapio.envs.{name}_v0")
    env = module.parallel_env(max_steps=3)
    assert isinstance(env, envs.FsapioParallelEnv)
    assert env.family.name == name


@pytest.mark.filterwarnings("ignore:Agent's (minimum|maximum) observation space value is")
def test_the_aec_env_passes_pettingzoo_api_test(frame) -> None:
    from fsapio.envs import antipodal_v0

    env = antipodal_v0.env(scenario_options=FAMILY, safety_model=frame, max_steps=40)
    api_test(env, num_cycles=60)
    parallel_api_test(
        antipodal_v0.parallel_env(scenario_options=FAMILY, safety_model=frame, max_steps=40),
        num_cycles=60,
    )
