"""``progress=`` of simulate and Simulation: steps of the calibration and of the run,
reported from the calling thread; a bar only when asked or on a terminal."""

from __future__ import annotations

import pytest

import fsapio


@pytest.fixture(scope="module")
def short_paper() -> fsapio.Scenario:
    # calibrated on itself: the calibration is what most of these tests report (the
    # general frame, the default, calibrates nothing)
    return fsapio.Scenario.paper(seed=0).with_parameters(
        {"sim.duration": 20.0, "safety.frame": "scenario"}
    )


def steps_of(scenario: fsapio.Scenario) -> int:
    p = scenario.parameters()
    return round(p["sim.duration"] / p["sim.dt"])


class Calls:
    def __init__(self) -> None:
        self.seen: list[tuple[int, int]] = []

    def __call__(self, done: int, total: int) -> None:
        self.seen.append((done, total))


def check_monotone_to_the_end(seen: list[tuple[int, int]]) -> int:
    assert seen, "report was never called"
    totals = {total for _, total in seen}
    assert len(totals) == 1, totals
    done = [d for d, _ in seen]
    assert done == sorted(done) and len(set(done)) == len(done), done
    assert done[-1] == seen[-1][1]
    return seen[-1][1]


def test_simulate_reports_calibration_and_run_steps(short_paper: fsapio.Scenario) -> None:
    calls = Calls()
    result = fsapio.simulate(short_paper, "fsa-apf", progress=calls)
    total = check_monotone_to_the_end(calls.seen)
    # The default danger calibration flies several jittered copies before the run.
    assert total > 2 * steps_of(short_paper)
    plain = fsapio.simulate(short_paper, "fsa-apf", progress=False)
    assert result.metrics == plain.metrics  # reporting changes nothing


def test_with_a_frame_only_the_run_is_counted(short_paper: fsapio.Scenario) -> None:
    frame = fsapio.simulate(short_paper, "apf", record_every=10**6).safety_model
    calls = Calls()
    fsapio.simulate(short_paper, "apf", safety_model=frame, progress=calls)
    assert check_monotone_to_the_end(calls.seen) == steps_of(short_paper)


def test_apf_range_calibration_is_one_flight(short_paper: fsapio.Scenario) -> None:
    scenario = short_paper.with_parameters({"safety.calibration": "apf-range"})
    calls = Calls()
    fsapio.simulate(scenario, "apf", progress=calls)
    assert check_monotone_to_the_end(calls.seen) == 2 * steps_of(scenario)


def test_simulation_reports_its_calibration(short_paper: fsapio.Scenario) -> None:
    calls = Calls()
    sim = fsapio.Simulation(short_paper, "fsa-apf", progress=calls)
    total = check_monotone_to_the_end(calls.seen)
    assert total > steps_of(short_paper)
    frame_given = Calls()
    fsapio.Simulation(short_paper, "fsa-apf", safety_model=sim.safety_model, progress=frame_given)
    assert frame_given.seen == []  # nothing long to report


def test_an_exception_in_the_report_stops_the_run(short_paper: fsapio.Scenario) -> None:
    class Stop(Exception):
        pass

    def report(done: int, total: int) -> None:
        if done > 0:
            raise Stop(done)

    with pytest.raises(Stop):
        fsapio.simulate(short_paper, "fsa-apf", progress=report)


@pytest.mark.parametrize("bad", [3, "yes", 1.0, [None]])
def test_a_bad_progress_is_a_type_error_naming_it(
    short_paper: fsapio.Scenario, bad: object
) -> None:
    with pytest.raises(TypeError, match="progress must be None, True, False or a callable"):
        fsapio.simulate(short_paper, "apf", progress=bad)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="progress must be"):
        fsapio.Simulation(short_paper, "apf", progress=bad)  # type: ignore[arg-type]


def test_true_draws_a_bar_and_the_default_stays_quiet_off_a_terminal(
    short_paper: fsapio.Scenario, capsys: pytest.CaptureFixture[str]
) -> None:
    fsapio.simulate(short_paper, "apf", progress=True)
    assert "step" in capsys.readouterr().err
    fsapio.simulate(short_paper, "apf")  # standard error is not a terminal here
    assert capsys.readouterr().err == ""


def test_the_calibrated_frame_is_the_frame_of_a_run_without_one(
    short_paper: fsapio.Scenario,
) -> None:
    # with the general frame (the default) a run calibrates nothing: its steps only
    run_calls = Calls()
    default = short_paper.with_parameters({"safety.frame": "general"})
    general = fsapio.simulate(default, "apf", progress=run_calls)
    assert check_monotone_to_the_end(run_calls.seen) == steps_of(default)
    assert general.frame == "general-1"
    own = short_paper
    calls = Calls()
    frame = fsapio.SafetyModel(fsapio._fsapio.calibrate(own._native, calls))
    calibration = check_monotone_to_the_end(calls.seen)
    run_calls = Calls()
    result = fsapio.simulate(own, "apf", progress=run_calls)
    # The run reports the same calibration, then its own steps.
    assert check_monotone_to_the_end(run_calls.seen) == calibration + steps_of(own)
    assert frame.to_json() == result.safety_model.to_json()
    assert fsapio.runs.calibrated_frame(own).to_json() == frame.to_json()
