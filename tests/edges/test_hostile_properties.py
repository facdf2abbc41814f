"""Random hostile input through the Python API, in a subprocess under a memory cap
(``resource.setrlimit(RLIMIT_AS)``, :data:`MEMORY_CAP`): every call ends, within
:data:`CALL_BOUND` seconds, in success or in an exception of fsapio's error tree
(``fsapio.FsapioError``; a ``TypeError`` for an argument of the wrong type) — never an
abort, a crash, a hang, or a raw ``ValueError`` / ``OverflowError`` / empty
``MemoryError``. The worker is ``hostile_worker.py``; each test draws
:data:`EXAMPLES` calls (``FSAPIO_HOSTILE_EXAMPLES`` raises it: the counts in the README's
reliability section come from a run with 400 per kind)."""

from __future__ import annotations

import json
import math
import os
import select
import subprocess
import sys
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import fsapio

MEMORY_CAP = 3 << 30
CALL_BOUND = 60.0
EXAMPLES = int(os.environ.get("FSAPIO_HOSTILE_EXAMPLES", "60"))
WORKER = Path(__file__).with_name("hostile_worker.py")
TALLY: Counter[str] = Counter()

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_AS, Linux")


class Worker:
    def __init__(self) -> None:
        self.process: subprocess.Popen[str] | None = None

    def start(self) -> subprocess.Popen[str]:
        root = Path(__file__).resolve().parents[2]
        process = subprocess.Popen(
            [sys.executable, str(WORKER), str(MEMORY_CAP)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=root,
        )
        assert process.stdout is not None
        assert json.loads(process.stdout.readline()) == {"ready": True}
        return process

    def call(self, kind: str, args: dict[str, Any]) -> dict[str, Any]:
        if self.process is None or self.process.poll() is not None:
            self.process = self.start()
        process = self.process
        assert process.stdin is not None and process.stdout is not None
        process.stdin.write(json.dumps({"kind": kind, "args": args}) + "\n")
        process.stdin.flush()
        ready, _, _ = select.select([process.stdout], [], [], CALL_BOUND)
        if not ready:
            process.kill()
            process.communicate()
            self.process = None
            return {"outcome": "hang"}
        line = process.stdout.readline()
        if not line:
            _, err = process.communicate()
            self.process = None
            return {"outcome": "died", "status": process.returncode, "stderr": err[-2000:]}
        return json.loads(line)

    def close(self) -> None:
        if self.process is not None:
            self.process.communicate(timeout=30)  # closes stdin, stdout and stderr


@pytest.fixture(scope="module")
def worker() -> Any:
    w = Worker()
    yield w
    w.close()
    print(f"hostile calls: {sum(TALLY.values())} tried, by outcome {dict(TALLY)}")


def check(worker: Worker, kind: str, args: dict[str, Any]) -> None:
    answer = worker.call(kind, args)
    outcome = answer["outcome"]
    if outcome == "error":
        TALLY["error in the tree" if answer["tree"] else answer["type"]] += 1
    else:
        TALLY[outcome] += 1
    assert outcome in ("ok", "error"), f"{kind}({args}): {answer}"
    if outcome == "error":
        in_tree = answer["tree"] or answer["type"] == "TypeError"
        assert in_tree, f"{kind}({args}) raised {answer['type']}: {answer['message']}"
        assert answer["message"].strip(), f"{kind}({args}) raised an empty {answer['type']}"


HOSTILE_FLOATS = st.one_of(
    st.sampled_from(
        [math.nan, math.inf, -math.inf, 0.0, -0.0, 1e-300, 5e-324, 1e300, -1.0, 1e9, 1e10, 0.5]
    ),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e3, max_value=1e3),
)
HOSTILE_INTS = st.one_of(
    st.sampled_from([-1, 0, 1, 2, 2**31, 2**63 - 1, 2**63, 2**64, -(2**63)]),
    st.integers(min_value=-5, max_value=60),
)
NAMES = st.sampled_from(sorted(fsapio.PARAMETER_NAMES))
PARAMETERS = st.dictionaries(NAMES, HOSTILE_FLOATS, max_size=3)
CONTROLLERS = st.sampled_from(["apf", "fsa-apf", "cbf", "pio", "nosuch"])
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def arrays(rows: st.SearchStrategy[int], cols: st.SearchStrategy[int]) -> Any:
    return st.fixed_dictionaries(
        {
            "shape": st.tuples(rows, cols).map(list),
            "values": st.lists(HOSTILE_FLOATS, min_size=1, max_size=6),
        }
    )


@SETTINGS
@given(parameters=PARAMETERS)
def test_parameters(worker: Worker, parameters: dict[str, float]) -> None:
    check(worker, "parameters", {"parameters": parameters})


@SETTINGS
@given(
    name=st.sampled_from([*fsapio.SCENARIO_NAMES, "nosuch"]),
    options=st.dictionaries(
        st.sampled_from(["n", "radius", "seed", "noise", "gap", "n_obstacles"]),
        st.one_of(HOSTILE_INTS, HOSTILE_FLOATS),
        max_size=3,
    ),
)
def test_builders(worker: Worker, name: str, options: dict[str, Any]) -> None:
    check(worker, "builder", {"name": name, "options": options})


@SETTINGS
@given(
    positions=arrays(st.integers(0, 5), st.integers(0, 4)),
    goals=arrays(st.integers(0, 5), st.integers(0, 4)),
    radii=st.one_of(st.none(), arrays(st.integers(0, 5), st.just(1)).map(lambda a: a["values"])),
    parameters=st.one_of(st.none(), PARAMETERS),
)
def test_arrays(worker: Worker, positions: Any, goals: Any, radii: Any, parameters: Any) -> None:
    check(
        worker,
        "arrays",
        {"positions": positions, "goals": goals, "radii": radii, "parameters": parameters},
    )


@SETTINGS
@given(
    n=st.integers(1, 40),
    radius=HOSTILE_FLOATS,
    parameters=PARAMETERS,
    controller=CONTROLLERS,
    seed=HOSTILE_INTS,
    record_every=HOSTILE_INTS,
)
def test_simulate(worker: Worker, **args: Any) -> None:
    args["parameters"] = {"sim.duration": 2.0, **args["parameters"]}
    check(worker, "simulate", args)


@SETTINGS
@given(
    n=st.integers(1, 40),
    parameters=PARAMETERS,
    controller=CONTROLLERS,
    steps=st.one_of(st.integers(-3, 50), st.sampled_from([2**63, 2**64, -(2**70)])),
)
def test_step(worker: Worker, n: int, parameters: Any, controller: str, steps: int) -> None:
    check(
        worker,
        "step",
        {"n": n, "parameters": parameters, "controller": controller, "n_steps": steps}
        | {"n": n}
        | {"steps": steps},
    )


@SETTINGS
@given(
    positions=arrays(st.integers(0, 6), st.integers(0, 4)),
    velocities=arrays(st.integers(0, 6), st.integers(0, 4)),
    options=st.dictionaries(
        st.sampled_from(["perception_radius", "tau", "k_r", "d0"]), HOSTILE_FLOATS, max_size=2
    ),
)
def test_indicators(worker: Worker, positions: Any, velocities: Any, options: Any) -> None:
    check(
        worker, "indicators", {"positions": positions, "velocities": velocities, "options": options}
    )


@SETTINGS
@given(
    field=st.sampled_from(
        [
            "means",
            "stds",
            "loadings",
            "explained_variance_ratio",
            "score_min",
            "score_max",
            "n_features",
            "variance_threshold",
            "score_map",
            "feature_names",
        ]
    ),
    index=st.integers(0, 20),
    value=st.one_of(HOSTILE_FLOATS, HOSTILE_INTS, st.text(max_size=3), st.none()),
)
def test_frames(worker: Worker, field: str, index: int, value: Any) -> None:
    check(worker, "frame", {"field": field, "index": index, "value": value})


@SETTINGS
@given(
    edits=st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), max_size=4),
    cut=st.booleans(),
    keep=st.integers(0, 10**6),
)
def test_saved_results(
    worker: Worker, tmp_path_factory: Any, edits: Any, cut: bool, keep: int
) -> None:
    path = tmp_path_factory.mktemp("npz") / "r.npz"
    check(worker, "npz", {"edits": edits, "cut": cut, "keep": keep, "path": str(path)})


@SETTINGS
@given(runs=st.one_of(HOSTILE_INTS, HOSTILE_FLOATS), seed=HOSTILE_INTS)
def test_compare(worker: Worker, runs: Any, seed: int) -> None:
    if (isinstance(runs, int) and 0 < runs <= 60) or isinstance(runs, float):
        runs = runs if isinstance(runs, float) else min(runs, 3)
    check(worker, "compare", {"runs": runs, "seed": seed})
