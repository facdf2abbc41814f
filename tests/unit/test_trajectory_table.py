"""SimResult.to_arrow / to_pandas: the long table of a run's recorded arrays, checked
against the arrays themselves, and read back as a flight log."""

from __future__ import annotations

import numpy as np
import pyarrow.parquet as pq
import pytest

import fsapio
from fsapio.flight_log import read_flight_log


@pytest.fixture(scope="module")
def run():
    scenario = fsapio.Scenario.antipodal(6, radius=60.0, seed=1)
    scenario = scenario.with_parameters({"sim.duration": 8.0})
    record = ("positions", "velocities", "scores", "zones", "indicators")
    return fsapio.simulate(scenario, "fsa-apf", seed=1, record=record)


def test_rows_are_the_recorded_arrays_step_major(run):
    table = run.to_arrow()
    steps, drones = len(run.times), run.scenario.n_drones
    assert table.num_rows == steps * drones
    assert table.column_names[:8] == ["t", "id", "x", "y", "z", "vx", "vy", "vz"]
    t = table["t"].to_numpy().reshape(steps, drones)
    np.testing.assert_array_equal(t, np.repeat(run.times[:, None], drones, axis=1))
    ids = table["id"].to_numpy().reshape(steps, drones)
    np.testing.assert_array_equal(ids, np.tile(np.arange(drones), (steps, 1)))
    for k, axis in enumerate("xyz"):
        got = table[axis].to_numpy().reshape(steps, drones)
        np.testing.assert_array_equal(got, run.positions[:, :, k])
        got = table["v" + axis].to_numpy().reshape(steps, drones)
        np.testing.assert_array_equal(got, run.velocities[:, :, k])
    np.testing.assert_array_equal(table["score"].to_numpy().reshape(steps, drones), run.scores)
    np.testing.assert_array_equal(table["zone"].to_numpy().reshape(steps, drones), run.zones)
    for k, name in enumerate(fsapio.INDICATOR_NAMES):
        got = table[name].to_numpy().reshape(steps, drones)
        np.testing.assert_array_equal(got, run.indicators[:, :, k])


def test_only_the_recorded_arrays_become_columns():
    scenario = fsapio.Scenario.antipodal(4, radius=50.0, seed=0)
    scenario = scenario.with_parameters({"sim.duration": 2.0})
    run = fsapio.simulate(scenario, "apf", seed=0, record=("positions",))
    assert run.to_arrow().column_names == ["t", "id", "x", "y", "z"]


def test_the_position_columns_read_back_as_a_flight_log(run, tmp_path):
    path = tmp_path / "run.parquet"
    pq.write_table(run.to_arrow().select(["t", "id", "x", "y", "z", "vx", "vy", "vz"]), path)
    log = read_flight_log(path)
    np.testing.assert_allclose(log.times, run.times)
    np.testing.assert_allclose(log.positions, run.positions)
    np.testing.assert_allclose(log.velocities, run.velocities)


def test_to_pandas_is_the_same_table(run):
    pytest.importorskip("pandas")
    frame = run.to_pandas()
    assert list(frame.columns) == run.to_arrow().column_names
    assert len(frame) == len(run.times) * run.scenario.n_drones
