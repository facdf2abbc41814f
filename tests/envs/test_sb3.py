"""Stable-Baselines3: the VecEnv adapter's slots (tests/envs/sb3_slots.py) and PPO
trained end to end through both documented routes by examples/train_ppo.py (marker
``rl``). Skipped without torch and stable-baselines3 (``pip install -r
requirements-rl.txt``); both run in subprocesses, so that torch never loads into the
test process."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

if (
    importlib.util.find_spec("torch") is None
    or importlib.util.find_spec("stable_baselines3") is None
):
    pytest.skip("needs torch and stable-baselines3 (requirements-rl.txt)", allow_module_level=True)

HERE = Path(__file__).resolve().parent
EXAMPLE = HERE.parents[1] / "examples" / "train_ppo.py"


def test_slots_follow_sb3_conventions() -> None:
    out = subprocess.run(
        [sys.executable, str(HERE / "sb3_slots.py")],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


@pytest.mark.rl
@pytest.mark.parametrize("route", ["sb3", "supersuit"])
def test_ppo_trains_10000_agent_steps_through_the_documented_route(route) -> None:
    if route == "supersuit" and importlib.util.find_spec("supersuit") is None:
        pytest.skip("needs supersuit")
    out = subprocess.run(
        [sys.executable, str(EXAMPLE), "--route", route, "--steps", "10000", "--json"],
        capture_output=True,
        text=True,
        timeout=1200,
        check=True,
    )
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["route"] == route
    assert result["timesteps"] >= 10_000
    assert result["agent_steps"] >= 10_000  # drone-steps the policy flew, black slots not counted
    assert np.isfinite(result["mean_return_before"]) and np.isfinite(result["mean_return_after"])
    print(result)
