"""A time step so small that a flight would take more than ``SIZE_LIMITS["steps"]``
steps (or a calibration flight more than its drone-step limit) is refused naming
``sim.dt`` (or ``sim.duration``) by every entry — the scenario, ``simulate``,
``Simulation``, ``compare``, a sweep, a scenario file and ``fsapio run`` — before
anything allocates or flies: an error of the library's tree, never an abort or a run
without end."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import fsapio

REFUSED = (
    r"^sim\.dt: a flight of sim\.duration = 200 s at sim\.dt = 1e-300 s takes .* "
    r"beyond the limit of 10000000 steps"
)


def test_the_limits_are_published_with_the_others() -> None:
    assert fsapio.SIZE_LIMITS["steps"] == 10_000_000
    assert fsapio.SIZE_LIMITS["calibration_drone_steps"] == 100_000_000


@pytest.mark.parametrize("dt", [1e-300, 5e-324, 1e-6])
def test_with_parameters_refuses_a_tiny_step_naming_it(dt: float) -> None:
    with pytest.raises(fsapio.TooLargeError, match=r"^sim\.dt: a flight of sim\.duration = 200 s"):
        fsapio.Scenario.paper().with_parameters({"sim.dt": dt})


def test_at_the_limit_a_scenario_is_accepted() -> None:
    s = fsapio.Scenario.paper().with_parameters({"sim.dt": 1e-3, "sim.duration": 10_000.0})
    assert s.parameters()["sim.dt"] == 1e-3


def test_compare_refuses_a_tiny_step_given_as_a_parameter() -> None:
    with pytest.raises(fsapio.TooLargeError, match=REFUSED):
        fsapio.compare("paper", ["apf"], runs=2, parameters={"sim.dt": 1e-300})


def test_a_calibration_beyond_its_drone_steps_is_refused_with_the_number() -> None:
    # 11 drones × 9 990 000 steps: each within its own limit, the product beyond 1e8
    big = fsapio.Scenario.antipodal(11, 400.0).with_parameters(
        {"sim.dt": 1e-4, "sim.duration": 999.0}
    )
    numbers = (
        r"^sim\.duration: calibrating the frame would fly 11 drones × 9990000 steps "
        r"= 109890000 drone-steps"
    )
    with pytest.raises(fsapio.TooLargeError, match=numbers):
        fsapio.Simulation(big, "apf")
    with pytest.raises(fsapio.TooLargeError, match="pass a frame"):
        fsapio.simulate(big, "apf", record=())
    with pytest.raises(fsapio.TooLargeError, match=numbers):
        fsapio.runs.calibrated_frame(big)


def test_a_scenario_file_with_a_tiny_step_is_refused_with_the_key(tmp_path: Path) -> None:
    path = tmp_path / "tiny.toml"
    path.write_text(
        'format = 1\nname = "tiny"\n[sim]\ndt = 1e-300\n'
        "[[drones]]\nposition = [0, 0, 50]\ngoal = [100, 0, 50]\n"
    )
    with pytest.raises(fsapio.ConfigError, match=r"tiny\.toml: sim\.dt: a flight"):
        fsapio.Scenario.load(path)
    done = subprocess.run(
        [sys.executable, "-m", "fsapio", "run", str(path), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode not in (0, 134, -6), done
    assert "sim.dt" in done.stderr and "Traceback" not in done.stderr, done.stderr


def test_a_sweep_over_a_tiny_step_is_refused_before_any_run(tmp_path: Path) -> None:
    spec = {
        "scenario": "paper",
        "controllers": ["apf"],
        "seeds": 1,
        "grid": {"sim.dt": [0.05, 1e-300]},
    }
    with pytest.raises(fsapio.ConfigError, match=r"grid\.sim\.dt\[1\]: a flight"):
        fsapio.sweep(spec, out=tmp_path / "s")
    assert not (tmp_path / "s" / "runs.parquet").exists()


def test_the_recording_estimate_never_wraps() -> None:
    s = fsapio.Scenario.paper().with_parameters({"sim.dt": 1e-3, "sim.duration": 10_000.0})
    assert fsapio.recording_bytes(s, record_every=1) > 10_000_000 * 8
    assert fsapio.recording_bytes(s, record_every=2**63) > 0
