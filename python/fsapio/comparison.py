"""Monte-Carlo comparison of controllers on one scenario: :func:`compare`.

Every controller flies the same ``runs`` Monte-Carlo instances (for a built-in
scenario, instance k is built with seed ``seed + k``; a given :class:`Scenario` is
flown as is, and only the controllers' random streams change with k). All runs are
scored in one frozen safety frame, fitted on a plain-APF run of the nominal geometry
(perturbation 0; for ``forest``, whose geometry *is* the seed, the first instance), so
the safety columns of different controllers are comparable. The runs execute in
parallel in Rust with the GIL released.
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from fsapio import _fsapio
from fsapio._limits import MAX_SEED
from fsapio.runs import CONTROLLER_NAMES, calibrated_frame, simulate
from fsapio.safety import SafetyModel
from fsapio.scenario import SCENARIO_NAMES, Scenario

#: The columns of :meth:`Comparison.to_markdown`: the paper's Table 3, then the rest.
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

_NOMINAL = {
    "paper": {"perturbation": 0.0},
    "crossing": {"perturbation": 0.0},
    "corridor": {"perturbation": 0.0},
    "antipodal": {"noise": 0.0},
}


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the regularised incomplete beta (Numerical Recipes §6.4)."""
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 300):
        for numerator in (
            m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1)),
        ):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-15:
            break
    return h


def _student_t_cdf(t: float, df: float) -> float:
    x = df / (df + t * t)
    a, b = df / 2.0, 0.5
    front = math.exp(
        math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    )
    tail = (
        front * _betacf(a, b, x) / a
        if x < (a + 1) / (a + b + 2)
        else (1.0 - front * _betacf(b, a, 1.0 - x) / b)
    )
    return 1.0 - 0.5 * tail if t > 0 else 0.5 * tail


def t_critical(df: int, confidence: float = 0.95) -> float:
    """Two-sided Student-t critical value (bisection on the CDF); e.g. 2.093 for df 19."""
    target = 0.5 + confidence / 2.0
    low, high = 0.0, 1e3
    for _ in range(200):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if _student_t_cdf(mid, df) < target else (low, mid)
    return 0.5 * (low + high)


class Comparison:
    """Per controller, the mean and the 95% confidence half-width (Student t,
    ``t_{0.975, n−1} · s / √n``) of every metric over the runs; ``per_run`` keeps the
    raw metrics of every run."""

    def __init__(
        self, scenario: str, runs: int, seed: int, per_run: dict[str, list[dict[str, float]]]
    ) -> None:
        self.scenario = scenario
        self.runs = runs
        self.seed = seed
        self.per_run = per_run
        self.controllers = tuple(per_run)
        self.summary: dict[str, dict[str, dict[str, float]]] = {}
        for controller, runs_metrics in per_run.items():
            names = sorted(runs_metrics[0])
            stats = {}
            for name in names:
                values = np.array([m[name] for m in runs_metrics], dtype=float)
                n = len(values)
                half = (t_critical(n - 1) * values.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
                stats[name] = {"mean": float(values.mean()), "ci95": float(half)}
            self.summary[controller] = stats

    def mean(self, controller: str, metric: str) -> float:
        """The mean of ``metric`` over the runs of ``controller``."""
        return self.summary[controller][metric]["mean"]

    def ci95(self, controller: str, metric: str) -> float:
        """The 95% confidence half-width of ``metric`` for ``controller``."""
        return self.summary[controller][metric]["ci95"]

    def to_markdown(self) -> str:
        """A table shaped like the paper's Table 3 (then collisions, separation, arrival
        and formation error): one row per controller, ``mean ± ci95`` cells."""
        header = "| Method | " + " | ".join(label for _, label in TABLE3_METRICS) + " |"
        rule = "|---|" + "---|" * len(TABLE3_METRICS)
        rows = [header, rule]
        for controller in self.controllers:
            cells = [
                f"{self.mean(controller, m):.4g} ± {self.ci95(controller, m):.2g}"
                for m, _ in TABLE3_METRICS
            ]
            rows.append(f"| {controller} | " + " | ".join(cells) + " |")
        return "\n".join(rows) + "\n"

    def to_dict(self) -> dict[str, Any]:
        """``{"controllers": {name: {metric: {"mean", "ci95"}}}, "runs", "seed", "scenario"}``."""
        return {
            "controllers": self.summary,
            "runs": self.runs,
            "seed": self.seed,
            "scenario": self.scenario,
        }

    def to_json(self) -> str:
        """:meth:`to_dict` as JSON."""
        return json.dumps(self.to_dict(), indent=2, sort_keys=True)

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """One row per controller and metric: controller, metric, mean, ci95, runs
        (written to a temporary name and renamed)."""
        path = Path(path)
        temporary = path.with_name(path.name + ".part")
        with open(temporary, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["controller", "metric", "mean", "ci95", "runs"])
            for controller, stats in self.summary.items():
                for metric, value in stats.items():
                    writer.writerow(
                        [controller, metric, repr(value["mean"]), repr(value["ci95"]), self.runs]
                    )
        os.replace(temporary, path)
        return path

    def __repr__(self) -> str:
        return (
            f"Comparison(scenario={self.scenario!r}, controllers={self.controllers}, "
            f"runs={self.runs}, seed={self.seed})"
        )


def compare(
    scenario: Scenario | str,
    controllers: Sequence[str] = ("apf", "pso", "pio", "fsa-pio"),
    runs: int = 20,
    seed: int = 0,
    safety_model: SafetyModel | None = None,
    **scenario_options: Any,
) -> Comparison:
    """Runs every controller on the same ``runs`` Monte-Carlo instances (see the module
    docs) and summarises every metric. ``scenario_options`` go to the built-in
    scenario's constructor (e.g. ``compare("antipodal", n=20)``)."""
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
            Scenario.named(name, seed=seed, **{**scenario_options, **_NOMINAL[name]})
            if name in _NOMINAL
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
    if safety_model is None:
        safety_model = calibrated_frame(nominal)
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
    return Comparison(name, int(runs), int(seed), per_run)
