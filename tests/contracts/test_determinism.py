"""Same seed → bit-identical numbers, whatever the thread count or batch order.

The random-stream design these tests pin down is documented in ``docs/determinism.md``.
Thread counts are changed in subprocesses, because rayon's global pool is sized once per
process from ``RAYON_NUM_THREADS``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import fsapio

#: Prints one digest per workload: a swarm big enough for the per-drone parallel paths
#: (indicators, the step), an optimiser-driven controller, and a parallel compare.
_DIGESTS = textwrap.dedent(
    """
    import hashlib, json
    import numpy as np
    import fsapio

    def digest(*arrays):
        h = hashlib.sha256()
        for a in arrays:
            h.update(np.ascontiguousarray(a).tobytes())
        return h.hexdigest()[:16]

    rng = np.random.default_rng(7)
    p, v = rng.uniform(-2000, 2000, (3000, 3)), rng.normal(0, 5, (3000, 3))
    ind = fsapio.indicators(p, v).matrix()
    out = {"indicators": digest(ind), "pca_score": digest(fsapio.pca_score(ind))}
    big = fsapio.Scenario.antipodal(n=2500, radius=8000.0, noise=1.0)
    big = big.with_parameters({"sim.duration": 0.5})
    r = fsapio.simulate(big, "fsa-apf", seed=3, record_every=10)
    out["antipodal fsa-apf"] = digest(r.positions, r.velocities, r.scores, r.indicators)
    r = fsapio.simulate(fsapio.Scenario.paper(seed=1), "pio", seed=5, record_every=50)
    out["paper pio"] = digest(r.positions, r.scores) + json.dumps(r.metrics, sort_keys=True)
    c = fsapio.compare("crossing", controllers=("apf", "pso"), runs=4, seed=2)
    out["compare"] = json.dumps(c.per_run, sort_keys=True)
    print(json.dumps(out, sort_keys=True))
    """
)


def _digests(threads: int) -> dict[str, str]:
    env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
    done = subprocess.run(
        [sys.executable, "-c", _DIGESTS], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout)


@pytest.mark.slow
def test_one_and_two_threads_give_identical_numbers():
    one, two = _digests(1), _digests(2)
    assert one.keys() == two.keys()
    for workload in one:
        assert one[workload] == two[workload], workload


def test_same_seed_same_trajectory_different_seed_different_choices():
    scenario = fsapio.Scenario.paper(seed=2)
    a = fsapio.simulate(scenario, "pso", seed=11, record_every=50)
    b = fsapio.simulate(scenario, "pso", seed=11, record_every=50)
    c = fsapio.simulate(scenario, "pso", seed=12, record_every=50)
    for name in ("positions", "velocities", "scores", "indicators"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.metrics == b.metrics
    # The seed drives PSO's particles: another seed must change something, or the test
    # above proves nothing about seeding.
    assert not np.array_equal(a.positions, c.positions)


def test_compare_is_independent_of_controller_order_and_of_the_number_of_runs():
    forward = fsapio.compare("crossing", controllers=("apf", "pio"), runs=3, seed=4)
    backward = fsapio.compare("crossing", controllers=("pio", "apf"), runs=3, seed=4)
    longer = fsapio.compare("crossing", controllers=("apf",), runs=5, seed=4)
    for controller in ("apf", "pio"):
        assert forward.per_run[controller] == backward.per_run[controller]
    # Run k is seeded with seed + k whatever the batch: the first three of five are the
    # three of a three-run batch.
    assert longer.per_run["apf"][:3] == forward.per_run["apf"]


def _cli(*arguments: str) -> None:
    subprocess.run(
        [sys.executable, "-m", "fsapio", *arguments, "--quiet"],
        check=True,
        capture_output=True,
        text=True,
    )


def test_the_cli_run_flies_exactly_the_python_api_run(tmp_path):
    """``fsapio run crossing --controller pio --seed 4`` writes the trajectory and metrics
    of ``fsapio.simulate(Scenario.named("crossing", seed=4), "pio", seed=4)``, bit for
    bit (an optimiser-driven controller, so the controller's random stream is covered)."""
    _cli("run", "crossing", "--controller", "pio", "--seed", "4", "--out", str(tmp_path))
    api = fsapio.simulate(fsapio.Scenario.named("crossing", seed=4), "pio", seed=4)
    cli = fsapio.load(tmp_path / "trajectory.npz")
    for name in ("positions", "velocities", "scores", "indicators", "zones"):
        np.testing.assert_array_equal(getattr(cli, name), getattr(api, name), err_msg=name)
    written = json.loads((tmp_path / "metrics.json").read_text())
    assert written["seed"] == 4 and written["controller"] == "pio"
    # JSON keeps every float's shortest repr, so equality here is bit-for-bit
    for metric, value in api.metrics.items():
        expected = None if isinstance(value, float) and not np.isfinite(value) else value
        assert written["metrics"][metric] == expected, metric
    # the controller's seed matters on this scenario, so the equality above is not vacuous
    other = fsapio.simulate(fsapio.Scenario.named("crossing", seed=4), "pio", seed=5)
    assert not np.array_equal(other.positions, api.positions)


def test_the_cli_compare_table_is_the_python_api_comparison(tmp_path):
    """``fsapio compare`` (which runs in chunks, with a progress bar) gives the numbers of
    one ``fsapio.compare`` call with the same seed."""
    _cli(
        "compare", "crossing", "--controllers", "apf,pso", "--runs", "3", "--seed", "2",
        "--out", str(tmp_path), "--no-figures",
    )  # fmt: skip
    api = fsapio.compare("crossing", controllers=("apf", "pso"), runs=3, seed=2)
    assert json.loads((tmp_path / "table.json").read_text()) == json.loads(api.to_json())
