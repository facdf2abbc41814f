"""Harder paper-like scenarios, where plain APF with the default (passing) field still
meets conflicts: the paper scenario (docs/method.md §6) with denser oncoming traffic
and crossing flows through its gates.

``paper_rush(seed, flows=...)`` starts from ``Scenario.paper(seed)`` — its V of 5, its
five cylinders and their Monte-Carlo shifts — and

* lengthens the oncoming trail (along y = 15 m, flying west) from 3 to ``oncoming``
  drones, 30 m apart;
* adds ``flows`` crossing trails of ``crossing`` drones (25 m apart, 10 m/s) flying
  north→south and south→north alternately, the k-th through x = 1 400 − 200 k m (the
  second gate, then the splitting cylinder's side), timed to reach the route
  (y = 0) when the formation does, ± 8 s drawn from the seed;
* flies 300 s (the crossing trails need about 280 s).

Nothing here was tuned on an optimiser-based controller: the numbers were chosen
with ``apf`` alone so that it meets conflicts on most seeds.
"""

from __future__ import annotations

import numpy as np

import fsapio

SPEED = 10.0
REACH = 1300.0  # m from the route at which a crossing trail starts


def paper_rush(
    seed: int,
    *,
    oncoming: int = 6,
    flows: int = 3,
    crossing: int = 5,
    lead: float = 20.0,
    spacing: float = 20.0,
    perturbation: float = 1.0,
) -> fsapio.Scenario:
    data = fsapio.Scenario.paper(seed=seed, perturbation=perturbation).to_dict()
    rng = np.random.default_rng([seed, 7])
    positions = [list(p) for p in data["positions"]]
    velocities = [list(v) for v in data["velocities"]]
    groups = data["groups"]
    trail = groups[1]
    start, goal = np.array(trail["start"]), np.array(trail["goal"])
    heading = (goal - start) / np.linalg.norm(goal - start)
    for k in range(len(trail["slots"]), oncoming):
        trail["slots"].append([-30.0 * k, 0.0, 0.0])
        trail["members"].append(len(positions))
        positions.append(list(start - heading * 30.0 * k))
        velocities.append(list(heading * SPEED))
    for f in range(flows):
        x = 1400.0 - 200.0 * f
        t_meet = x / SPEED - lead + perturbation * rng.uniform(-8.0, 8.0)  # the formation's arrival
        side = 1.0 if f % 2 == 0 else -1.0
        y0 = side * SPEED * t_meet
        start = np.array([x, y0, 60.0])
        goal = np.array([x, -side * REACH, 60.0])
        heading = (goal - start) / np.linalg.norm(goal - start)
        members = []
        for k in range(crossing):
            members.append(len(positions))
            positions.append(list(start - heading * spacing * k))
            velocities.append(list(heading * SPEED))
        groups.append(
            {
                "start": list(start),
                "goal": list(goal),
                "cruise_speed": SPEED,
                "members": members,
                "slots": [[-spacing * k, 0.0, 0.0] for k in range(crossing)],
            }
        )
    data["positions"], data["velocities"] = positions, velocities
    data["name"] = "paper-rush"
    data["parameters"]["sim.duration"] = 300.0
    return fsapio.Scenario.from_dict(data)


CONTROLLERS = ("apf", "pso", "pio", "fsa-pio")
METRICS = ("conflicts", "collisions", "min_separation", "formation_error", "arrived_fraction")
VARIANTS = (
    ("default field", {}),
    ('paper field (apf.field = "paper")', {"apf.field": "paper"}),
)


def main() -> None:
    """Table 3 on ``paper_rush``: every controller on the same instances (seeds
    ``--seed`` …), paired against apf (Wilcoxon signed-rank, Holm across metrics), in
    the default field and in the paper's field.

        .venv/bin/python benchmarks/paper_rush.py --runs 10   # benchmarks/ZONES.md
    """
    import argparse
    import time

    parser = argparse.ArgumentParser(description="Table 3 on the harder paper-like scenario")
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--controllers", default=",".join(CONTROLLERS))
    parser.add_argument("--variants", default="0,1")
    args = parser.parse_args()
    controllers = tuple(args.controllers.split(","))
    instances = [paper_rush(args.seed + k) for k in range(args.runs)]
    for index in map(int, args.variants.split(",")):
        label, parameters = VARIANTS[index]
        start = time.perf_counter()
        comparison = fsapio.compare(
            instances,
            controllers,
            runs=args.runs,
            seed=args.seed,
            baseline="apf",
            parameters=parameters,
        )
        print(
            f"\n### paper-rush, {label}: {args.runs} runs, seeds {args.seed}…"
            f"{args.seed + args.runs - 1} ({time.perf_counter() - start:.0f} s)\n"
        )
        print(comparison.frame_label + "\n")
        print("| controller | " + " | ".join(METRICS) + " |")
        print("|---" * (len(METRICS) + 1) + "|")
        for c in controllers:
            cells = []
            for m in METRICS:
                low, high = comparison.interval_of(c, m)
                mean = comparison.mean(c, m)
                cells.append(f"{mean:.3g} [{low:.3g}, {high:.3g}]" if low == low else f"{mean:.3g}")
            print(f"| {c} | " + " | ".join(cells) + " |")
        print("\npaired against apf: mean difference, Wilcoxon p (Holm-adjusted)\n")
        print("| controller | " + " | ".join(METRICS) + " |")
        print("|---" * (len(METRICS) + 1) + "|")
        for c in controllers:
            if c == "apf":
                continue
            cells = []
            for m in METRICS:
                t = comparison.paired[c][m]
                cells.append(f"{t.difference:+.3g}, p {t.p_value:.3g} ({t.p_holm:.3g})")
            print(f"| {c} | " + " | ".join(cells) + " |")
        print(
            "\nper run conflicts: "
            + "; ".join(
                f"{c} {[int(r['conflicts']) for r in comparison.per_run[c]]}" for c in controllers
            ),
            flush=True,
        )


if __name__ == "__main__":
    main()
