"""``fsapio score`` lean and bounded: its peak memory per row within the bound the
up-front check uses, a log beyond the memory it may use refused before it is read
(naming the file, the need and the limit), a grid too large for memory refused before
it is allocated, scores.csv written by blocks that read back exactly, and the frame
fitted on the log itself scoring the indicators as a second evaluation would."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
import pytest

import fsapio
from fsapio.cli import main
from fsapio.cli.score import SCORE_BYTES_PER_ROW, byte_count, rescored, score_log
from fsapio.flight_log import UnmatchedRowsWarning, memory, read_flight_log

PARAMETERS = {"safety.perception_radius": 300.0, "safety.theta1": 0.3, "safety.theta2": 0.7}
LINUX = sys.platform.startswith("linux") and Path("/proc/self/clear_refs").exists()


def write_log(path: Path, drones: int, steps: int, side: float = 5000.0, seed: int = 0) -> Path:
    """Straight lines at 10 Hz in a cube of ``side`` m, positions only."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(-side / 2, side / 2, (drones, 3))
    velocity = rng.uniform(-5.0, 5.0, (drones, 3))
    t = 0.1 * np.arange(steps)
    p = start[None] + velocity[None] * t[:, None, None]
    table = np.column_stack(
        [np.repeat(t, drones), np.tile(np.arange(drones), steps), p.reshape(-1, 3)]
    )
    with open(path, "w") as handle:
        handle.write("t,id,x,y,z\n")
        np.savetxt(handle, table, fmt=["%.10g", "%d", "%.3f", "%.3f", "%.3f"], delimiter=",")
    return path


@pytest.mark.skipif(not LINUX, reason="peak memory from /proc (Linux)")
def test_score_peak_memory_per_row_is_within_the_bound_of_the_check(tmp_path: Path) -> None:
    # 300 000 rows: large enough that the per-row part dominates the fixed one.
    log = write_log(tmp_path / "log.csv", drones=300, steps=1000)
    worker = textwrap.dedent(
        """
        import json, sys
        import numpy, pyarrow, pyarrow.csv, pyarrow.compute
        import fsapio, fsapio.cli, fsapio.cli.score

        def field(name):
            for line in open("/proc/self/status"):
                if line.startswith(name):
                    return int(line.split()[1]) * 1024

        open("/proc/self/clear_refs", "w").write("5")
        before = field("VmRSS:")
        status = fsapio.cli.main(["score", sys.argv[1], "--out", sys.argv[2], "--no-figures",
                                  "--quiet"])
        print(json.dumps({"status": status, "peak": field("VmHWM:") - before}))
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", worker, str(log), str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    measured = json.loads(done.stdout)
    assert measured["status"] == 0
    rows = 300 * 1000
    assert 0 < measured["peak"] <= SCORE_BYTES_PER_ROW * rows, measured["peak"] / rows


def test_a_log_beyond_max_memory_is_refused_before_it_is_read(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = write_log(tmp_path / "log.csv", drones=20, steps=1000)
    with open(log, "a") as handle:  # a bad cell at the end: never reached
        handle.write("100.0,0,x,0,0\n")
    out = tmp_path / "out"
    status = main(["score", str(log), "--out", str(out), "--max-memory", "1M"])
    err = capsys.readouterr().err
    assert status == 2
    rows = memory.estimated_rows(log)
    assert err == (
        f"fsapio: error: {log}: about {rows} rows (scoring holds the whole log: about "
        f"{SCORE_BYTES_PER_ROW} B a row) need about "
        f"{memory.format_bytes(rows * SCORE_BYTES_PER_ROW)}; 1 MB are available "
        "(--max-memory)\n"
    )
    assert not out.exists()
    # with enough memory it is read, and the bad cell is found
    status = main(["score", str(log), "--out", str(out), "--max-memory", "4G"])
    assert status == 2 and "column 'x'" in capsys.readouterr().err


def test_estimated_rows_of_csv_and_parquet(tmp_path: Path) -> None:
    csv_log = write_log(tmp_path / "log.csv", drones=50, steps=1000)
    assert abs(memory.estimated_rows(csv_log) - 50_001) <= 0.05 * 50_001
    small = write_log(tmp_path / "small.csv", drones=2, steps=3)
    assert memory.estimated_rows(small) == 7  # the header and six rows: all counted
    table = pacsv.read_csv(csv_log)
    pq.write_table(table, tmp_path / "log.parquet")
    assert memory.estimated_rows(tmp_path / "log.parquet") == 50_000


def test_a_grid_too_large_for_memory_is_refused_before_it_is_allocated(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # 400 drones each logged at its own 5 instants: 2 000 rows, a 2 000 × 400 grid
    lines = ["t,id,x,y,z"]
    for i in range(400):
        lines += [f"{i * 5 + k},{i},{10.0 * i},{k},50" for k in range(5)]
    path = tmp_path / "sparse.csv"
    path.write_text("\n".join(lines) + "\n")
    monkeypatch.setattr(memory, "available_memory", lambda: 10_000_000)
    with pytest.raises(fsapio.ConfigError) as caught:
        read_flight_log(path, time_tolerance=0)
    need = memory.format_bytes(2000 * 400 * memory.GRID_BYTES_PER_CELL)
    assert str(caught.value) == (
        f"{path}: its 2000 timestamps × 400 drones (a grid of 800000 drone-steps, 2000 of "
        f"them logged) need about {need}; 10 MB are available (split the log by time or by "
        "drone, or resample it to fewer timestamps)"
    )
    monkeypatch.setattr(memory, "available_memory", lambda: None)  # unknown: no check
    with pytest.warns(UnmatchedRowsWarning):  # every drone alone: each at its own instants
        assert read_flight_log(path, time_tolerance=0).present.sum() == 2000


@pytest.mark.skipif(not LINUX, reason="RLIMIT_AS and /proc (Linux)")
def test_available_memory_sees_an_address_space_limit() -> None:
    worker = textwrap.dedent(
        """
        import resource
        from fsapio.flight_log import memory
        size = memory._fields("/proc/self/status")["VmSize"]
        resource.setrlimit(resource.RLIMIT_AS, (size + 200_000_000, resource.RLIM_INFINITY))
        print(memory.available_memory())
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", worker], capture_output=True, text=True, check=True, timeout=60
    )
    assert 0 <= int(done.stdout) <= 200_000_000


def test_running_out_of_memory_while_scoring_names_the_log(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    log = write_log(tmp_path / "log.csv", drones=3, steps=20)

    def exhausted(*args: object, **kwargs: object) -> None:
        raise MemoryError

    monkeypatch.setattr("fsapio.cli.score.score_log", exhausted)
    assert main(["score", str(log), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    assert capsys.readouterr().err == (
        f"fsapio: error: {log}: ran out of memory while scoring (about {SCORE_BYTES_PER_ROW} "
        "B a row of the log are needed); split the log by time\n"
    )


def test_byte_count() -> None:
    assert [byte_count(t) for t in ("123", "500M", "4G", "4gb", "1.5k")] == [
        123,
        500_000_000,
        4_000_000_000,
        4_000_000_000,
        1500,
    ]
    for bad in ("", "G", "-1M", "0", "nan", "1X"):
        with pytest.raises(argparse.ArgumentTypeError, match=r"size|at least 1 byte"):
            byte_count(bad)


def test_a_frame_fitted_on_the_log_scores_as_a_second_evaluation_would(
    tmp_path: Path,
) -> None:
    log = read_flight_log(write_log(tmp_path / "log.csv", drones=12, steps=200, side=400.0))
    result, model = score_log(log, PARAMETERS, None, fit_on_log=True)
    assert model.calibration == "min-max"
    again, _ = score_log(log, PARAMETERS, model)  # one evaluation in the fitted frame
    np.testing.assert_array_equal(result.scores, again.scores)
    np.testing.assert_array_equal(result.zones, again.zones)
    np.testing.assert_array_equal(result.indicators, again.indicators)
    assert result.metrics == again.metrics  # the four frame metrics to the bit
    assert len(np.unique(result.zones)) > 1  # the zones are not all one
    # rescoring with other thresholds moves the zone shares as the core would
    shifted = rescored(again, model, 0.1, 0.2)
    scenario = fsapio.Scenario(
        log.positions[0],
        log.velocities[0],
        goals=log.positions[-1],
        parameters={**PARAMETERS, "safety.theta1": 0.1, "safety.theta2": 0.2,
                    "sim.duration": float(log.times[-1])},
        name="log",
    )  # fmt: skip
    direct = fsapio.evaluate(scenario, log.times, log.positions, log.velocities, model)
    np.testing.assert_array_equal(shifted.zones, direct.zones)
    for name in ("safety_score", "zone_safe", "zone_alert", "zone_high_risk"):
        assert shifted.metrics[name] == direct.metrics[name], name


def test_scores_csv_reads_back_exactly_with_ids_that_need_quotes(tmp_path: Path) -> None:
    lines = ["t,id,x,y,z"]
    for k in range(30):
        for i, name in enumerate(["a,b", 'say "hi"', "plain"]):
            quoted = '"' + name.replace('"', '""') + '"'
            lines.append(f"{k * 0.1!r},{quoted},{3.0 * k + 40 * i},{0.5 * i * k},60")
    path = tmp_path / "log.csv"
    path.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    assert main(["score", str(path), "--out", str(out), "--no-figures", "--quiet"]) == 0
    log = read_flight_log(path)
    result, _ = score_log(log, {}, None)
    table = pacsv.read_csv(
        out / "scores.csv", convert_options=pacsv.ConvertOptions(column_types={"id": pa.string()})
    )
    order = [log.ids.index(i) for i in table["id"].to_pylist()]
    steps = np.searchsorted(log.times, table["t"].to_numpy())
    np.testing.assert_array_equal(table["score"].to_numpy(), result.scores[steps, order])
    np.testing.assert_array_equal(
        table["clustering"].to_numpy(),
        result.indicators[steps, order, fsapio.INDICATOR_NAMES.index("clustering")],
    )
    assert table.column_names[:4] == ["t", "id", "score", "zone"]
    assert set(table["id"].to_pylist()) == {"a,b", 'say "hi"', "plain"}


def test_the_frame_is_named_in_the_summary_metrics_and_manifest(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = write_log(tmp_path / "log.csv", drones=4, steps=30, side=300.0)
    # by default the general frame, the frame runs score in
    assert main(["score", str(log), "--out", str(tmp_path / "g"), "--no-figures"]) == 0
    assert "frame: the general frame general-1 (calibration danger-weighted" in (
        capsys.readouterr().out
    )
    general = json.loads((tmp_path / "g" / "metrics.json").read_text())["frame"]
    assert general["source"] == "general" and general["name"] == "general-1"
    assert general["fitted_rows"] is None
    argv = ["score", str(log), "--out", str(tmp_path / "a"), "--no-figures", "--fit-on-log"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "frame: fitted on this log itself (120 indicator rows" in out
    assert "not comparable with another log's or a run's; give --model" in out
    fitted = json.loads((tmp_path / "a" / "metrics.json").read_text())["frame"]
    assert fitted["source"] == "this log" and fitted["fitted_rows"] == 120
    assert fitted["calibration"] == "min-max"
    model = tmp_path / "a" / "safety_model.json"
    args = ["score", str(log), "--out", str(tmp_path / "b"), "--model", str(model), "--no-figures"]
    assert main(args) == 0
    assert f"frame: --model {model} (calibration min-max" in capsys.readouterr().out
    manifest = json.loads((tmp_path / "b" / "manifest.json").read_text())
    assert manifest["frame"]["source"] == "model" and manifest["frame"]["file"] == str(model)
