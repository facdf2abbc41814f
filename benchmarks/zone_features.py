"""Can any frame of the paper's indicators pass docs/method.md §2a's test in the forest?

The test asks the high-risk zone to catch ≥ 90% of danger drone-steps (in conflict
within T_c = 3 s) while holding ≤ 10% of them. The default ``danger-weighted`` frame
(a logistic regression of danger on the standardised indicator row) fails it in the
forest. This script asks whether that is the model's fault or the indicators': on the
same plain-APF reference flights the assessment uses (``apf.field = "paper"``), it fits

* a logistic regression on the indicator row (what ``danger-weighted`` is),
* gradient boosting on the indicator row (a flexible, non-monotone model: a ceiling for
  any score built from these columns),
* a logistic regression on the row plus two *closest-approach* columns, from the
  current state at constant velocity over T_c: the least distance to any other drone
  (closest point of approach of each pair, clipped to [0, T_c]) and the least obstacle
  clearance (13 points over [0, T_c]); both clipped at R = 300 m,

on seeds 11–18 (``--train``) and scores them on seeds 1–10 (``--test``): the ROC AUC,
and the recall of the top 10% of scores on the test runs (the best any threshold of
that score can do within the share limit; ≥ 90% is needed to pass). scikit-learn
(pinned in requirements-dev.txt) does the fitting. Labels and features are computed
here in NumPy from the recorded positions and velocities (every step), independently
of fsapio's ``simulation/frame/assess.rs``.

Run: ``.venv/bin/python benchmarks/zone_features.py [--scenarios forest corridor ...]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from sklearn.ensemble import HistGradientBoostingClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.metrics import roc_auc_score
from sklearn.preprocessing import StandardScaler

import fsapio

HORIZON = 3.0  # s, T_c of the danger label
RANGE = 300.0  # m, the clip of the closest-approach columns (the perception radius)
OPTIONS = {"antipodal": {"n": 20, "noise": 1.0}}


def clearance(points: np.ndarray, cylinders: list[tuple[float, float, float, float]]) -> np.ndarray:
    """Least signed clearance of points (..., 3) to vertical cylinders on the ground."""
    out = np.full(points.shape[:-1], np.inf)
    for cx, cy, radius, height in cylinders:
        radial = np.hypot(points[..., 0] - cx, points[..., 1] - cy) - radius
        above = points[..., 2] - height
        outside = np.hypot(np.maximum(radial, 0.0), np.maximum(above, 0.0))
        inside = (radial < 0) & (above < 0)
        out = np.minimum(out, np.where(inside, np.maximum(radial, above), outside))
    return out


def flight(name: str, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(indicator rows, [closest-approach columns, obstacle-danger flag], danger labels)
    of one reference flight."""
    scenario = fsapio.Scenario.named(name, seed=seed, **OPTIONS.get(name, {}))
    scenario = scenario.with_parameters({"apf.field": "paper"})
    params = scenario.parameters()
    dt, conflict = params["sim.dt"], params["metrics.conflict_distance"]
    obstacle_conflict = params["metrics.obstacle_conflict_distance"]
    cylinders = [(o.center_x, o.center_y, o.radius, o.height) for o in scenario.obstacles]
    result = fsapio.simulate(scenario, "apf", record_every=1)
    p, v, rows = result.positions, result.velocities, result.indicators
    steps, n, _ = p.shape
    offset = p[:, :, None] - p[:, None]
    distance = np.linalg.norm(offset, axis=-1) + np.where(np.eye(n, dtype=bool), np.inf, 0.0)
    in_conflict = distance.min(axis=2) < conflict
    obstacle_conflict_now = np.zeros_like(in_conflict)
    if cylinders:
        obstacle_conflict_now = clearance(p, cylinders) < obstacle_conflict
        in_conflict |= obstacle_conflict_now
    # Danger at t: in conflict at some s with t < s <= t + T_c.
    ahead = round(HORIZON / dt)
    total = np.vstack([np.zeros((1, n)), np.cumsum(in_conflict, axis=0)])
    t = np.arange(steps)
    danger = total[np.minimum(t + ahead + 1, steps)] - total[t + 1] > 0
    by_obstacle = np.vstack([np.zeros((1, n)), np.cumsum(obstacle_conflict_now, axis=0)])
    obstacle_danger = by_obstacle[np.minimum(t + ahead + 1, steps)] - by_obstacle[t + 1] > 0
    relative = v[:, :, None] - v[:, None]
    speed2 = np.maximum((relative * relative).sum(-1), 1e-12)
    t_cpa = np.clip(-(offset * relative).sum(-1) / speed2, 0.0, HORIZON)
    cpa = np.linalg.norm(offset + relative * t_cpa[..., None], axis=-1)
    cpa += np.where(np.eye(n, dtype=bool), np.inf, 0.0)
    drone_cpa = np.minimum(cpa.min(axis=2), RANGE)
    if cylinders:
        times = np.linspace(0.0, HORIZON, 13)
        path = p[:, :, None, :] + v[:, :, None, :] * times[None, None, :, None]
        obstacle_cpa = np.minimum(clearance(path, cylinders).min(axis=2), RANGE)
    else:
        obstacle_cpa = np.full((steps, n), RANGE)
    extra = np.stack([drone_cpa.ravel(), obstacle_cpa.ravel(), obstacle_danger.ravel()], axis=1)
    return rows.reshape(steps * n, -1), extra, danger.ravel()


def pooled(name: str, seeds: range) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    parts = [flight(name, s) for s in seeds]
    return tuple(np.concatenate([part[k] for part in parts]) for k in range(3))  # type: ignore[return-value]


def top_share_recall(score: np.ndarray, danger: np.ndarray, share: float = 0.1) -> float:
    return float((score[danger] >= np.quantile(score, 1.0 - share)).mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--scenarios", nargs="+", default=["forest", "corridor", "paper", "antipodal"]
    )
    parser.add_argument("--train", type=int, nargs=2, default=[11, 18], metavar=("FIRST", "LAST"))
    parser.add_argument("--test", type=int, nargs=2, default=[1, 10], metavar=("FIRST", "LAST"))
    args = parser.parse_args()
    print(f"train seeds {args.train[0]}–{args.train[1]}, test seeds {args.test[0]}–{args.test[1]}")
    print("| scenario | model | columns | AUC (test) | recall of the top 10% (test) |")
    print("|---|---|---|--:|--:|")
    for name in args.scenarios:
        start = time.perf_counter()
        rows, extra, danger = pooled(name, range(args.train[0], args.train[1] + 1))
        test_rows, test_extra, test_danger = pooled(name, range(args.test[0], args.test[1] + 1))
        if danger.sum() < 20 or test_danger.sum() < 20:
            counts = f"{danger.sum()}, {test_danger.sum()}"
            print(f"| {name} | – | – | – | too little danger ({counts}) |")
            continue
        obstacle_share = test_extra[test_danger, 2].mean()
        extra, test_extra = extra[:, :2], test_extra[:, :2]
        width = rows.shape[1]
        cases = [
            ("logistic", f"{width} indicators", rows, test_rows, False),
            ("boosting", f"{width} indicators", rows, test_rows, True),
            (
                "logistic",
                f"{width} + 2 closest-approach",
                np.column_stack([rows, extra]),
                np.column_stack([test_rows, test_extra]),
                False,
            ),
        ]
        for model_name, columns, train_x, test_x, boosted in cases:
            if boosted:
                model = HistGradientBoostingClassifier(class_weight="balanced", random_state=0)
                score = model.fit(train_x, danger).predict_proba(test_x)[:, 1]
            else:
                scaler = StandardScaler().fit(train_x)
                model = LogisticRegression(class_weight="balanced", max_iter=5000)
                model.fit(scaler.transform(train_x), danger)
                score = model.decision_function(scaler.transform(test_x))
            auc = roc_auc_score(test_danger, score)
            recall = top_share_recall(score, test_danger)
            print(f"| {name} | {model_name} | {columns} | {auc:.3f} | {100 * recall:.1f}% |")
        print(
            f"<!-- {name}: test danger {test_danger.sum()} of {test_danger.size} drone-steps, "
            f"{100 * obstacle_share:.0f}% of them with an obstacle conflict in their window; "
            f"{time.perf_counter() - start:.0f} s -->",
            flush=True,
        )


if __name__ == "__main__":
    main()
