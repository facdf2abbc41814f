"""Sweeps: sweep files and their errors, local runs, resume, summaries, and
real Dask clusters — a LocalCluster with two worker processes, and a scheduler and
workers started as separate processes on loopback, one of which is killed mid-sweep."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

import fsapio
import fsapio.sweeps.load
from fsapio.cli.sweep import main
from fsapio.sweeps.spec import SweepSpec, load_sweep
from fsapio.sweeps.store import load_results, read_parts

distributed = pytest.importorskip("distributed")
pytest.importorskip("pyarrow")


# Worker processes (LocalCluster's, the CLI's) must import this very fsapio package.
_PACKAGE_ROOT = str(Path(fsapio.__file__).resolve().parents[1])
_ENV = {
    **os.environ,
    "PYTHONPATH": os.pathsep.join(p for p in (_PACKAGE_ROOT, os.environ.get("PYTHONPATH")) if p),
}
_CLI = "import sys; from fsapio.cli.sweep import main; sys.exit(main(sys.argv[1:]))"

# 8 tiny runs: 2 points x 2 controllers x 2 seeds, 20 s of flight each.
SMALL = """\
scenario = "paper"
controllers = ["apf", "fsa-apf"]
seeds = 2
metrics = ["conflicts", "min_separation", "formation_error", "safety_score"]

[fixed]
sim.duration = 20.0

[grid]
apf.k_r = [10.0, 20.0]
"""

# 32 runs of ~0.1 s each (10 000 steps): long enough to interrupt or kill mid-way.
MEDIUM = """\
scenario = "paper"
controllers = ["apf", "fsa-apf"]
seeds = 8
metrics = ["conflicts", "min_separation", "arrival_time"]

[fixed]
sim.duration = 100.0
sim.dt = 0.01

[grid]
apf.k_r = [10.0, 20.0]
"""


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def comparable(rows: list[dict]) -> list[dict]:
    """Rows without what legitimately differs between executions."""
    return [{k: v for k, v in r.items() if k not in ("wall_time", "worker")} for r in rows]


def part_run_ids(out: Path) -> list[str]:
    """Every run id of every part file, duplicates included."""
    ids = []
    for part in sorted((out / "parts").glob("part-*")):
        import pyarrow.parquet as pq

        ids += pq.read_table(part, columns=["run_id"]).column("run_id").to_pylist()
    return ids


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


FROM_FILE = """\
scenario = "mine.toml"
controllers = ["apf", "fsa-apf"]
seeds = [0, 5]
metrics = ["conflicts", "min_separation"]

[grid]
apf.k_r = [10.0, 20.0]
"""


@pytest.fixture
def scenario_files(monkeypatch: pytest.MonkeyPatch) -> None:
    """A stand-in for the scenario-file reader the sweep validation calls: every file
    is the paper scenario of seed 3, flown for 20 s plus the number the file holds, so
    a test changes the scenario by writing one number."""

    def load_scenario(path: Path) -> fsapio.Scenario:
        assert Path(path).is_file()
        extra = float(Path(path).read_text() or 0)
        return fsapio.Scenario.paper(seed=3).with_parameters({"sim.duration": 20.0 + extra})

    monkeypatch.setattr(fsapio.sweeps.load, "load_scenario", load_scenario)


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[dict]]:
    """The local, uninterrupted rows of SMALL and MEDIUM."""
    base = tmp_path_factory.mktemp("reference")
    return {
        name: fsapio.sweep(write(base / f"{name}.toml", text), out=base / name, summary=False).rows
        for name, text in (("small", SMALL), ("medium", MEDIUM))
    }


# ------------------------------------------------------------------ sweep files
def test_spec_expands_in_order_with_stable_run_ids(tmp_path: Path) -> None:
    spec = load_sweep(write(tmp_path / "a.toml", SMALL))
    runs = spec.runs()
    assert len(runs) == len(spec) == 8
    assert [(r.point, r.controller, r.seed) for r in runs[:3]] == [
        (0, "apf", 0),
        (0, "apf", 1),
        (0, "fsa-apf", 0),
    ]
    assert runs[0].values == {"sim.duration": 20.0, "apf.k_r": 10.0}
    assert len({r.run_id for r in runs}) == 8
    # Same sweep, other layout (quoted keys, comments, ints for floats): same ids.
    other = SMALL.replace("apf.k_r = [10.0, 20.0]", '"apf.k_r" = [10, 20]  # gains')
    again = load_sweep(write(tmp_path / "b.toml", "# a comment\n" + other))
    assert again.digest() == spec.digest()
    assert [r.run_id for r in again.runs()] == [r.run_id for r in runs]
    # Explicit points are the same runs as the grid they list.
    points = SMALL.replace(
        "[grid]\napf.k_r = [10.0, 20.0]\n", "[[points]]\napf.k_r = 10\n[[points]]\napf.k_r = 20\n"
    )
    listed = load_sweep(write(tmp_path / "c.toml", points))
    assert [r.run_id for r in listed.runs()] == [r.run_id for r in runs]


def test_scenario_options_map_to_constructors(tmp_path: Path) -> None:
    from fsapio.sweeps.options import build_scenario, forest_area_km2

    spec = SweepSpec.from_dict(
        {
            "scenario": "forest",
            "controllers": ["apf"],
            "grid": {"swarm": {"n": [3, 4]}, "world": {"obstacle_density": [5.0]}},
        }
    )
    assert spec.swept == ("swarm.n", "world.obstacle_density")
    scenario = build_scenario(spec.scenario_ref(), {"swarm.n": 4, "world.obstacle_density": 5.0}, 0)
    assert scenario.n_drones == 4
    assert len(scenario.obstacles) == round(5.0 * forest_area_km2(4))
    antipodal = SweepSpec.from_dict(
        {"scenario": "antipodal", "controllers": "apf", "fixed": {"swarm.n": 6}}
    )
    assert build_scenario(antipodal.scenario_ref(), antipodal.fixed, 0).n_drones == 6


_KNOWN = ", ".join(
    (*fsapio.PARAMETER_NAMES, *fsapio.CHOICE_NAMES, *fsapio.sweeps.options.SCENARIO_OPTIONS)
)

BAD_FILES = [
    (
        SMALL.replace("apf.k_r = [10.0, 20.0]", "apf.k_x = [1.0]"),
        f"grid.apf.k_x: unknown parameter (known: {_KNOWN})",
    ),
    (
        SMALL.replace('"fsa-apf"]', '"fsa-apf", "fsa-apx"]'),
        'controllers[2]: unknown controller "fsa-apx" (known: '
        + ", ".join(fsapio.CONTROLLER_NAMES)
        + ")",
    ),
    (
        SMALL.replace("apf.k_r = [10.0, 20.0]", "swarm.n = [5]"),
        "grid.swarm.n: the paper scenario has no option swarm.n (its options: world.perturbation)",
    ),
    (
        SMALL.replace("apf.k_r = [10.0, 20.0]", "apf.k_r = [10.0, -1.0]"),
        "grid.apf.k_r[1]: must be finite and >= 0; got -1",
    ),
    (
        SMALL.replace("apf.k_r = [10.0, 20.0]", "safety.theta1 = [0.2, 0.8]"),
        "grid.safety.theta1[1]: must be below safety.theta2; got theta1 = 0.8, theta2 = 0.7",
    ),
    (
        SMALL.replace("apf.k_r = [10.0, 20.0]", "apf.k_r = 15.0"),
        "grid.apf.k_r: expected a non-empty list of values; got 15.0",
    ),
    (
        SMALL.replace("seeds = 2", "seeds = 0"),
        "seeds: expected a positive integer (seeds 0..n-1) or a list of distinct integers"
        " >= 0; got 0",
    ),
    (
        SMALL.replace("[fixed]", "[fixd]"),
        "fixd: unknown key (known: scenario, controllers, seeds, metrics, plot, frame, "
        "description, fixed, grid, points)",
    ),
    (SMALL + "\n[[points]]\napf.k_r = 3.0\n", "points: give either [grid] or [[points]], not both"),
    (
        SMALL.replace('scenario = "paper"', 'scenario = "papr"'),
        'scenario: unknown scenario "papr" (built-in: paper, antipodal, crossing, forest, '
        "corridor; or the path of a scenario .toml file)",
    ),
    (
        SMALL.replace("[fixed]\nsim.duration = 20.0\n", "[fixed]\napf.k_r = 1.0\n"),
        "grid.apf.k_r: also set in [fixed]",
    ),
]


@pytest.mark.parametrize(
    ("text", "problem"), BAD_FILES, ids=[p.split(":")[0] for _, p in BAD_FILES]
)
def test_bad_sweep_files_exit_2_naming_the_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, problem: str
) -> None:
    path = write(tmp_path / "sweep.toml", text)
    out = tmp_path / "out"
    assert main([str(path), "--out", str(out)]) == 2
    assert capsys.readouterr().err == f"fsapio: error: {path}: {problem}\n"
    assert not out.exists()


def test_invalid_toml_and_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path / "sweep.toml", 'scenario = "paper"\ncontrollers = [\n')
    assert main([str(path), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.startswith(f"fsapio: error: {path}: invalid TOML: ")
    assert main([str(tmp_path / "nope.toml")]) == 2
    assert capsys.readouterr().err == f"fsapio: error: {tmp_path / 'nope.toml'}: no such file\n"
    assert not (tmp_path / "out").exists()


def test_unreachable_scheduler_exits_2_quickly_writing_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path / "sweep.toml", SMALL)
    address = f"tcp://127.0.0.1:{free_port()}"
    out = tmp_path / "out"
    start = time.monotonic()
    status = main([str(path), "--scheduler", address, "--out", str(out), "--connect-timeout", "1"])
    assert status == 2
    assert time.monotonic() - start < 10
    err = capsys.readouterr().err
    assert err.startswith(
        f"fsapio: error: cannot reach the Dask scheduler at {address} within 1 s ("
    )
    assert err.count("\n") == 1
    assert not out.exists()


def test_out_dir_of_another_sweep_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], reference: dict
) -> None:
    first = write(tmp_path / "first.toml", SMALL)
    out = tmp_path / "out"
    assert main([str(first), "--out", str(out), "--quiet"]) == 0
    capsys.readouterr()
    before = sorted(p.name for p in (out / "parts").iterdir())
    other = write(tmp_path / "other.toml", SMALL.replace("seeds = 2", "seeds = 3"))
    assert main([str(other), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    digest_first = load_sweep(first).digest()
    digest_other = load_sweep(other).digest()
    assert err == (
        f"fsapio: error: {out}: holds the results of a different sweep ({first}, digest "
        f"{digest_first}; this one is {digest_other}): give another --out, or delete the "
        "directory to start over\n"
    )
    assert sorted(p.name for p in (out / "parts").iterdir()) == before
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "thesis.tex").write_text("")
    assert main([str(first), "--out", str(elsewhere)]) == 2
    assert capsys.readouterr().err == (
        f"fsapio: error: {elsewhere}: exists and is not a sweep's output directory (no "
        "sweep.json); give another --out\n"
    )
    assert sorted(p.name for p in elsewhere.iterdir()) == ["thesis.tex"]


def test_a_scenario_file_is_read_once_and_its_content_identifies_the_runs(
    tmp_path: Path, scenario_files: None
) -> None:
    write(tmp_path / "mine.toml", "")
    path = write(tmp_path / "sweep.toml", FROM_FILE)
    spec = load_sweep(path)
    assert spec.scenario_ref()[0] == "data"
    result = fsapio.sweep(path, out=tmp_path / "out", summary=False)
    assert result.complete and not result.failures
    frame = fsapio.default_frame(
        fsapio.Scenario.paper(seed=3).with_parameters({"sim.duration": 20.0, "apf.k_r": 20.0})
    )
    expected = fsapio.simulate(
        fsapio.Scenario.paper(seed=3).with_parameters({"sim.duration": 20.0, "apf.k_r": 20.0}),
        "fsa-apf",
        5,
        record_every=10**9,
        safety_model=frame,
    ).metrics
    last = result.rows[-1]
    assert (last["apf.k_r"], last["controller"], last["seed"]) == (20.0, "fsa-apf", 5)
    assert last["min_separation"] == expected["min_separation"]
    write(tmp_path / "mine.toml", "5")  # another scenario: other run ids, another sweep
    changed = load_sweep(path)
    assert changed.digest() != spec.digest()
    assert not {r.run_id for r in changed.runs()} & {r.run_id for r in spec.runs()}
    assert main([str(path), "--out", str(tmp_path / "out")]) == 2


def test_scenario_options_are_refused_with_a_scenario_file(
    tmp_path: Path, scenario_files: None, capsys: pytest.CaptureFixture[str]
) -> None:
    write(tmp_path / "mine.toml", "")
    path = write(
        tmp_path / "sweep.toml", FROM_FILE.replace("apf.k_r = [10.0, 20.0]", "swarm.n = [3]")
    )
    assert main([str(path)]) == 2
    assert capsys.readouterr().err == (
        f"fsapio: error: {path}: grid.swarm.n: scenario options apply to built-in scenarios "
        "only; set it in the scenario file\n"
    )


# ------------------------------------------------------------------ local sweeps
def test_local_sweep_resumes_and_csv_equals_parquet(tmp_path: Path, reference: dict) -> None:
    path = write(tmp_path / "sweep.toml", SMALL)
    first = fsapio.sweep(path, out=tmp_path / "pq", summary=False)
    assert first.complete and first.ran == 8 and first.skipped == 0
    assert comparable(first.rows) == comparable(reference["small"])
    again = fsapio.sweep(path, out=tmp_path / "pq", summary=False)
    assert (again.ran, again.skipped) == (0, 8)
    assert again.rows == first.rows  # wall times included: nothing was rerun
    as_csv = fsapio.sweep(path, out=tmp_path / "csv", format="csv", summary=False)
    assert comparable(as_csv.rows) == comparable(first.rows)  # floats round-trip exactly
    assert (tmp_path / "csv" / "results.csv").is_file()
    row = first.rows[0]
    assert set(row) == {
        "run_id", "point", "controller", "seed", "sim.duration", "apf.k_r",
        "conflicts", "min_separation", "formation_error", "safety_score", "wall_time", "worker",
    }  # fmt: skip
    assert row["wall_time"] > 0


def test_summary_is_rebuilt_from_the_results_alone(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path / "sweep.toml", SMALL)
    out = tmp_path / "out"
    assert main([str(path), "--out", str(out), "--quiet"]) == 0
    summary = out / "summary"
    for name in ("summary.md", "summary.csv", "plots/min_separation-vs-apf.k_r.png"):
        (summary / name).unlink()
    assert main(["--summary", str(out)]) == 0
    capsys.readouterr()
    plots = sorted(p.name for p in (summary / "plots").iterdir())
    assert plots == [f"{m}-vs-apf.k_r.png" for m in sorted(
        ("conflicts", "min_separation", "formation_error", "safety_score"))]  # fmt: skip
    _, rows = load_results(out)
    values = [r["min_separation"] for r in rows if r["point"] == 1 and r["controller"] == "apf"]
    mean = sum(values) / 2
    import csv

    with open(summary / "summary.csv", newline="") as handle:
        records = list(csv.DictReader(handle))
    assert len(records) == 2 * 2 * 4
    record = next(
        r for r in records
        if r["point"] == "1" and r["controller"] == "apf" and r["metric"] == "min_separation"
    )  # fmt: skip
    assert record["apf.k_r"] == "20.0" and record["n"] == "2"
    assert float(record["mean"]) == pytest.approx(mean, rel=1e-12)
    assert record["interval"] == "bca"
    bounds = (float(record["low"]), float(record["high"]))
    # two seeds: too few for a bootstrap interval (at n = 2 it would be the range of the
    # two runs; fsapio.statistics, "Small samples")
    assert all(math.isnan(b) for b in bounds)
    markdown = (summary / "summary.md").read_text()
    assert "| apf.k_r | controller | n | conflicts |" in markdown
    assert main(["--summary", str(tmp_path / "nothing")]) == 2


def test_a_failing_run_is_reported_not_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import fsapio.runs

    real = fsapio.runs.simulate

    def flaky(scenario, controller, seed, *args, **kwargs):  # type: ignore[no-untyped-def]
        if controller == "fsa-apf" and seed == 1:
            raise RuntimeError("boom")
        return real(scenario, controller, seed, *args, **kwargs)

    monkeypatch.setattr(fsapio.runs, "simulate", flaky)
    path = write(tmp_path / "sweep.toml", SMALL)
    out = tmp_path / "out"
    assert main([str(path), "--out", str(out), "--quiet"]) == 1
    assert "2 runs failed" in capsys.readouterr().err
    failures = json.loads((out / "failures.json").read_text())
    assert [(f["controller"], f["seed"], f["error"]) for f in failures] == [
        ("fsa-apf", 1, "RuntimeError: boom")
    ] * 2
    assert len(load_results(out)[1]) == 6
    monkeypatch.setattr(fsapio.runs, "simulate", real)
    assert main([str(path), "--out", str(out), "--quiet"]) == 0  # the rerun retries them
    assert len(load_results(out)[1]) == 8 and not (out / "failures.json").exists()


def test_sigint_then_rerun_completes_without_duplicates(tmp_path: Path, reference: dict) -> None:
    path = write(tmp_path / "sweep.toml", MEDIUM)
    out = tmp_path / "out"
    command = [sys.executable, "-c", _CLI, str(path), "--out", str(out), "--flush-seconds", "0"]
    process = subprocess.Popen(command, env=_ENV, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while len(list((out / "parts").glob("part-*"))) < 3 and time.monotonic() < deadline:
        time.sleep(0.02)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "interrupted" in err
    written = part_run_ids(out)
    assert 3 <= len(written) < 32
    assert len(set(written)) == len(written)
    status = subprocess.run(command, env=_ENV, capture_output=True, text=True, timeout=120)
    assert status.returncode == 0, status.stderr
    written_again = part_run_ids(out)
    assert len(written_again) == len(set(written_again)) == 32
    assert set(written) <= set(written_again)
    assert comparable(load_results(out)[1]) == comparable(reference["medium"])


# ------------------------------------------------------------------ Dask clusters
def test_local_cluster_rows_equal_a_local_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, reference: dict
) -> None:
    monkeypatch.setenv("PYTHONPATH", _ENV["PYTHONPATH"])  # the worker processes inherit it
    path = write(tmp_path / "sweep.toml", SMALL)
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0"
    ) as cluster:
        out = tmp_path / "out"
        address = cluster.scheduler_address
        # A generous connect timeout: this machine may be loaded.
        status = main(
            [str(path), "--scheduler", address, "--out", str(out), "--connect-timeout", "30"]
        )
        assert status == 0
        _, rows = load_results(out)
        assert comparable(rows) == comparable(reference["small"])
        assert len({r["worker"] for r in rows}) == 2  # both worker processes took runs
        # A scenario file is read here and shipped to the workers (they lack the stand-in).
        monkeypatch.setattr(
            fsapio.sweeps.load,
            "load_scenario",
            lambda path: fsapio.Scenario.paper(seed=3).with_parameters({"sim.duration": 20.0}),
        )
        write(tmp_path / "mine.toml", "")
        from_file = write(tmp_path / "from_file.toml", FROM_FILE)
        on_cluster = fsapio.sweep(from_file, client=cluster, out=tmp_path / "f1")  # the object
        here = fsapio.sweep(from_file, out=tmp_path / "f2", summary=False)
        assert comparable(on_cluster.rows) == comparable(here.rows) and len(here.rows) == 8


def test_a_run_the_cluster_fails_is_submitted_again(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, reference: dict
) -> None:
    """A future cancelled under the sweep (what a lost result or KilledWorker looks like
    from the client) is resubmitted under a new key: the sweep still has every row."""
    import threading

    monkeypatch.setenv("PYTHONPATH", _ENV["PYTHONPATH"])
    path = write(tmp_path / "sweep.toml", MEDIUM)
    with (
        distributed.LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster, set_as_default=False) as client,
    ):
        submitted: list[str] = []
        real_submit = client.submit

        def recording_submit(*args, **kwargs):  # type: ignore[no-untyped-def]
            submitted.append(kwargs["key"])
            return real_submit(*args, **kwargs)

        monkeypatch.setattr(client, "submit", recording_submit)
        cancelled: list[str] = []

        def cancel_one() -> None:
            deadline = time.monotonic() + 60
            while not cancelled and time.monotonic() < deadline:
                if len(submitted) >= 32:
                    key = submitted[20]
                    distributed.Future(key, client=client).cancel()
                    cancelled.append(key)
                time.sleep(0.01)

        canceller = threading.Thread(target=cancel_one)
        canceller.start()
        result = fsapio.sweep(path, client=client, out=tmp_path / "out", summary=False)
        canceller.join()
    assert cancelled and cancelled[0].endswith("-0")
    assert cancelled[0][:-1] + "1" in submitted  # the same run, attempt 1
    assert not result.failures
    assert comparable(result.rows) == comparable(reference["medium"])


def test_killed_worker_loses_nothing_on_a_separate_process_cluster(
    tmp_path: Path, reference: dict
) -> None:
    scheduler_file = tmp_path / "scheduler.json"
    started: list[subprocess.Popen] = []

    def start(args: list[str]) -> subprocess.Popen:
        process = subprocess.Popen(
            [sys.executable, "-m", *args],
            env=_ENV,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        started.append(process)
        return process

    try:
        start(
            ["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
             "--no-dashboard", "--scheduler-file", str(scheduler_file)]
        )  # fmt: skip
        worker = ["distributed.cli.dask_worker", "--scheduler-file", str(scheduler_file)]
        worker += ["--host", "127.0.0.1", "--nthreads", "1", "--no-nanny", "--no-dashboard"]
        workers = [start(worker) for _ in range(2)]
        address = None
        deadline = time.monotonic() + 30
        while address is None and time.monotonic() < deadline:
            try:  # the scheduler may still be writing its file
                address = json.loads(scheduler_file.read_text())["address"]
            except (FileNotFoundError, json.JSONDecodeError, KeyError):
                time.sleep(0.05)
        assert address is not None, "the scheduler did not start"
        with distributed.Client(address, timeout="20s") as watcher:
            watcher.wait_for_workers(2, timeout=30)
            pids = watcher.run(os.getpid)  # {worker address: pid}
            victim = workers[0]
            victim_address = next(a for a, pid in pids.items() if pid == victim.pid)
            path = write(tmp_path / "sweep.toml", MEDIUM)
            out = tmp_path / "out"
            command = [sys.executable, "-c", _CLI, str(path), "--scheduler", address]
            command += ["--out", str(out), "--connect-timeout", "30"]
            sweep = subprocess.Popen(
                command,
                env=_ENV,
                stderr=subprocess.PIPE,
                text=True,
            )
            # Kill the victim while it is running one of the sweep's runs, once a few
            # runs have finished.
            # (The sweep releases each run's task once its row is collected, so the
            # scheduler forgets it: finished = 32 - the runs it still knows.)
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                processing = watcher.processing()
                busy = any(
                    str(k).startswith("fsapio-run-") for k in processing.get(victim_address, ())
                )
                known = watcher.run_on_scheduler(
                    lambda dask_scheduler: sum(
                        1 for key in dask_scheduler.tasks if str(key).startswith("fsapio-run-")
                    )
                )  # a lambda: shipped by value (this test module is not on the scheduler)
                if busy and 0 < known <= 28:
                    break
                time.sleep(0.02)
            else:
                pytest.fail("the victim never ran one of the sweep's runs")
            assert sweep.poll() is None, sweep.communicate()[1]  # mid-sweep
            victim.kill()
            victim.wait(timeout=60)  # a loaded machine can be slow to reap it
            _, err = sweep.communicate(timeout=120)
        assert sweep.returncode == 0, err
        ids = part_run_ids(out)
        assert len(ids) == len(set(ids)) == 32, err
        assert comparable(load_results(out)[1]) == comparable(reference["medium"]), err
    finally:
        for process in reversed(started):
            if process.poll() is None:
                process.terminate()
        for process in started:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:  # a slow graceful shutdown on a loaded machine
                process.kill()
                process.wait()


def test_parts_are_deduplicated_on_read(tmp_path: Path, reference: dict) -> None:
    path = write(tmp_path / "sweep.toml", SMALL)
    out = tmp_path / "out"
    fsapio.sweep(path, out=out, summary=False)
    part = next((out / "parts").glob("part-*"))
    (out / "parts" / "part-copy.parquet").write_bytes(part.read_bytes())
    spec = load_sweep(path)
    assert len(read_parts(out, spec.columns())) == 8
    assert fsapio.sweep(path, out=out, summary=False).skipped == 8


def test_the_shipped_example_is_valid() -> None:
    spec = load_sweep(Path(fsapio.__file__).parent / "_examples" / "sweep.toml")
    assert len(spec) == 3 * 3 * 3 * 10
    assert spec.swept == ("apf.k_r", "safety.theta2")


def test_frame_run_is_simulate_default_and_register_adds_the_command(tmp_path: Path) -> None:
    import argparse

    spec = SMALL.replace("seeds = 2", 'seeds = [4]\nframe = "run"')
    result = fsapio.sweep(write(tmp_path / "s.toml", spec), out=tmp_path / "out", summary=False)
    row = result.rows[-1]
    scenario = fsapio.Scenario.paper(seed=4).with_parameters(
        {"sim.duration": 20.0, "apf.k_r": 20.0}
    )
    expected = fsapio.simulate(scenario, "fsa-apf", 4, record_every=10**9).metrics
    assert {m: row[m] for m in ("conflicts", "safety_score")} == {
        m: expected[m] for m in ("conflicts", "safety_score")
    }
    parser = argparse.ArgumentParser(prog="fsapio")
    fsapio.cli.sweep.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["sweep", "s.toml", "--scheduler", "tcp://h:1", "--format", "csv"])
    assert args.func is fsapio.cli.sweep.handler
    assert (args.spec, args.scheduler, args.format, args.out) == (
        "s.toml",
        "tcp://h:1",
        "csv",
        None,
    )
