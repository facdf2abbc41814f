"""Counts that size native memory are refused before anything is allocated, with a
``TooLargeError`` (a ``ValueError``) naming the argument, its value and the limit of
``fsapio.SIZE_LIMITS``; a recording the system cannot hold is a ``MemoryError`` naming
``max_recording_bytes`` — never an abort. Each case runs in a subprocess whose address
space is capped at 1.5 GB: before the fix every one aborted (SIGABRT, status -6) or
grew until the kernel killed it."""

from __future__ import annotations

import pytest

import fsapio
from tests.contracts.test_hostile import in_subprocess

OPTIMISER = "fun = lambda x: float((x ** 2).sum()); x0 = np.zeros(3)\n"
DENSE = "p = np.random.default_rng(0).uniform(0.0, 100.0, (20000, 3))\n"

CASES = {
    "antipodal-n": ("fsapio.Scenario.antipodal(n=10**9)", "TooLargeError", "n = 1000000000"),
    "crossing-n": ("fsapio.Scenario.crossing(n=10**9)", "TooLargeError", "n = 1000000000"),
    "forest-n": ("fsapio.Scenario.forest(n=10**9)", "TooLargeError", "n = 1000000000"),
    "forest-obstacles": (
        "fsapio.Scenario.forest(n=5, n_obstacles=10**9)",
        "TooLargeError",
        "n_obstacles = 1000000000",
    ),
    "corridor-n": ("fsapio.Scenario.corridor(n=10**9)", "TooLargeError", "n = 1000000000"),
    "pio-map-compass": (
        OPTIMISER + "fsapio.pio_minimize(fun, x0, map_compass_iters=10**10)",
        "TooLargeError",
        "map_compass_iters = 10000000000",
    ),
    "pio-landmark": (
        OPTIMISER + "fsapio.pio_minimize(fun, x0, landmark_iters=10**12)",
        "TooLargeError",
        "landmark_iters = 1000000000000",
    ),
    "pio-population": (
        OPTIMISER + "fsapio.pio_minimize(fun, x0, population=10**12)",
        "TooLargeError",
        "population = 1000000000000",
    ),
    "pso-iters": (
        OPTIMISER + "fsapio.pso_minimize(fun, x0, iters=10**12)",
        "TooLargeError",
        "iters = 1000000000000",
    ),
    "pso-swarm": (
        "fun = lambda x: 0.0; x0 = np.zeros(1000)\nfsapio.pso_minimize(fun, x0, population=10**6)",
        "TooLargeError",
        "floats in the swarm",
    ),
    # 20 000 drones in a 100 m box: every pair within R, 4e8 neighbour entries (14 GB)
    "indicators-dense": (
        DENSE + "fsapio.indicators(p, np.zeros_like(p))",
        "TooLargeError",
        "positions: 20000 drones have 399980000 neighbours in all within perception_radius "
        "= 300 m (neighbour lists of about 14399 MB), beyond the limit of 50000000 entries; "
        "give max_neighbors",
    ),
    "Simulation-dense": (
        DENSE + "fsapio.Simulation(fsapio.Scenario(p, np.zeros_like(p), goals=p, "
        "parameters={'metrics.body_radius': 1e-6}), "
        "safety_model=fsapio.SafetyModel.fit(np.eye(9)[:4] + 1))",
        "TooLargeError",
        "positions: 20000 drones have 399980000 neighbours in all within "
        "safety.perception_radius = 300 m",
    ),
    "evaluate-dense": (
        DENSE + "s = fsapio.Scenario(p, np.zeros_like(p), goals=p, "
        "parameters={'metrics.body_radius': 1e-6})\n"
        "fsapio.evaluate(s, [0.0], p[None], np.zeros_like(p)[None], "
        "fsapio.SafetyModel.fit(np.eye(9)[:4] + 1))",
        "TooLargeError",
        "neighbours in all within safety.perception_radius",
    ),
    "recording-beyond-memory": (
        "s = fsapio.Scenario.antipodal(300).with_parameters({'sim.duration': 5e5})\n"
        "fsapio.simulate(s, 'apf', safety_model=fsapio.SafetyModel.fit(np.eye(9)[:4] + 1),"
        " max_recording_bytes=2**64 - 1)",
        "MemoryError",
        "max_recording_bytes: cannot allocate",
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_size_beyond_memory_is_refused_by_name(case: str) -> None:
    code, kind, message = CASES[case]
    done = in_subprocess(
        "import numpy as np, fsapio\n"
        "try:\n"
        + "".join(f"    {line}\n" for line in code.splitlines())
        + "except Exception as err:\n"
        "    print(type(err).__name__, err, sep=': ')\n"
    )
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
    assert done.stdout.startswith(f"{kind}: "), done.stdout
    assert message in done.stdout, done.stdout


def test_the_limits_are_stated_and_the_seed_maximum_has_one_home() -> None:
    from fsapio import _arrays, _limits
    from fsapio.cli import _common

    assert fsapio.SIZE_LIMITS["drones"] == 1_000_000
    assert _limits.MAX_SEED == _common.MAX_SEED == _arrays.MAX_SEED == 2**64 - 1
    assert issubclass(fsapio.TooLargeError, ValueError)
    with pytest.raises(fsapio.TooLargeError, match=r"n = 1000001 is beyond the limit of 1000000"):
        fsapio.Scenario.antipodal(n=1_000_001)


def test_a_dense_swarm_with_a_cap_is_scored_and_keeps_its_bound() -> None:
    """The advice of the refusal works: capped at k the same swarm runs under the same
    memory cap, with every drone at degree k."""
    done = in_subprocess(
        "import numpy as np, fsapio\n"
        + DENSE
        + "out = fsapio.indicators(p, np.zeros_like(p), max_neighbors=10)\n"
        "print(out.degree.min(), out.degree.max(), len(out.degree))\n"
    )
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
    assert done.stdout.split() == ["10.0", "10.0", "20000"]
    assert fsapio.SIZE_LIMITS["neighbor_entries"] == 50_000_000
