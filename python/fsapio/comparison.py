"""Monte-Carlo comparison of controllers on one scenario: [`compare`][fsapio.compare].

Every controller flies the same ``runs`` Monte-Carlo instances (for a built-in
scenario, instance k is built with seed ``seed + k``; a given [`Scenario`][fsapio.Scenario] is
flown as is, and only the controllers' random streams change with k; a sequence of
scenarios flies the k-th in run k). All runs are scored in one frozen safety frame:
the default frame of the nominal geometry (perturbation 0; for ``forest``, whose
geometry *is* the seed, the first instance) — the general frame unless the
parameters ask otherwise — so the safety columns of different controllers are
comparable. With ``safety.frame = "scenario"``, ``fsapio run NAME --seed k``
calibrates on instance k itself instead: its scores differ, and so do the flights of
the controllers the score steers (``fsa-*``); ``Comparison.frame`` says which
frame a comparison used. The runs execute in parallel in Rust with the GIL released.
The statistics (bootstrap CIs, paired tests against a baseline, Holm's adjustment
across metrics) are those of [`fsapio.statistics`][fsapio.statistics].
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fsapio import _fsapio
from fsapio._comparison_tables import (
    INTERVAL_NAMES,
    comparison_arrow,
    comparison_dict,
    write_comparison_csv,
)
from fsapio._comparison_tables import MULTIPLICITY as MULTIPLICITY  # re-exported
from fsapio._comparison_tables import PAIRED_TEST as PAIRED_TEST  # re-exported
from fsapio._comparison_text import METRIC_UNITS as METRIC_UNITS  # re-exported
from fsapio._comparison_text import TABLE3_METRICS as TABLE3_METRICS  # re-exported
from fsapio._comparison_text import markdown_text, terminal_text
from fsapio._limits import MAX_SEED, check_runs
from fsapio.runs import CONTROLLER_NAMES, default_frame, simulate
from fsapio.safety import SafetyModel
from fsapio.scenario import NOMINAL_OPTIONS, SCENARIO_NAMES, Scenario
from fsapio.statistics import (
    INTERVAL_METHODS,
    Interval,
    PairedTest,
    holm,
    mean_interval,
    paired,
)
from fsapio.statistics import t_critical as t_critical  # re-exported: it lived here


class Comparison:
    """Per controller, the mean and confidence interval of every metric over the runs, and,
    with a ``baseline`` controller, every other controller paired against it.

    Intervals are BCa bootstrap by default (``interval="t"`` for Student t; see
    [`fsapio.statistics`][fsapio.statistics]); the pairing is on the shared seeds (mean
    difference with its CI, Wilcoxon signed-rank p-value, its floor for n, and Holm's
    adjustment across the metrics). Built by [`compare`][fsapio.compare].

    Parameters
    ----------
    scenario
        The scenario's name.
    runs
        The number of runs per controller.
    seed
        Run k of every controller used seed ``seed + k``.
    per_run
        The raw metrics of every run, per controller
        ([`to_arrow`][fsapio.Comparison.to_arrow] as a table).
    interval
        The interval method (``"bca"``, ``"percentile"`` or ``"t"``).
    baseline
        The controller the others are paired against, or None.
    confidence
        The intervals' confidence level.
    frame
        The safety frame the runs were scored in (``source``, ``calibration``,
        ``fitted_on``; None when not known).
    """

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
        frame: Mapping[str, Any] | None = None,
    ) -> None:
        if interval not in INTERVAL_METHODS:
            raise _fsapio.InvalidArgumentError(
                f"interval must be one of {', '.join(INTERVAL_METHODS)}; got {interval!r}"
            )
        if baseline is not None and baseline not in per_run:
            raise _fsapio.InvalidArgumentError(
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
        self.frame: dict[str, Any] | None = None if frame is None else dict(frame)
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
                tests = {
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
                adjusted = holm([test.p_value for test in tests.values()])
                self.paired[controller] = {
                    name: dataclasses.replace(test, p_holm=float(p))
                    for (name, test), p in zip(tests.items(), adjusted, strict=True)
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
        """The mean of ``metric`` over the runs of ``controller`` (the metric's units).

        Parameters
        ----------
        controller
            One of the compared controllers.
        metric
            A metric name (docs/method.md §6).

        Returns
        -------
        float
            The mean.
        """
        return self.intervals[controller][metric].mean

    def interval_of(self, controller: str, metric: str) -> tuple[float, float]:
        """The confidence interval ``(low, high)`` of the mean of ``metric`` for ``controller``.

        Parameters
        ----------
        controller
            One of the compared controllers.
        metric
            A metric name (docs/method.md §6).

        Returns
        -------
        tuple of float
            ``(low, high)``; (NaN, NaN) for a degenerate sample.
        """
        found = self.intervals[controller][metric]
        return found.low, found.high

    def ci95(self, controller: str, metric: str) -> float:
        """The 95% Student-t half-width ``t_{0.975, n−1} · s / √n`` of ``metric`` for
        ``controller``, whatever ``interval`` is.

        Parameters
        ----------
        controller
            One of the compared controllers.
        metric
            A metric name (docs/method.md §6).

        Returns
        -------
        float
            The half-width; NaN for fewer than 2 runs or no spread.
        """
        found = mean_interval(self._values(controller, metric), "t", 0.95)
        return 0.5 * (found.high - found.low)

    @property
    def interval_label(self) -> str:
        """E.g. ``95% CI, BCa bootstrap``: what the intervals are."""
        return f"{round(100 * self.confidence)}% CI, {INTERVAL_NAMES[self.interval]}"

    @property
    def frame_label(self) -> str:
        """One line naming the frame the runs were scored in and how it was calibrated
        (``frame: unknown`` when ``frame`` is None)."""
        if self.frame is None:
            return "frame: unknown (the per-run metrics were given without one)"
        return f"frame: {self.frame['fitted_on']}, calibration {self.frame['calibration']}" + (
            f"; {self.frame['note']}" if self.frame.get("note") else ""
        )

    def to_text(self, width: int = 100) -> str:
        """The comparison for a terminal.

        Metrics as rows (with their units), controllers as columns (controllers that do not fit
        go to a further block); then, with a baseline, the paired differences, raw and
        Holm-adjusted p-values; then the notes (the frame, what each ``n/a`` means, p-values at
        their floor).

        Parameters
        ----------
        width
            No line is longer than ``width`` characters.

        Returns
        -------
        str
            The text.
        """
        return terminal_text(self, width)

    def to_markdown(self) -> str:
        """A table shaped like the paper's Table 3 (then collisions, separation, arrival
        and formation error): one row per controller, ``mean [low, high]`` cells
        (``mean (no spread)``, ``(1 run)`` or ``(n < 6)`` without an interval); with a
        baseline, a second table of the paired differences against it with their raw
        and Holm-adjusted Wilcoxon p-values; then the notes of
        [`to_text`][fsapio.Comparison.to_text].

        Returns
        -------
        str
            Markdown.
        """
        return markdown_text(self)

    def to_dict(self) -> dict[str, Any]:
        """Everything as plain data (NaN as ``None``): ``scenario``, ``runs`` (per
        controller), ``seed`` (run k used ``seed + k``), ``frame``; ``interval`` (the
        method: ``bca``, ``percentile`` or ``t``), ``interval_name``, ``confidence``,
        ``bootstrap`` (``resamples``, ``seed``, ``min_runs``: fewer runs get no
        bootstrap interval); ``units`` per metric; ``controllers``: ``{name: {metric:
        {"mean", "low", "high", "n", "note"}}}``; ``baseline``, ``paired_test``,
        ``multiplicity`` and ``paired``: ``{name: {metric: {"difference", "low",
        "high", "note", "p_value", "p_floor", "at_floor", "p_holm", "n",
        "n_nonzero"}}}``; ``per_run``: ``{name: [{metric: value}, …]}``, run k at
        index k.

        Returns
        -------
        dict
            JSON-ready data.
        """
        return comparison_dict(self)

    def to_json(self) -> str:
        """[`to_dict`][fsapio.Comparison.to_dict] as JSON (strict: NaN written as ``null``).

        Returns
        -------
        str
            JSON text.
        """
        return json.dumps(self.to_dict(), indent=2, sort_keys=True, allow_nan=False)

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Writes one row per controller and metric.

        The columns: controller, metric, mean, low, high, interval, runs, then baseline,
        difference, difference_low, difference_high, p_value (empty baseline and ``nan`` for the
        baseline itself or without one). Written to a temporary name and renamed.

        Parameters
        ----------
        path
            The CSV file to write.

        Returns
        -------
        Path
            ``path``.
        """
        return write_comparison_csv(self, path)

    def to_arrow(self) -> Any:
        """The runs as a ``pyarrow.Table``: one row per controller and run, columns
        ``controller``, ``run`` (k), ``seed`` (the seed of run k: ``seed + k``), then
        every metric (float64; null where a controller does not report it, e.g. the
        filter's shares).

        Returns
        -------
        pyarrow.Table
            One row per controller and run.
        """
        return comparison_arrow(self)

    def to_pandas(self) -> Any:
        """[`to_arrow`][fsapio.Comparison.to_arrow] as a ``pandas.DataFrame`` (pandas is optional:
        an ``ImportError`` saying so without it).

        Returns
        -------
        pandas.DataFrame
            One row per controller and run.

        Raises
        ------
        ImportError
            Without pandas, saying so.
        """
        import importlib.util

        if importlib.util.find_spec("pandas") is None:
            raise ImportError(
                "Comparison.to_pandas needs pandas (pip install pandas); "
                "Comparison.to_arrow gives the same table without it"
            ) from None
        return self.to_arrow().to_pandas()

    def __repr__(self) -> str:
        return (
            f"Comparison(scenario={self.scenario!r}, controllers={self.controllers}, "
            f"runs={self.runs}, seed={self.seed}, interval={self.interval!r}, "
            f"baseline={self.baseline!r})"
        )


def frame_of(
    model: SafetyModel, nominal: Scenario, name: str, seed: int, given: bool
) -> dict[str, Any]:
    """The description ``Comparison.frame`` holds: ``source`` (``"general"``: the
    shipped general frame; ``"calibrated"``: calibrated on the nominal geometry;
    ``"given"``), ``name`` ([`SafetyModel.name`][fsapio.SafetyModel.name]), ``calibration``
    (``SafetyModel.calibration``), ``fitted_on`` and ``note`` (how it differs from
    ``fsapio run``'s)."""
    if given:
        return {
            "source": "given",
            "name": model.name,
            "calibration": model.calibration,
            "fitted_on": "given by the caller (safety_model=)",
            "note": "",
        }
    if not model.name.startswith("scenario:"):
        return {
            "source": "general",
            "name": model.name,
            "calibration": model.calibration,
            "fitted_on": f"the general frame {model.name} (fitted once on a library of "
            "generated scenarios, docs/method.md §2a)",
            "note": "",
        }
    if name in NOMINAL_OPTIONS:
        options = ", ".join(f"{k}={v:g}" for k, v in NOMINAL_OPTIONS[name].items())
        where = f"the nominal geometry of {name!r} ({options}, seed {seed})"
    elif name in SCENARIO_NAMES:
        where = f"the first instance of {name!r} (seed {seed})"
    else:
        where = f"the scenario {nominal.name!r} as given"
    return {
        "source": "calibrated",
        "name": model.name,
        "calibration": model.calibration,
        "fitted_on": f"calibrated on plain-APF flights of {where}",
        "note": "fsapio run calibrates on each instance instead, so its scores, and the "
        "flights of score-driven controllers (fsa-*), differ from these runs'",
    }


def compare(
    scenario: Scenario | Sequence[Scenario] | str,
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
    """Runs every controller on the same ``runs`` Monte-Carlo instances (see the module docs)
    and summarises every metric.

    Per controller: means with ``interval`` confidence intervals and, with ``baseline``,
    paired differences and Wilcoxon p-values against it. Ctrl-C stops the runs within
    about 50 ms (``KeyboardInterrupt``).

    Parameters
    ----------
    scenario
        A built-in name (run k is its instance of seed ``seed + k``), a
        [`Scenario`][fsapio.Scenario] (flown as is in every run), or a sequence of
        scenarios (the k-th flown in run k).
    controllers
        The controllers compared, from [`CONTROLLER_NAMES`][fsapio.CONTROLLER_NAMES].
    runs
        The number of runs per controller.
    seed
        The seed of run 0.
    safety_model
        The frame every run is scored in; it must fit the scenario's indicator rows
        (``safety_model.feature_names``). Without it every run is scored in
        [`fsapio.default_frame`][fsapio.default_frame] of the nominal geometry: the general frame,
        or — with ``safety.frame = "scenario"`` in ``parameters``, or parameters it was not fitted
        for — a frame calibrated first on the nominal geometry (plain-APF flights of it, at most 4
        million drone-steps: about the cost of one to a few runs).
    interval
        ``"bca"``, ``"percentile"`` or ``"t"`` ([`fsapio.statistics`][fsapio.statistics]).
    baseline
        One of ``controllers`` (e.g. ``"apf"``) every other one is paired against, or None.
    parameters
        Dotted names, as for [`Scenario.with_parameters`][fsapio.Scenario.with_parameters],
        set on every run's scenario and on the one the frame is calibrated on, e.g.
        ``parameters={"filter.cbf": True}`` flies every controller with the safety filter.
    **scenario_options
        Go to the built-in scenario's constructor (e.g. ``compare("antipodal", n=20)``).

    Returns
    -------
    Comparison
        The summaries, the per-run metrics and the frame used.

    Raises
    ------
    ValueError
        An unknown controller or baseline, ``runs`` out of range, or a ``safety_model`` that
        does not fit (naming ``safety_model``).
    KeyboardInterrupt
        Ctrl-C during the runs.
    """
    if isinstance(controllers, str):
        controllers = (controllers,)
    for controller in controllers:
        if controller not in CONTROLLER_NAMES:
            raise _fsapio.InvalidArgumentError(
                f"unknown controller {controller!r}; the controllers are "
                f"{', '.join(CONTROLLER_NAMES)}"
            )
    if len(set(controllers)) != len(controllers) or not controllers:
        raise _fsapio.InvalidArgumentError(
            f"controllers must be distinct and non-empty; got {tuple(controllers)}"
        )
    if interval not in INTERVAL_METHODS:
        raise _fsapio.InvalidArgumentError(
            f"interval must be one of {', '.join(INTERVAL_METHODS)}; got {interval!r}"
        )
    if baseline is not None and baseline not in controllers:
        raise _fsapio.InvalidArgumentError(
            f"baseline {baseline!r} must be one of the controllers {', '.join(controllers)}"
        )
    runs = check_runs(runs, len(controllers))
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise _fsapio.InvalidArgumentError(f"seed must be a non-negative int; got {seed!r}")
    if seed + runs - 1 > MAX_SEED:
        raise _fsapio.InvalidArgumentError(
            f"seed + runs - 1 = {seed + runs - 1} is beyond 2**64 - 1 = {MAX_SEED} "
            "(run k uses seed + k); give a smaller seed or fewer runs"
        )
    if isinstance(scenario, str):
        if scenario not in SCENARIO_NAMES:
            raise _fsapio.InvalidArgumentError(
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
    elif (
        isinstance(scenario, Sequence)
        and scenario
        and all(isinstance(s, Scenario) for s in scenario)
    ):
        if scenario_options:
            raise TypeError("scenario options are only for built-in scenario names")
        if runs > len(scenario):
            raise ValueError(
                f"runs = {runs} but only {len(scenario)} scenarios were given (run k flies "
                "the k-th)"
            )
        instances = [s for s in scenario if isinstance(s, Scenario)][:runs]
        name = instances[0].name
        nominal = instances[0]
    else:
        raise TypeError(
            "scenario must be a fsapio.Scenario, a non-empty sequence of them or a built-in "
            f"name; got {type(scenario).__name__}"
        )
    if parameters:
        instances = [instance.with_parameters(parameters) for instance in instances]
        nominal = nominal.with_parameters(parameters)
    given = safety_model is not None
    if safety_model is None:
        safety_model = default_frame(nominal)
    frame = frame_of(safety_model, nominal, name, int(seed), given)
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
    return Comparison(
        name, int(runs), int(seed), per_run, interval=interval, baseline=baseline, frame=frame
    )
