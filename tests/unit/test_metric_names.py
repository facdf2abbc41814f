"""The metric names the core lists are the names a run reports."""

from __future__ import annotations

import fsapio
from fsapio import _fsapio
from fsapio.sweeps.options import metric_names


def test_a_small_run_reports_exactly_the_listed_names() -> None:
    probe = fsapio.Scenario.antipodal(2, 10.0).with_parameters({"sim.duration": 0.2})
    reported = tuple(sorted(fsapio.simulate(probe, "apf", record_every=10**6).metrics))
    assert metric_names() == reported
    assert list(_fsapio.METRIC_NAMES) == sorted(_fsapio.METRIC_NAMES)


def test_a_filtered_run_adds_only_the_filter_shares() -> None:
    probe = fsapio.Scenario.antipodal(2, 10.0).with_parameters(
        {"sim.duration": 0.2, "filter.cbf": True}
    )
    reported = set(fsapio.simulate(probe, "apf", record_every=10**6).metrics)
    assert reported - set(metric_names()) == {
        "filter_active",
        "filter_infeasible",
        "filter_inside",
        "filter_unreachable_goals",
    }
