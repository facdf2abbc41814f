"""Geometries the passing field was not tuned on (gap widths, counts, forest densities,
circles): apf and fsa-pio, 3 seeds, both fields. ``python benchmarks/liveness_unseen.py``"""

import sys

sys.path.insert(0, "benchmarks")
import liveness

import fsapio

cases = {
    "gap n=8 w=80": lambda s: liveness.gap_scenario(8, 80.0, s),
    "gap n=12 w=100": lambda s: liveness.gap_scenario(12, 100.0, s),
    "gap n=16 w=200": lambda s: liveness.gap_scenario(16, 200.0, s),
    "forest 10 drones 70 cyl": lambda s: fsapio.Scenario.forest(10, 70, seed=s + 100),
    "forest 20 drones 40 cyl": lambda s: fsapio.Scenario.forest(20, 40, seed=s + 100),
    "circle 16": lambda s: fsapio.Scenario.antipodal(16, 200.0, s, 0.0),
    "circle 6 r=100": lambda s: fsapio.Scenario.antipodal(6, 100.0, s, 0.0),
    "corridor gap 120": lambda s: fsapio.Scenario.corridor(5, 120.0, seed=s),
}
for name, build in cases.items():
    for field in ["passing", "paper"]:
        for c in ["apf", "fsa-pio"]:
            agg = {}
            for seed in range(3):
                m = fsapio.simulate(
                    build(seed).with_parameters({"apf.field": field}),
                    c,
                    seed=seed,
                    record_every=10**6,
                ).metrics
                for k in [
                    "arrived_fraction",
                    "collisions",
                    "conflicts",
                    "min_separation",
                    "min_obstacle_clearance",
                ]:
                    agg.setdefault(k, []).append(m[k])
            arrived = sum(agg["arrived_fraction"]) / 3
            cells = [
                f"{arrived:.0%}",
                f"{sum(agg['collisions']):.0f}",
                f"{sum(agg['conflicts']) / 3:.1f}",
                f"{min(agg['min_separation']):.1f}",
                f"{min(agg['min_obstacle_clearance']):.1f}",
            ]
            print(f"| {name} | {field} | {c} | " + " | ".join(cells) + " |", flush=True)
