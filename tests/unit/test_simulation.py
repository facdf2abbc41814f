"""fsapio.Simulation: stepping equals simulate, external accelerations, errors."""

import threading

import numpy as np
import pytest

import fsapio


@pytest.fixture(scope="module")
def scenario():
    return fsapio.Scenario.antipodal(n=12, radius=150.0, seed=3, noise=1.0).with_parameters(
        {"sim.duration": 10.0}
    )


@pytest.fixture(scope="module")
def frame(scenario):
    return fsapio.simulate(scenario, "apf", record_every=10**6).safety_model


@pytest.mark.parametrize("controller", ["apf", "fsa-apf", "fsa-pio"])
def test_stepping_n_times_equals_simulate_exactly(scenario, frame, controller):
    run = fsapio.simulate(scenario, controller, seed=5, record_every=1, safety_model=frame)
    sim = fsapio.Simulation(scenario, controller, seed=5, safety_model=frame)
    np.testing.assert_array_equal(sim.positions, run.positions[0])
    for k in (1, 2, 7, 40):
        sim.step(k - sim.step_index)
        assert sim.step_index == k
        assert sim.time == run.times[k]
        np.testing.assert_array_equal(sim.positions, run.positions[k])
        np.testing.assert_array_equal(sim.velocities, run.velocities[k])
        np.testing.assert_array_equal(sim.scores, run.scores[k])
        np.testing.assert_array_equal(sim.zones, run.zones[k])
        np.testing.assert_array_equal(sim.indicators, run.indicators[k])
    sim.step(sim.total_steps - sim.step_index)
    assert sim.metrics() == run.metrics


def test_the_default_frame_is_simulates_calibrated_frame(scenario):
    run = fsapio.simulate(scenario, "fsa-apf", record_every=200)
    sim = fsapio.Simulation(scenario)
    assert sim.safety_model.to_json() == run.safety_model.to_json()
    assert sim.total_steps == 200 and len(run.times) == 2
    sim.step(sim.total_steps)
    np.testing.assert_array_equal(sim.positions, run.positions[-1])


def test_properties_are_copies(scenario, frame):
    sim = fsapio.Simulation(scenario, "apf", safety_model=frame)
    p = sim.positions
    p[:] = 0.0
    assert not np.array_equal(sim.positions, p)
    before = sim.positions
    sim.step()
    assert not np.array_equal(sim.positions, before)
    assert sim.zones.dtype == np.int8 and sim.scores.shape == (12,)


def test_set_accelerations_replaces_the_controller_for_one_step(scenario, frame):
    p = scenario.parameters()
    dt, a_max = p["sim.dt"], p["sim.a_max"]
    sim = fsapio.Simulation(scenario, "apf", safety_model=frame)
    free = fsapio.Simulation(scenario, "apf", safety_model=frame)
    v0 = sim.velocities
    a = np.zeros((12, 3))
    a[0] = [0.0, 0.0, 2.0]  # within a_max: applied as given
    a[1] = [100.0, 0.0, 0.0]  # clipped to a_max
    sim.set_accelerations(a)
    sim.step()
    np.testing.assert_array_equal(sim.accelerations, a)
    np.testing.assert_allclose(sim.velocities[0], v0[0] + dt * a[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(sim.velocities[1], v0[1] + dt * np.array([a_max, 0, 0]), atol=1e-12)
    np.testing.assert_allclose(sim.velocities[2:], v0[2:], atol=1e-12)  # zero command
    # The next step is the controller's again: same command as an untouched run would
    # compute from this state, which differs from the free run's state.
    free.step()
    sim.step()
    free.step()
    assert not np.array_equal(sim.positions, free.positions)
    assert not np.array_equal(sim.accelerations, np.zeros((12, 3)))


def test_zero_external_accelerations_coast(scenario, frame):
    sim = fsapio.Simulation(scenario, "fsa-apf", safety_model=frame)
    v = sim.velocities
    for _ in range(3):
        sim.set_accelerations(np.zeros((12, 3)))
        sim.step()
    np.testing.assert_array_equal(sim.velocities, v)


def test_errors_name_the_argument(scenario, frame):
    sim = fsapio.Simulation(scenario, "apf", safety_model=frame)
    with pytest.raises(ValueError, match=r"accelerations has shape \(11, 3\); expected \(12, 3\)"):
        sim.set_accelerations(np.zeros((11, 3)))
    with pytest.raises(ValueError, match=r"accelerations has shape \(36,\); expected \(12, 3\)"):
        sim.set_accelerations(np.zeros(36))
    bad = np.zeros((12, 3))
    bad[4, 1] = np.nan
    with pytest.raises(
        ValueError, match=r"accelerations contains a non-finite value \(NaN\) at row 4"
    ):
        sim.set_accelerations(bad)
    with pytest.raises(TypeError, match="accelerations must be"):
        sim.set_accelerations("fast")
    with pytest.raises(ValueError, match="n must be >= 0"):
        sim.step(-1)
    with pytest.raises(TypeError, match="n must be an int"):
        sim.step(1.5)
    with pytest.raises(ValueError, match="unknown controller 'orca' for Simulation"):
        fsapio.Simulation(scenario, "orca")
    with pytest.raises(ValueError, match="seed must be a non-negative int"):
        fsapio.Simulation(scenario, "apf", seed=-1)
    with pytest.raises(TypeError, match="safety_model must be"):
        fsapio.Simulation(scenario, "apf", safety_model="frame")
    with pytest.raises(TypeError, match="scenario must be"):
        fsapio.Simulation(3)
    sim.step(0)
    assert sim.step_index == 0
    assert "step=0" in repr(sim)


def test_one_simulation_used_from_two_threads_is_serialised(scenario, frame):
    """Two threads stepping one simulation while a third reads it: no error (PyO3's
    "Already borrowed" before the lock), and the state is that of the same number of
    steps taken by one thread."""
    shared = fsapio.Simulation(scenario, "fsa-apf", safety_model=frame)
    alone = fsapio.Simulation(scenario, "fsa-apf", safety_model=frame)
    errors: list[BaseException] = []
    done = threading.Event()

    def stepper() -> None:
        try:
            for _ in range(40):
                shared.step(2)
        except BaseException as error:  # pragma: no cover - the failure being tested
            errors.append(error)

    def reader() -> None:
        try:
            while not done.is_set():
                assert shared.positions.shape == (shared.n_drones, 3)
        except BaseException as error:  # pragma: no cover
            errors.append(error)

    threads = [threading.Thread(target=stepper) for _ in range(2)]
    watcher = threading.Thread(target=reader)
    watcher.start()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    done.set()
    watcher.join()
    assert errors == []
    alone.step(160)
    assert shared.step_index == alone.step_index == 160
    np.testing.assert_array_equal(shared.positions, alone.positions)
    np.testing.assert_array_equal(shared.velocities, alone.velocities)
