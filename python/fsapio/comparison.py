"""Monte-Carlo comparison of controllers on one scenario: :func:`compare`.

Every controller flies the same ``runs`` Monte-Carlo instances (for a built-in
scenario, instance k is built with seed ``seed + k``; a given :class:`Scenario` is
flown as is, and only the controllers' random streams change with k). All runs are
scored in one frozen safety frame, fitted on a plain-APF run of the nominal geometry
(perturbation 0; for ``forest``, whose geometry *is* the seed, the first instance), so
the safety columns of different controllers are comparable. The runs execute in
parallel in Rust with the GIL released. The statistics (bootstrap CIs, paired tests
against a baseline) are those of :mod:`fsapio.statistics`.
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fsapio import _fsapio
from fsapio._limits import MAX_SEED
from fsapio.runs import CONTROLLER_NAMES, default_frame, simulate
from fsapio.safety import SafetyModel
from fsapio.scenario import NOMINAL_OPTIONS, SCENARIO_NAMES, Scenario
from fsapio.statistics import (
    INTERVAL_METHODS,
    Interval,
    PairedTest,
    format_p,
    mean_interval,
    nan_to_none,
    paired,
)
from fsapio.statistics import t_critical as t_critical  # re-exported: it lived here

TABLE3_METRICS: tuple[tuple[str, str], ...] = (
    ("approach_rate", "Approach rate (m/s)"),
    ("potential_energy", "Local potential energy"),
    ("max_repulsive_force", "Max repulsive force"),
    ("weighted_degree", "Weighted degree (1/m)"),
    ("strength", "Average strength (1/m)"),
    ("clustering", "Clustering"),
    ("safety_score", "Safety score"),
    ("conflicts", "Conflicts"),
    ("collisions", "Collisions"),
    ("min_separation", "Min separation (m)"),
    ("arrival_time", "Arrival time (s)"),
    ("formation_error", "Formation error (m)"),
)
"""The columns of :meth:`Comparison.to_markdown`, as ``(metric, label)`` pairs: the
paper's Table 3, then the rest; the labels carry the units."""


class Comparison:
    """Per controller, the mean and confidence interval of every metric over the runs
    (BCa bootstrap by default, ``interval="t"`` for Student t; see
    :mod:`fsapio.statistics`), and, with a ``baseline`` controller, every other
    controller paired against it on the shared seeds (mean difference with its CI,
    Wilcoxon signed-rank p-value). ``per_run`` keeps the raw metrics of every run;
    run k of every controller used seed ``seed + k``."""

    def __init__(
        self,
        scenario: str,
        runs: int,
        seed: int,
        per_run: dict[str, list[dict[str, float]]],
        *,
        interval: str = "bca",
        baseline: str | None = None,
        confidence: float = 0.95,
    ) -> None:
        if interval not in INTERVAL_METHODS:
            raise ValueError(
                f"interval must be one of {', '.join(INTERVAL_METHODS)}; got {interval!r}"
            )
        if baseline is not None and baseline not in per_run:
            raise ValueError(
                f"baseline {baseline!r} is not one of the compared controllers {', '.join(per_run)}"
            )
        self.scenario = scenario
        self.runs = runs
        self.seed = seed
        self.per_run = per_run
        self.controllers = tuple(per_run)
        self.interval = interval
        self.baseline = baseline
        self.confidence = confidence
        self.intervals: dict[str, dict[str, Interval]] = {}
        self.paired: dict[str, dict[str, PairedTest]] = {}
        for controller, runs_metrics in per_run.items():
            self.intervals[controller] = {
                name: mean_interval(self._values(controller, name), interval, confidence)
                for name in sorted(runs_metrics[0])
            }
        if baseline is not None:
            for controller in self.controllers:
                if controller == baseline:
                    continue
                self.paired[controller] = {
                    name: paired(
                        self._values(controller, name),
                        self._values(baseline, name),
                        interval,
                        confidence,
                    )
                    # Only the metrics both report: the filter's (filter_active, ...)
                    # exist for filtered controllers alone.
                    for name in self.intervals[controller]
                    if name in self.intervals[baseline]
                }

    def _values(self, controller: str, metric: str) -> np.ndarray:
        return np.array([m[metric] for m in self.per_run[controller]], dtype=float)

    @property
    def summary(self) -> dict[str, dict[str, dict[str, float]]]:
        """``{controller: {metric: {"mean", "low", "high"}}}`` (NaN bounds for a
        degenerate sample)."""
        return {
            c: {m: {"mean": i.mean, "low": i.low, "high": i.high} for m, i in stats.items()}
            for c, stats in self.intervals.items()
        }

    def mean(self, controller: str, metric: str) -> float:
        """The mean of ``metric`` over the runs of ``controller`` (the metric's units)."""
        return self.intervals[controller][metric].mean

    def interval_of(self, controller: str, metric: str) -> tuple[float, float]:
        """The confidence interval ``(low, high)`` of the mean of ``metric`` for
        ``controller`` (NaN, NaN for a degenerate sample)."""
        found = self.intervals[controller][metric]
        return found.low, found.high

    def ci95(self, controller: str, metric: str) -> float:
        """The 95% Student-t half-width ``t_{0.975, n−1} · s / √n`` of ``metric`` for
        ``controller`` whatever :attr:`interval` is (NaN for fewer than 2 runs or no
        spread)."""
        found = mean_interval(self._values(controller, metric), "t", 0.95)
        return 0.5 * (found.high - found.low)

    @property
    def interval_label(self) -> str:
        """E.g. ``95% CI, BCa bootstrap``: what the intervals are."""
        names = {"bca": "BCa bootstrap", "percentile": "percentile bootstrap", "t": "Student t"}
        return f"{round(100 * self.confidence)}% CI, {names[self.interval]}"

    def to_markdown(self) -> str:
        """A table shaped like the paper's Table 3 (then collisions, separation, arrival
        and formation error): one row per controller, ``mean [low, high]`` cells
        (``n/a`` for a degenerate sample); with a baseline, a second table of the
        paired differences against it and their Wilcoxon p-values."""
        header = "| Method | " + " | ".join(label for _, label in TABLE3_METRICS) + " |"
        rule = "|---|" + "---|" * len(TABLE3_METRICS)
        rows = [header, rule]
        for controller in self.controllers:
            cells = [self.intervals[controller][m].format() for m, _ in TABLE3_METRICS]
            rows.append(f"| {controller} | " + " | ".join(cells) + " |")
        text = "\n".join(rows) + "\n"
        if self.baseline is not None and self.paired:
            rows = [
                "",
                f"Paired against {self.baseline} on the {self.runs} shared seeds: mean "
                f"difference (controller − {self.baseline}) [{self.interval_label}]; "
                "p = two-sided Wilcoxon signed-rank.",
                "",
                header,
                rule,
            ]
            for controller, tests in self.paired.items():
                cells = [_paired_cell(tests[m]) for m, _ in TABLE3_METRICS]
                rows.append(f"| {controller} | " + " | ".join(cells) + " |")
            text += "\n".join(rows) + "\n"
        return text

    def to_dict(self) -> dict[str, Any]:
        """``{"controllers": {name: {metric: {"mean", "low", "high"}}}, "interval",
        "confidence", "baseline", "paired": {name: {metric: {"difference", "low",
        "high", "p_value", "n"}}}, "runs", "seed", "scenario"}``; NaN is ``None``."""
        return {
            "controllers": {
                c: {m: {k: nan_to_none(v) for k, v in s.items()} for m, s in stats.items()}
                for c, stats in self.summary.items()
            },
            "interval": self.interval,
            "confidence": self.confidence,
            "baseline": self.baseline,
            "paired": {
                c: {
                    m: {
                        "difference": nan_to_none(t.difference),
                        "low": nan_to_none(t.low),
                        "high": nan_to_none(t.high),
                        "p_value": nan_to_none(t.p_value),
                        "n": t.n,
                    }
                    for m, t in tests.items()
                }
                for c, tests in self.paired.items()
            },
            "runs": self.runs,
            "seed": self.seed,
            "scenario": self.scenario,
        }

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON (strict: NaN written as ``null``)."""
        return json.dumps(self.to_dict(), indent=2, sort_keys=True, allow_nan=False)

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """One row per controller and metric: controller, metric, mean, low, high,
        interval, runs, then baseline, difference, difference_low, difference_high,
        p_value (empty baseline and ``nan`` for the baseline itself or without one);
        written to a temporary name and renamed."""
        path = Path(path)
        temporary = path.with_name(path.name + ".part")
        with open(temporary, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(
                ["controller", "metric", "mean", "low", "high", "interval", "runs",
                 "baseline", "difference", "difference_low", "difference_high", "p_value"]
            )  # fmt: skip
            for controller, stats in self.intervals.items():
                for metric, found in stats.items():
                    test = self.paired.get(controller, {}).get(metric)
                    pair = (
                        [test.difference, test.low, test.high, test.p_value]
                        if test is not None
                        else [math.nan] * 4
                    )
                    writer.writerow(
                        [controller, metric, repr(found.mean), repr(found.low),
                         repr(found.high), self.interval, self.runs, self.baseline or "",
                         *map(repr, pair)]
                    )  # fmt: skip
        os.replace(temporary, path)
        return path

    def __repr__(self) -> str:
        return (
            f"Comparison(scenario={self.scenario!r}, controllers={self.controllers}, "
            f"runs={self.runs}, seed={self.seed}, interval={self.interval!r}, "
            f"baseline={self.baseline!r})"
        )


def _paired_cell(test: PairedTest) -> str:
    if test.low != test.low or test.high != test.high:  # NaN: no spread in the differences
        cell = f"{test.difference:+.3g} (n/a)"
    else:
        cell = f"{test.difference:+.3g} [{test.low:+.3g}, {test.high:+.3g}]"
    return f"{cell}, p {format_p(test.p_value)}"


def compare(
    scenario: Scenario | str,
    controllers: Sequence[str] = ("apf", "pso", "pio", "fsa-pio"),
    runs: int = 20,
    seed: int = 0,
    safety_model: SafetyModel | None = None,
    *,
    interval: str = "bca",
    baseline: str | None = None,
    parameters: Mapping[str, Any] | None = None,
    **scenario_options: Any,
) -> Comparison:
    """Runs every controller on the same ``runs`` Monte-Carlo instances (see the module
    docs) and summarises every metric: means with ``interval`` CIs (``"bca"``,
    ``"percentile"`` or ``"t"``, :mod:`fsapio.statistics`) and, with ``baseline`` (one
    of ``controllers``, e.g. ``"apf"``), paired differences and Wilcoxon p-values
    against it. ``scenario_options`` go to the built-in scenario's constructor (e.g.
    ``compare("antipodal", n=20)``); ``parameters`` (dotted names, as for
    :meth:`Scenario.with_parameters`) are set on every run's scenario and on the one the
    frame is calibrated on, e.g. ``parameters={"filter.cbf": True}`` flies every
    controller with the safety filter.

    Without ``safety_model`` every run is scored in :func:`fsapio.default_frame` of the
    nominal geometry: the general frame, or — with ``safety.frame = "scenario"`` in
    ``parameters``, or parameters it was not fitted for — a frame calibrated first on
    the nominal geometry (plain-APF flights of it, at most 4 million drone-steps: about
    the cost of one to a few runs). A given frame must fit the scenario's indicator
    rows (``safety_model.feature_names``): another is a ``ValueError`` naming
    ``safety_model``. Ctrl-C stops the
    runs within about 50 ms (``KeyboardInterrupt``)."""
    if isinstance(controllers, str):
        controllers = (controllers,)
    for controller in controllers:
        if controller not in CONTROLLER_NAMES:
            raise ValueError(
                f"unknown controller {controller!r}; the controllers are "
                f"{', '.join(CONTROLLER_NAMES)}"
            )
    if len(set(controllers)) != len(controllers) or not controllers:
        raise ValueError(f"controllers must be distinct and non-empty; got {tuple(controllers)}")
    if interval not in INTERVAL_METHODS:
        raise ValueError(f"interval must be one of {', '.join(INTERVAL_METHODS)}; got {interval!r}")
    if baseline is not None and baseline not in controllers:
        raise ValueError(
            f"baseline {baseline!r} must be one of the controllers {', '.join(controllers)}"
        )
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise ValueError(f"runs must be a positive int; got {runs!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative int; got {seed!r}")
    if seed + runs - 1 > MAX_SEED:
        raise ValueError(
            f"seed + runs - 1 = {seed + runs - 1} is beyond 2**64 - 1 = {MAX_SEED} "
            "(run k uses seed + k); give a smaller seed or fewer runs"
        )
    if isinstance(scenario, str):
        if scenario not in SCENARIO_NAMES:
            raise ValueError(
                f"unknown scenario {scenario!r}; the built-in scenarios are "
                f"{', '.join(SCENARIO_NAMES)}"
            )
        name = scenario
        instances = [Scenario.named(name, seed=seed + k, **scenario_options) for k in range(runs)]
        nominal = (
            Scenario.named(name, seed=seed, **{**scenario_options, **NOMINAL_OPTIONS[name]})
            if name in NOMINAL_OPTIONS
            else instances[0]
        )
    elif isinstance(scenario, Scenario):
        if scenario_options:
            raise TypeError("scenario options are only for built-in scenario names")
        name = scenario.name
        instances = [scenario] * runs
        nominal = scenario
    else:
        raise TypeError(
            f"scenario must be a fsapio.Scenario or a built-in name; got {type(scenario).__name__}"
        )
    if parameters:
        instances = [instance.with_parameters(parameters) for instance in instances]
        nominal = nominal.with_parameters(parameters)
    if safety_model is None:
        safety_model = default_frame(nominal)
    native = [c for c in controllers if c != "orca"]
    jobs = [
        (instance._native, controller, seed + k)
        for controller in native
        for k, instance in enumerate(instances)
    ]
    metrics = _fsapio.run_batch_metrics(jobs, safety_model._native)
    per_run = {c: metrics[i * runs : (i + 1) * runs] for i, c in enumerate(native)}
    if "orca" in controllers:  # driven from Python, run by run
        per_run["orca"] = [
            simulate(
                instance, "orca", seed=seed + k, record_every=10**9, safety_model=safety_model
            ).metrics
            for k, instance in enumerate(instances)
        ]
    per_run = {c: per_run[c] for c in controllers}
    return Comparison(name, int(runs), int(seed), per_run, interval=interval, baseline=baseline)
