"""fsapio.compare and Comparison: reproducibility, statistics, exports, errors."""

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import fsapio
from fsapio.statistics import t_critical

CONTROLLERS = ("apf", "fsa-apf")


@pytest.fixture(scope="module")
def paper10():
    return fsapio.compare("paper", controllers=CONTROLLERS, runs=10, seed=3)


def test_t_critical_values():
    assert t_critical(1) == pytest.approx(12.7062, abs=1e-4)
    assert t_critical(9) == pytest.approx(2.2622, abs=1e-4)
    assert t_critical(19) == pytest.approx(2.0930, abs=1e-4)
    assert t_critical(10_000) == pytest.approx(1.9602, abs=1e-3)


def test_statistics_are_those_of_the_per_run_metrics(paper10):
    spread_seen = False
    for controller in CONTROLLERS:
        for metric in ("conflicts", "min_separation", "arrival_time"):
            values = np.array([m[metric] for m in paper10.per_run[controller]])
            assert len(values) == 10
            assert paper10.mean(controller, metric) == pytest.approx(values.mean())
            if np.ptp(values) == 0:
                # A sample without spread has no t interval (documented: NaN).
                assert math.isnan(paper10.ci95(controller, metric))
                continue
            spread_seen = True
            expected = t_critical(9) * values.std(ddof=1) / math.sqrt(10)
            assert paper10.ci95(controller, metric) == pytest.approx(expected)
    assert spread_seen


def test_each_run_equals_a_single_simulation(paper10):
    frame = fsapio.simulate(fsapio.Scenario.paper(seed=3, perturbation=0.0), "apf").safety_model
    k = 4
    single = fsapio.simulate(
        fsapio.Scenario.paper(seed=3 + k),
        "fsa-apf",
        seed=3 + k,
        record_every=4000,
        safety_model=frame,
    )
    assert paper10.per_run["fsa-apf"][k] == single.metrics


def test_a_fixed_seed_is_reproducible_and_independent_of_thread_count(paper10):
    again = fsapio.compare("paper", controllers=CONTROLLERS, runs=10, seed=3)
    assert again.to_json() == paper10.to_json()
    code = (
        "import fsapio; print(fsapio.compare('paper', controllers=('apf', 'fsa-apf'), "
        "runs=10, seed=3).to_json())"
    )
    one_thread = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={"RAYON_NUM_THREADS": "1", "PATH": ""},
    ).stdout
    assert json.loads(one_thread) == json.loads(paper10.to_json())


def test_confidence_intervals_shrink_as_runs_grow():
    small = fsapio.compare("paper", controllers=("apf",), runs=5, seed=0)
    large = fsapio.compare("paper", controllers=("apf",), runs=40, seed=0)
    for metric in ("min_separation", "formation_error", "safety_score"):
        assert large.ci95("apf", metric) < small.ci95("apf", metric), metric


def test_exports(paper10, tmp_path):
    table = paper10.to_markdown()
    assert table.splitlines()[0].startswith("| Method | Approach rate")
    rows = [line for line in table.splitlines() if line.startswith("|")]
    assert len(rows) == 2 + len(CONTROLLERS)  # header, rule, one row per controller
    assert paper10.frame_label in table
    data = json.loads(paper10.to_json())
    assert data["runs"] == 10 and data["seed"] == 3 and data["scenario"] == "paper"
    assert set(data["controllers"]) == set(CONTROLLERS)
    assert set(data["controllers"]["apf"]["conflicts"]) == {"mean", "low", "high", "n", "note"}
    assert data["controllers"]["apf"]["conflicts"]["n"] == 10
    assert data["interval"] == "bca" and data["baseline"] is None
    assert data["interval_name"] == "BCa bootstrap" and data["confidence"] == 0.95
    assert data["bootstrap"] == {"resamples": 9999, "seed": 0, "min_runs": 6}
    assert data["units"]["min_separation"] == "m" and data["units"]["conflicts"] == "count"
    assert data["paired_test"] is None and data["paired"] == {}
    assert data["per_run"]["fsa-apf"] == paper10.per_run["fsa-apf"]  # run k at index k
    assert data["frame"]["source"] == "general" and data["frame"]["name"] == "general-1"
    assert data["frame"]["calibration"] == "danger-weighted"
    assert "the general frame general-1" in data["frame"]["fitted_on"]
    path = paper10.to_csv(tmp_path / "table.csv")
    with open(path) as handle:
        rows = list(csv.DictReader(handle))
    conflicts = next(r for r in rows if r["controller"] == "apf" and r["metric"] == "conflicts")
    assert float(conflicts["mean"]) == paper10.mean("apf", "conflicts")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]


def test_a_given_scenario_varies_only_the_controller_seed():
    s = fsapio.Scenario.antipodal(n=6, radius=120.0).with_parameters({"sim.duration": 40})
    c = fsapio.compare(s, controllers=("apf",), runs=3)
    assert c.per_run["apf"][0] == c.per_run["apf"][2]  # apf uses no randomness


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"controllers": ("apf", "orca9")}, ValueError, "unknown controller 'orca9'"),
        ({"controllers": ("apf", "apf")}, ValueError, "controllers must be distinct"),
        ({"controllers": ("apf",), "runs": 0}, ValueError, "runs must be a positive int"),
        ({"controllers": ("apf",), "seed": -1}, ValueError, "seed must be a non-negative int"),
    ],
)
def test_bad_arguments(kwargs, error, message):
    with pytest.raises(error) as info:
        fsapio.compare("paper", **kwargs)
    assert message in str(info.value)


def test_unknown_scenario_name():
    with pytest.raises(ValueError, match="unknown scenario 'papr'"):
        fsapio.compare("papr", controllers=("apf",))


def test_parameters_are_set_on_every_run():
    plain = fsapio.compare("paper", controllers=("apf",), runs=2, seed=5, interval="t")
    filtered = fsapio.compare(
        "paper",
        controllers=("apf",),
        runs=2,
        seed=5,
        interval="t",
        parameters={"filter.cbf": True},
    )
    # the filter's own metrics appear only in filtered runs, in every one of them
    assert all("filter_active" in m for m in filtered.per_run["apf"])
    assert not any("filter_active" in m for m in plain.per_run["apf"])
    # and each run is the single simulation of its seed with the parameter set
    scenario = fsapio.Scenario.paper(seed=6).with_parameters({"filter.cbf": True})
    frame = fsapio.default_frame(
        fsapio.Scenario.paper(seed=5, perturbation=0.0).with_parameters({"filter.cbf": True})
    )
    assert frame.name == "general-1"
    single = fsapio.simulate(scenario, "apf", seed=6, record_every=4000, safety_model=frame)
    assert filtered.per_run["apf"][1] == single.metrics
