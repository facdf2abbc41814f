"""Flight logs (fsapio.flight_log) and their scoring (fsapio.cli.score): the layout of
``fsapio run``, derived velocities, and every fault of a real log handled as documented."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fsapio
from fsapio.cli.run import write_trajectory_csv
from fsapio.cli.score import score_log
from fsapio.flight_log import derive_velocities, read_flight_log

PARAMETERS = {"safety.perception_radius": 300.0, "safety.theta1": 0.3, "safety.theta2": 0.7}


def write(tmp_path: Path, text: str, name: str = "log.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def error_of(path: Path) -> str:
    with pytest.raises(fsapio.ConfigError) as caught:
        read_flight_log(path)
    return str(caught.value)


def test_a_runs_csv_reads_back_exactly(tmp_path: Path) -> None:
    result = fsapio.simulate(fsapio.Scenario.antipodal(n=5).with_parameters({"sim.duration": 3}))
    path = write_trajectory_csv(result, tmp_path / "trajectory.csv")
    log = read_flight_log(path)
    assert log.ids == ("0", "1", "2", "3", "4") and log.complete
    assert not log.derived_velocities and log.skipped_rows == log.duplicate_rows == 0
    np.testing.assert_array_equal(log.times, result.times)
    np.testing.assert_array_equal(log.positions, result.positions)
    np.testing.assert_array_equal(log.velocities, result.velocities)
    scored, _ = score_log(log, PARAMETERS, result.safety_model)
    np.testing.assert_array_equal(scored.scores, result.scores)


def test_rows_in_any_order_and_columns_in_any_order(tmp_path: Path) -> None:
    a = read_flight_log(write(tmp_path, "t,id,x,y,z\n0,a,0,0,0\n0,b,5,0,0\n1,a,1,0,0\n1,b,6,0,0\n"))
    b = read_flight_log(
        write(tmp_path, "z,id,t,y,x\n0,b,1,0,6\n0,a,1,0,1\n0,b,0,0,5\n0,a,0,0,0\n", "b.csv")
    )
    np.testing.assert_array_equal(a.positions, b.positions)
    assert a.ids == b.ids == ("a", "b")


def test_numeric_ids_are_ordered_numerically(tmp_path: Path) -> None:
    log = read_flight_log(write(tmp_path, "t,id,x,y,z\n0,10,0,0,0\n0,9,5,0,0\n0,100,9,0,0\n"))
    assert log.ids == ("9", "10", "100")


def test_velocities_are_derived_by_finite_differences(tmp_path: Path) -> None:
    times = [0.0, 0.5, 1.5, 2.0, 4.0]
    lines = ["t,id,x,y,z"] + [f"{t},0,{3 * t},{-2 * t},{t * t}" for t in times]
    log = read_flight_log(write(tmp_path, "\n".join(lines) + "\n"))
    assert log.derived_velocities
    np.testing.assert_allclose(log.velocities[:, 0, 0], 3.0, rtol=1e-12)
    np.testing.assert_allclose(log.velocities[:, 0, 1], -2.0, rtol=1e-12)
    expected_z = np.gradient(np.square(times), times, edge_order=1)
    np.testing.assert_allclose(log.velocities[:, 0, 2], expected_z, rtol=1e-12)
    # interior points of a quadratic are exact with second-order differences
    np.testing.assert_allclose(log.velocities[1:-1, 0, 2], 2 * np.array(times[1:-1]), rtol=1e-12)


def test_a_drone_that_disappears_is_scored_only_where_present(tmp_path: Path) -> None:
    rows = ["t,id,x,y,z"]
    for k in range(6):
        for i in range(3):
            if i == 2 and k in (2, 3):
                continue  # drone 2 drops out at t = 2, 3 and comes back
            rows.append(f"{k},{i},{10 * k + 30 * i},{20 * i},60")
    log = read_flight_log(write(tmp_path, "\n".join(rows) + "\n"))
    assert not log.complete
    assert log.present[:, 2].tolist() == [True, True, False, False, True, True]
    assert np.isnan(log.positions[2, 2]).all()
    # velocities of each presence run on their own: exact 10 m/s along x
    np.testing.assert_allclose(log.velocities[log.present][:, 0], 10.0)
    # 9 columns: the eight and closest_approach (the default safety.columns)
    model = fsapio.SafetyModel.fit(np.random.default_rng(0).uniform(0, 1, (50, 9)))
    result, _ = score_log(log, PARAMETERS, model)
    assert np.isnan(result.scores[2:4, 2]).all() and (result.zones[2:4, 2] == -1).all()
    # at t = 2 only drones 0 and 1 count as each other's neighbours
    alone = fsapio.evaluate(
        fsapio.Scenario(log.positions[2, :2], log.velocities[2, :2], goals=log.positions[2, :2]),
        log.times[2:3],
        log.positions[2:3, :2],
        log.velocities[2:3, :2],
        model,
    )
    np.testing.assert_array_equal(result.scores[2, :2], alone.scores[0])
    assert np.isfinite(result.scores[log.present]).all()


def test_duplicates_identical_are_dropped_differing_are_errors(tmp_path: Path) -> None:
    log = read_flight_log(write(tmp_path, "t,id,x,y,z\n0,0,1,2,3\n0,1,9,2,3\n0,0,1,2,3\n"))
    assert log.duplicate_rows == 1 and log.positions.shape == (1, 2, 3)
    path = write(tmp_path, "t,id,x,y,z\n0,0,1,2,3\n0,1,9,2,3\n0,0,1,2,4\n", "dup.csv")
    assert error_of(path) == (
        f"{path}: line 4: duplicate row for t = 0.0, id = '0' that differs from line 2"
    )


def test_nan_and_empty_cells_skip_the_row(tmp_path: Path) -> None:
    log = read_flight_log(
        write(tmp_path, "t,id,x,y,z\n0,0,1,2,3\n0,1,nan,2,3\n0,2,,2,3\n0,3,inf,0,0\n0,4,50,2,3\n")
    )
    assert log.skipped_rows == 3 and log.ids == ("0", "4")


BAD_LOGS = [
    ("", "{path}: empty file; expected a header line naming the columns"),
    ("t,id,x,y\n0,0,1,2\n", "{path}: column 'z': missing; the header must name t, id, x, y, z"),
    (
        "t,id,x,y,z,speed\n",
        "{path}: column 'speed': unknown column; expected t, id, x, y, z, vx, vy, vz, score, zone",
    ),
    ("t,id,x,y,z,vx,vy\n", "{path}: column 'vz': missing; give vx, vy, vz or none of them"),
    ("t,id,x,x,y,z\n", "{path}: column 'x': appears twice in the header"),
    ("t,id,x,y,z\n0,0,1,2\n", "{path}: line 2: has 4 cells; the header names 5"),
    ("t,id,x,y,z\n0,0,1,abc,3\n", "{path}: line 2, column 'y': not a number: 'abc'"),
    ("t,id,x,y,z\n0,0,nan,1,1\n", "{path}: no usable rows (every row is empty or has NaN cells)"),
    (
        "t,id,x,y,z\n0,0,1,2,3\n\n0,1,5,-1e308,0\n",
        "{path}: line 4, column 'y': -1e+308 is beyond the coordinate limit ±1e+09 (m, m/s)",
    ),
    (
        "t,id,x,y,z,vx,vy,vz\n0,0,1,2,3,0,0,2e9\n",
        "{path}: line 2, column 'vz': 2000000000.0 is beyond the coordinate limit ±1e+09 (m, m/s)",
    ),
]


@pytest.mark.parametrize(("text", "message"), BAD_LOGS)
def test_bad_logs(tmp_path: Path, text: str, message: str) -> None:
    path = write(tmp_path, text)
    assert error_of(path) == message.format(path=path)


def test_a_missing_file_is_a_config_error(tmp_path: Path) -> None:
    assert error_of(tmp_path / "none.csv") == f"{tmp_path / 'none.csv'}: No such file or directory"


def test_derive_velocities_of_a_lone_sample_is_zero() -> None:
    positions = np.array([[[1.0, 2.0, 3.0]], [[np.nan] * 3], [[5.0, 5.0, 5.0]]])
    present = np.array([[True], [False], [True]])
    v = derive_velocities(np.array([0.0, 1.0, 2.0]), positions, present)
    assert v[0, 0].tolist() == [0.0, 0.0, 0.0] and np.isnan(v[1, 0]).all()
