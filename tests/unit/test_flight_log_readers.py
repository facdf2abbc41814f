"""The block reader of flight logs (pyarrow) against the exact line-by-line reader:
same arrays, same counts, same errors; BOM, CRLF and Parquet logs."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fsapio
from fsapio import flight_log
from fsapio.flight_log import read_flight_log, read_flight_log_python


def same(a: flight_log.FlightLog, b: flight_log.FlightLog) -> None:
    np.testing.assert_array_equal(a.times, b.times)
    assert a.ids == b.ids
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.velocities, b.velocities)
    np.testing.assert_array_equal(a.present, b.present)
    assert (a.skipped_rows, a.duplicate_rows, a.derived_velocities) == (
        b.skipped_rows,
        b.duplicate_rows,
        b.derived_velocities,
    )
    assert (a.time_tolerance, a.aligned_rows, a.unmatched_rows) == (
        b.time_tolerance,
        b.aligned_rows,
        b.unmatched_rows,
    )


def outcome(reader, path: Path):
    """(log, error, warnings): the log or the ConfigError's message, and the
    UnmatchedRowsWarning messages issued."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", flight_log.UnmatchedRowsWarning)
        try:
            log, error = reader(path), None
        except fsapio.ConfigError as err:
            log, error = None, str(err)
    return log, error, [str(w.message) for w in caught]


CELLS = st.sampled_from(["0", "1.5", "-2", "1e3", "", "nan", "inf", " 3 ", "7"])
IDS = st.sampled_from(["0", "1", "2", "10", "a", "", " 1 "])


@settings(max_examples=60, deadline=None)
@given(
    rows=st.lists(
        st.tuples(st.sampled_from(["0", "1", "2", "0.5"]), IDS, CELLS, CELLS, CELLS), max_size=25
    ),
    velocities=st.booleans(),
    crlf=st.booleans(),
    bom=st.booleans(),
    blank=st.booleans(),
)
def test_block_reader_equals_the_exact_reader(tmp_path_factory, rows, velocities, crlf, bom, blank):
    header = "t,id,x,y,z" + (",vx,vy,vz" if velocities else "")
    lines = [header]
    for k, (t, drone, x, y, z) in enumerate(rows):
        lines.append(",".join([t, drone, x, y, z] + ([x, z, y] if velocities else [])))
        if blank and k % 5 == 2:
            lines.append("" if k % 2 else ",,,,")
    end = "\r\n" if crlf else "\n"
    path = tmp_path_factory.mktemp("log") / "log.csv"
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + (end.join(lines) + end).encode())
    fast, fast_error, fast_warnings = outcome(read_flight_log, path)
    exact, exact_error, exact_warnings = outcome(read_flight_log_python, path)
    assert fast_error == exact_error
    assert fast_warnings == exact_warnings
    if exact is not None:
        same(fast, exact)
        assert len(exact_warnings) == (exact.unmatched_rows > 0)


def test_bom_and_crlf_are_read(tmp_path: Path) -> None:
    text = "t,id,x,y,z\r\n0,0,1,2,3\r\n0,1,9,2,3\r\n1,0,2,2,3\r\n1,1,8,2,3\r\n"
    path = tmp_path / "log.csv"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    log = read_flight_log(path)
    assert log.ids == ("0", "1") and log.complete
    np.testing.assert_array_equal(log.positions[1, 1], [8.0, 2.0, 3.0])


def test_a_parquet_log_equals_its_csv(tmp_path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    text = "t,id,x,y,z\n1,b,6,0,0\n0,a,0,0,0\n0,b,5,0,0\n1,a,nan,0,0\n0,a,0,0,0\n"
    csv_path = tmp_path / "log.csv"
    csv_path.write_text(text)
    table = pa.table(
        {
            "t": [1.0, 0.0, 0.0, 1.0, 0.0],
            "id": ["b", "a", "b", "a", "a"],
            "x": [6.0, 0.0, 5.0, float("nan"), 0.0],
            "y": [0, 0, 0, 0, 0],  # integers are numbers too
            "z": [0.0, 0.0, 0.0, None, 0.0],
        }
    )
    pq.write_table(table, tmp_path / "log.parquet")
    # at t = 1 only b is left (a's row has a NaN): scored alone, and said so
    with pytest.warns(flight_log.UnmatchedRowsWarning, match="1 of 3 rows"):
        parquet = read_flight_log(tmp_path / "log.parquet")
    with pytest.warns(flight_log.UnmatchedRowsWarning, match="1 of 3 rows"):
        same(parquet, read_flight_log(csv_path))
    assert parquet.skipped_rows == 1 and parquet.duplicate_rows == 1


def test_parquet_errors_name_rows_and_columns(tmp_path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = tmp_path / "bad.parquet"
    pq.write_table(pa.table({"t": [0.0], "id": ["a"], "x": [1.0], "y": [2.0]}), path)
    with pytest.raises(fsapio.ConfigError, match="column 'z': missing"):
        read_flight_log(path)
    pq.write_table(
        pa.table({"t": [0.0, 0.0], "id": [1, 1], "x": [1.0, 2.0], "y": [2.0] * 2, "z": [0.0] * 2}),
        path,
    )
    with pytest.raises(fsapio.ConfigError) as caught:
        read_flight_log(path)
    assert str(caught.value) == (
        f"{path}: row 2: duplicate row for t = 0.0, id = '1' that differs from row 1"
    )
    pq.write_table(
        pa.table({"t": ["0", "x1"], "id": ["a", "b"], "x": [1.0] * 2, "y": [2.0] * 2,
                  "z": [0.0] * 2}), path)  # fmt: skip
    with pytest.raises(fsapio.ConfigError, match=r"row 2, column 't': not a number: 'x1'"):
        read_flight_log(path)


def test_blocks_smaller_than_the_file_give_the_same_log(tmp_path: Path, monkeypatch) -> None:
    rng = np.random.default_rng(3)
    lines = ["t,id,x,y,z"]
    for k in rng.permutation(400):
        lines.append(f"{k // 8},{k % 8},{rng.normal():.6f},{rng.normal():.6f},{k}")
    path = tmp_path / "log.csv"
    path.write_text("\n".join(lines) + "\n")
    whole = read_flight_log(path)
    monkeypatch.setattr(flight_log.arrow, "BLOCK_BYTES", 256)  # about 10 rows a block
    same(read_flight_log(path), whole)
    same(read_flight_log_python(path), whole)


def test_a_clean_log_does_not_need_the_exact_reader(tmp_path: Path, monkeypatch) -> None:
    result = fsapio.simulate(fsapio.Scenario.antipodal(n=4).with_parameters({"sim.duration": 2}))
    from fsapio.cli.run import write_trajectory_csv

    path = write_trajectory_csv(result, tmp_path / "trajectory.csv")
    exact = read_flight_log_python(path)

    def refuse(path, time_tolerance):
        raise AssertionError("fell back to the line reader")

    monkeypatch.setattr(flight_log.arrow, "read_lines", refuse)
    same(read_flight_log(path), exact)


def test_derived_velocities_of_complete_and_gappy_drones_match_a_per_drone_gradient() -> None:
    rng = np.random.default_rng(2)
    times = np.cumsum(rng.uniform(0.1, 1.0, 12))
    positions = rng.normal(size=(12, 5, 3))
    present = np.ones((12, 5), dtype=bool)
    present[3:5, 1] = False
    present[7, 4] = False
    positions[~present] = np.nan
    v = flight_log.derive_velocities(times, positions, present)
    for i in (0, 2, 3):
        expected = np.gradient(positions[:, i], times, axis=0, edge_order=1)
        np.testing.assert_array_equal(v[:, i], expected)
    np.testing.assert_array_equal(
        v[5:, 1], np.gradient(positions[5:, 1], times[5:], axis=0, edge_order=1)
    )
    assert np.isnan(v[3:5, 1]).all()
