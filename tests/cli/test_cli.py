"""The command line, end to end through ``python -m fsapio`` in a subprocess: the files
every command promises, their contents read back, the show → file → run round trip,
score on run's own CSV, and the exact error text and status of bad input."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import fsapio
from fsapio.cli import main
from tests.support.processes import wait_until_handled

ROOT = Path(__file__).resolve().parents[2]


def fsapio_cli(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fsapio", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
        check=False,
    )


def ok(*args: str | Path, cwd: Path | None = None) -> str:
    done = fsapio_cli(*args, cwd=cwd)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    return done.stdout


def read_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def png_size(path: Path) -> tuple[int, int]:
    with Image.open(path) as image:
        assert image.format == "PNG"
        return image.size


def test_version_and_help() -> None:
    assert ok("--version").strip() == f"fsapio {fsapio.__version__}"
    assert "commands:" in ok("--help")


@pytest.mark.parametrize("command", ["run", "compare", "score", "scenarios", "show"])
def test_help_of_every_command(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([command, "--help"]) == 0
    assert capsys.readouterr().out.startswith(f"usage: fsapio {command}")


def test_scenarios_lists_every_built_in() -> None:
    lines = ok("scenarios").splitlines()
    assert [line.split()[0] for line in lines] == list(fsapio.SCENARIO_NAMES)
    assert "8 drones" in lines[0]


def test_run_writes_every_file_and_they_load_back(tmp_path: Path) -> None:
    out = tmp_path / "run"
    stdout = ok(
        "run", "paper", "--duration", "10", "--controller", "fsa-apf", "--out", out, "--animate"
    )
    assert "min_separation" in stdout and "wrote" in stdout
    result = fsapio.load(out / "trajectory.npz")
    assert (
        result.controller == "fsa-apf"
        and result.scenario == fsapio.Scenario.paper().with_parameters({"sim.duration": 10.0})
    )
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["scenario"] == "paper" and metrics["seed"] == 0
    assert metrics["metrics"] == result.metrics
    rows = read_csv(out / "trajectory.csv")
    t, n = result.scores.shape
    assert len(rows) == t * n
    assert list(rows[0]) == ["t", "id", "x", "y", "z", "vx", "vy", "vz", "score", "zone"]
    last = rows[-1]
    assert float(last["t"]) == result.times[-1] and int(last["id"]) == n - 1
    assert float(last["x"]) == result.positions[-1, -1, 0]
    assert float(last["score"]) == result.scores[-1, -1]
    assert {row["zone"] for row in rows} <= {"safe", "alert", "high-risk"}
    model = fsapio.SafetyModel.from_json((out / "safety_model.json").read_text())
    assert model == result.safety_model
    assert fsapio.Scenario.load(out / "scenario.toml") == result.scenario
    for stem in ("scores", "zones", "separation"):
        assert png_size(out / f"{stem}.png") == (900, 450)
    for stem in ("top_view", "view_3d"):
        width, height = png_size(out / f"{stem}.png")
        assert width >= 400 and height >= 300
    animation = next(out.glob("animation.*"))
    if animation.suffix == ".gif":
        with Image.open(animation) as gif:
            assert gif.n_frames > 10
    assert not list(out.glob(".*"))  # no temporary files left


def test_default_output_directory_and_svg(tmp_path: Path) -> None:
    ok(
        "run",
        "antipodal",
        "--duration",
        "2",
        "--seed",
        "3",
        "--format",
        "svg",
        "--quiet",
        cwd=tmp_path,
    )
    out = tmp_path / "out" / "antipodal-fsa-pio-seed3"
    assert (out / "trajectory.npz").exists()
    assert (out / "scores.svg").read_text().lstrip().startswith("<?xml")


def test_show_then_run_reproduces_the_built_in_run_exactly(tmp_path: Path) -> None:
    text = ok("show", "paper")
    assert text == fsapio.Scenario.paper().to_toml()
    path = tmp_path / "my.toml"
    path.write_text(text, encoding="utf-8")
    ok("run", "paper", "--out", tmp_path / "a", "--no-figures", "--quiet")
    ok("run", path, "--out", tmp_path / "b", "--no-figures", "--quiet")
    a = json.loads((tmp_path / "a" / "metrics.json").read_text())
    b = json.loads((tmp_path / "b" / "metrics.json").read_text())
    assert a == b
    ra, rb = (
        fsapio.load(tmp_path / "a" / "trajectory.npz"),
        fsapio.load(tmp_path / "b" / "trajectory.npz"),
    )
    np.testing.assert_array_equal(ra.positions, rb.positions)
    np.testing.assert_array_equal(ra.scores, rb.scores)
    assert (tmp_path / "a" / "trajectory.csv").read_bytes() == (
        tmp_path / "b" / "trajectory.csv"
    ).read_bytes()


def test_show_of_a_seed_is_that_monte_carlo_instance() -> None:
    assert ok("show", "crossing", "--seed", "4") == fsapio.Scenario.crossing(seed=4).to_toml()


def test_show_of_a_bad_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write_bad_scenario(tmp_path, "bad.toml", "name = 1\n")
    assert main(["show", str(path)]) == 2
    captured = capsys.readouterr()
    assert (captured.out, captured.err) == (
        "",
        f"fsapio: error: {path}: name: expected a string; got an integer\n",
    )


def test_compare_writes_the_tables_of_fsapio_compare(tmp_path: Path) -> None:
    out = tmp_path / "cmp"
    stdout = ok("compare", "paper", "--runs", "2", "--controllers", "apf,fsa-apf", "--out", out)
    expected = fsapio.compare("paper", controllers=("apf", "fsa-apf"), runs=2, seed=0)
    assert json.loads((out / "table.json").read_text()) == json.loads(expected.to_json())
    assert (out / "table.md").read_text() == expected.to_markdown()
    assert expected.to_text() in stdout
    assert max(len(line) for line in stdout.split("\nwrote ")[0].splitlines()) <= 100
    frame = fsapio.SafetyModel.from_json((out / "safety_model.json").read_text())
    assert frame.calibration == expected.frame["calibration"]
    rows = read_csv(out / "table.csv")
    assert {row["controller"] for row in rows} == {"apf", "fsa-apf"}
    width, height = png_size(out / "comparison.png")
    assert width > 300 and height > 200


def test_compare_a_scenario_file(tmp_path: Path) -> None:
    path = tmp_path / "short.toml"
    path.write_text(fsapio.Scenario.antipodal(n=4).with_parameters({"sim.duration": 5}).to_toml())
    ok(
        "compare",
        path,
        "--runs",
        "2",
        "--controllers",
        "apf",
        "--out",
        tmp_path / "c",
        "--no-figures",
        "--quiet",
    )
    table = json.loads((tmp_path / "c" / "table.json").read_text())
    assert table["scenario"] == "antipodal" and table["runs"] == 2


def test_score_on_runs_csv_gives_the_scores_the_run_recorded(tmp_path: Path) -> None:
    run = tmp_path / "run"
    ok("run", "paper", "--duration", "20", "--out", run, "--no-figures", "--quiet")
    recorded = fsapio.load(run / "trajectory.npz")
    out = tmp_path / "scores"
    stdout = ok(
        "score",
        run / "trajectory.csv",
        "--scenario",
        run / "scenario.toml",
        "--model",
        run / "safety_model.json",
        "--out",
        out,
    )
    assert "8 drones" in stdout
    rows = read_csv(out / "scores.csv")
    t, n = recorded.scores.shape
    assert len(rows) == t * n
    scores = np.array([float(r["score"]) for r in rows]).reshape(t, n)
    np.testing.assert_array_equal(scores, recorded.scores)
    zones = [r["zone"] for r in rows]
    names = np.array(["safe", "alert", "high-risk"])
    assert zones == names[recorded.zones.ravel()].tolist()
    columns = recorded.scenario.indicator_names  # with the closest-approach columns
    assert len(columns) == 12
    indicators = np.array([[float(r[name]) for name in columns] for r in rows])
    np.testing.assert_array_equal(indicators.reshape(t, n, -1), recorded.indicators)
    metrics = json.loads((out / "metrics.json").read_text())["metrics"]
    assert metrics["min_separation"] == recorded.metrics["min_separation"]
    assert png_size(out / "scores.png") == (900, 450)
    # without the cylinders the model's 12 features do not fit the log's 9
    done = fsapio_cli("score", run / "trajectory.csv", "--model", run / "safety_model.json")
    assert (done.returncode, done.stderr) == (
        2,
        f"fsapio: error: {run / 'safety_model.json'}: n_features: the model has 12 features; "
        "the indicator rows of this log have 9 (give --scenario with the cylinders the model "
        "was fitted with, or a model fitted with the same safety.columns)\n",
    )


def test_score_without_velocities_fits_its_own_frame(tmp_path: Path) -> None:
    log = tmp_path / "log.csv"
    lines = ["t,id,x,y,z"]
    for k in range(30):
        for i in range(4):
            lines.append(f"{k * 0.5},{i},{10.0 * k * (1 if i % 2 else -1)},{40.0 * i},60")
    log.write_text("\n".join(lines) + "\n")
    stdout = ok("score", log, "--out", tmp_path / "s", "--no-figures", "--perception-radius", "200")
    assert "velocities derived from positions" in stdout
    model = fsapio.SafetyModel.from_json((tmp_path / "s" / "safety_model.json").read_text())
    # R = 200 m is not the general frame's 300 m: the frame is fitted on the log (9 columns)
    assert model.n_features == 9 and model.name == "fitted"
    assert len(read_csv(tmp_path / "s" / "scores.csv")) == 120


def test_score_matches_an_offset_clock_and_reports_one_beyond_the_tolerance(
    tmp_path: Path,
) -> None:
    log = tmp_path / "log.csv"
    lines = ["t,id,x,y,z"]
    for k in range(10):
        for i in range(4):  # drone 2's clock reads 1 ms ahead
            lines.append(f"{k * 0.5 + (0.001 if i == 2 else 0.0)!r},{i},{k},{40.0 * i},60")
    log.write_text("\n".join(lines) + "\n")
    done = fsapio_cli("score", log, "--out", tmp_path / "a", "--no-figures")
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert "4 drones, 10 timestamps, 40 drone-steps scored" in done.stdout
    assert "10 rows matched to another drone's timestamp (within 0.125 s)" in done.stdout
    strict = fsapio_cli(
        "score", log, "--out", tmp_path / "b", "--no-figures", "--time-tolerance", "0.0005"
    )
    assert strict.returncode == 0, strict.stderr
    assert strict.stderr == (
        f"fsapio: warning: {log}: 10 of 40 rows match no other drone's timestamp within "
        "time_tolerance = 0.0005 s (rows by drone: '2': 10); each is scored as if its drone "
        "flew alone (degree 0). If a drone's clock is offset, give a larger time_tolerance "
        "(--time-tolerance)\n"
    )
    assert "4 drones, 20 timestamps" in strict.stdout
    refused = fsapio_cli("score", log, "--out", tmp_path / "c", "--time-tolerance", "-1")
    assert refused.returncode == 2
    assert "argument --time-tolerance: must be finite and >= 0; got -1" in refused.stderr


def test_score_the_shipped_flight_log(tmp_path: Path) -> None:
    """flight-logs/crossing.csv of ``fsapio examples`` (1 Hz, positions only, drone 3
    lost for 5 s)."""
    ok("examples", tmp_path / "ex")
    log = tmp_path / "ex" / "flight-logs" / "crossing.csv"
    stdout = ok("score", log, "--out", tmp_path / "s", "--no-figures")
    assert "10 drones, 241 timestamps, 2404 drone-steps scored" in stdout
    assert "6 drone-steps absent" in stdout
    rows = read_csv(tmp_path / "s" / "scores.csv")
    assert len(rows) == 2404
    assert not any(r["id"] == "3" and 10 <= float(r["t"]) <= 15 for r in rows)
    assert all(0.0 <= float(r["score"]) <= 1.0 for r in rows)


def write_bad_scenario(directory: Path, name: str, body: str) -> Path:
    path = directory / name
    path.write_text(body, encoding="utf-8")
    return path


GOOD = "[[drones]]\nposition = [0.0, 0.0, 60.0]\ngoal = [100.0, 0.0, 60.0]\n"

BAD_SCENARIOS = [
    ("dt.toml", GOOD + "[sim]\ndt = -1\n", "dt.toml: sim.dt: must be finite and > 0; got -1"),
    (
        "key.toml",
        "colour = 'red'\n" + GOOD,
        "key.toml: colour: unknown key; expected one of format, name, drones, formations, "
        "obstacles, sim, safety, apf, metrics, optimiser, filter, sense, comms, wind",
    ),
    (
        "theta.toml",
        GOOD + "[safety]\ntheta1 = 0.9\n",
        "theta.toml: safety.theta1: must be below safety.theta2; got theta1 = 0.9, theta2 = 0.7",
    ),
    (
        "radius.toml",
        GOOD + "[[obstacles]]\ncenter = [50, 50]\nradius = -2\nheight = 10\n",
        "radius.toml: obstacles[0].radius: must be > 0; got -2",
    ),
    (
        "inside.toml",
        GOOD + "[[obstacles]]\ncenter = [0, 0]\nradius = 5\nheight = 100\n",
        "inside.toml: drones[0].position: drone 0 starts inside obstacles[0] (clearance -5.000 m "
        "≤ body radius 1 m)",
    ),
    (
        "overlap.toml",
        GOOD + GOOD,
        "overlap.toml: drones[1].position: drone 1 starts 0 m from drone 0, closer than their "
        "body radii r_0 + r_1 (2 m)",
    ),
    (
        "type.toml",
        GOOD + "[optimiser]\npopulation = 'many'\n",
        "type.toml: optimiser.population: expected an integer; got a string",
    ),
    (
        "syntax.toml",
        "name = \n",
        "syntax.toml: invalid TOML at line 1, column 8: "
        "string values must be quoted, expected literal string",
    ),
]


@pytest.mark.parametrize(("name", "body", "message"), BAD_SCENARIOS)
def test_bad_scenario_files(tmp_path: Path, name: str, body: str, message: str) -> None:
    path = write_bad_scenario(tmp_path, name, body)
    done = fsapio_cli("run", name, "--no-figures", cwd=tmp_path)
    assert (done.returncode, done.stderr, done.stdout) == (2, f"fsapio: error: {message}\n", "")
    assert path.exists() and not (tmp_path / "out").exists()


CONTROLLERS = ", ".join(fsapio.CONTROLLER_NAMES)
BAD_ARGUMENTS = [
    (
        ["run", "nosuch"],
        "unknown scenario 'nosuch': neither a built-in (paper, antipodal, "
        "crossing, forest, corridor) nor an existing file",
    ),
    (["run", "missing.toml"], "missing.toml: No such file or directory"),
    (
        ["run", "paper", "--controller", "x"],
        f"argument --controller: unknown controller 'x'; the controllers are {CONTROLLERS} "
        "(see fsapio run --help)",
    ),
    (
        ["run", "paper", "--seed", "-1"],
        "argument --seed: must be >= 0; got -1 (see fsapio run --help)",
    ),
    (
        ["run", "paper", "--duration", "0"],
        "argument --duration: must be finite and > 0; got 0 (see fsapio run --help)",
    ),
    (
        ["run", "paper", "--format", "gif"],
        "argument --format: expected png or svg; got 'gif' (see fsapio run --help)",
    ),
    (["run"], "the following arguments are required: SCENARIO (see fsapio run --help)"),
    (
        ["compare", "paper", "--runs", "0"],
        "argument --runs: must be >= 1; got 0 (see fsapio compare --help)",
    ),
    (
        ["compare", "paper", "--controllers", "apf,apf"],
        "argument --controllers: expected distinct controller names; got 'apf,apf' (see fsapio "
        "compare --help)",
    ),
    (["score", "missing.csv"], "missing.csv: No such file or directory"),
    (["score", "log.csv", "--theta1", "0.8"], "theta1 (0.8) must be below theta2 (0.7)"),
    (
        ["score", "log.csv", "--perception-radius", "-3"],
        "argument --perception-radius: must be finite and > 0; got -3 (see fsapio score --help)",
    ),
    (
        ["score", "badlog.csv"],
        "badlog.csv: column 'speed': unknown column; expected t, id, x, y, "
        "z, vx, vy, vz, score, zone",
    ),
    (
        ["score", "log.csv", "--model", "log.csv"],
        "log.csv: invalid safety model JSON: expected ident at line 1 column 2",
    ),
]


@pytest.mark.parametrize(("args", "message"), BAD_ARGUMENTS)
def test_bad_arguments(tmp_path: Path, args: list[str], message: str) -> None:
    (tmp_path / "log.csv").write_text("t,id,x,y,z\n0,0,0,0,60\n0,1,50,0,60\n")
    (tmp_path / "badlog.csv").write_text("t,id,x,y,z,speed\n0,0,0,0,60,3\n")
    done = fsapio_cli(*args, cwd=tmp_path)
    assert (done.returncode, done.stderr) == (2, f"fsapio: error: {message}\n")


def test_an_unknown_command_and_no_command() -> None:
    done = fsapio_cli("frobnicate")
    assert done.returncode == 2
    assert done.stderr.startswith("fsapio: error: argument COMMAND: invalid choice: 'frobnicate'")
    assert done.stderr.count("\n") == 1
    done = fsapio_cli()
    assert done.returncode == 2 and done.stderr.startswith("usage: fsapio")


@pytest.mark.skipif(os.name != "posix", reason="SIGINT to a child process")
def test_ctrl_c_stops_cleanly_with_status_130(tmp_path: Path) -> None:
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "fsapio",
            "compare",
            "paper",
            "--runs",
            "60",
            "--controllers",
            "pio",
            "--out",
            str(tmp_path / "c"),
            "--quiet",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    wait_until_handled(process.pid)  # a signal during `import fsapio` is Python's to handle
    time.sleep(1.0)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert stderr == "fsapio: interrupted by SIGINT; no partial result folder is left\n"
    assert list(tmp_path.iterdir()) == []  # neither the folder nor a partial sibling
