"""simulate's recording: record_every thins exactly, record= selects arrays, the memory
budget is checked before anything runs."""

import numpy as np
import pytest

import fsapio


@pytest.fixture(scope="module")
def scenario():
    return fsapio.Scenario.paper(seed=2).with_parameters({"sim.duration": 20.0})


@pytest.fixture(scope="module")
def full(scenario):
    return fsapio.simulate(scenario, "fsa-apf", seed=1, record_every=1)


@pytest.mark.parametrize("every", [1, 3, 7, 400, 401, 10**9])
def test_record_every_keeps_exactly_every_kth_step_of_the_full_recording(scenario, full, every):
    thin = fsapio.simulate(scenario, "fsa-apf", seed=1, record_every=every)
    steps = len(full.times) - 1
    assert len(thin.times) == steps // every + 1
    for name in ("times", *fsapio.RECORDED_ARRAYS):
        np.testing.assert_array_equal(getattr(thin, name), getattr(full, name)[::every])
    assert thin.metrics == full.metrics  # the metrics see every step whatever is recorded


def test_record_selects_the_arrays_and_the_rest_are_none(scenario, full, tmp_path):
    run = fsapio.simulate(scenario, "fsa-apf", seed=1, record_every=5, record=("positions",))
    assert run.record == ("positions",)
    assert run.velocities is None and run.scores is None and run.indicators is None
    assert run.zones is None
    np.testing.assert_array_equal(run.positions, full.positions[::5])
    assert run.metrics == full.metrics
    back = fsapio.load(run.save(tmp_path / "thin.npz"))
    assert back.record == ("positions",) and back.velocities is None
    np.testing.assert_array_equal(back.positions, run.positions)
    assert "steps=81" in repr(back)
    only_times = fsapio.simulate(scenario, "apf", record_every=10, record=())
    assert only_times.record == () and only_times.times.shape == (41,)
    assert fsapio.simulate(scenario, "apf", record_every=10, record="scores").record == ("scores",)


def test_recording_bytes_is_the_size_of_the_recorded_arrays(scenario):
    for every, record in [(1, "all"), (3, ("positions", "zones")), (7, ("indicators",))]:
        run = fsapio.simulate(scenario, "apf", record_every=every, record=record)
        recorded = sum(getattr(run, name).nbytes for name in ("times", *run.record))
        assert fsapio.recording_bytes(scenario, every, record) == recorded


def test_the_budget_error_states_the_estimate_and_the_budget(scenario):
    estimate = fsapio.recording_bytes(scenario, 2)
    with pytest.raises(ValueError, match=rf"would take {estimate} bytes .* budget is 1000 bytes"):
        fsapio.simulate(scenario, "apf", record_every=2, max_recording_bytes=1000)
    fsapio.simulate(scenario, "apf", record_every=2, max_recording_bytes=estimate)  # fits exactly
    assert fsapio.DEFAULT_MAX_RECORDING_BYTES == 2 * 1024**3


def test_the_budget_error_fires_before_anything_runs():
    # 20 000 drones for 10⁵ steps: the calibration run alone would take hours, and the
    # full recording would be ≈ 2.4 TB. The error must come at once.
    big = fsapio.Scenario.antipodal(n=20_000, radius=20_000.0).with_parameters(
        {"sim.duration": 5000.0}
    )
    with pytest.raises(
        ValueError, match=r"max_recording_bytes: the recording would take \d+ bytes"
    ):
        fsapio.simulate(big, "fsa-apf")
    with pytest.raises(ValueError, match="budget is 1000000 bytes"):
        fsapio.simulate(
            big, "apf", record_every=1000, record=("positions",), max_recording_bytes=10**6
        )


def test_recording_arguments_are_checked(scenario):
    with pytest.raises(ValueError, match="record: unknown array 'speed'"):
        fsapio.simulate(scenario, record=("positions", "speed"))
    with pytest.raises(TypeError, match="record must be 'all' or a sequence"):
        fsapio.simulate(scenario, record=3)
    with pytest.raises(ValueError, match="max_recording_bytes must be >= 0"):
        fsapio.simulate(scenario, max_recording_bytes=-1)
    with pytest.raises(TypeError, match="max_recording_bytes must be an int"):
        fsapio.simulate(scenario, max_recording_bytes=1e9)
