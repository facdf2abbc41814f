"""ORCA (pyrvo) on the safety filter's dense random cases, beside the Rust side
(``crates/fsapio-core/examples/filter_dense.rs``), with the same radii per agent.

    DUMP=/tmp/dense.jsonl SEED_OFFSET=1000 cargo run --release -p fsapio-core \\
        --example filter_dense -- 100
    .venv/bin/python benchmarks/bench_filter.py /tmp/dense.jsonl

Per drone count: cases where some pair came closer than r_i + r_j, cases where some
drone ends more than 2 m from its goal after 8x the straight-line time, and the
smallest gap to r_i + r_j. ORCA's radius per agent is the body radius (plus half of
``filter.margin`` = 1 m, the separation the filter keeps), its preferred velocity the
adapter's (toward the drone's moving target).
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict

import numpy as np

import fsapio
from fsapio.orca import simulate_orca


def main(path: str) -> None:
    rows: dict[int, list[tuple[bool, bool, float]]] = defaultdict(list)
    with open(path, encoding="utf-8") as f:
        for line in f:
            case = json.loads(line)
            n = case["n"]
            radii = np.array(case["radii"])
            starts, goals = np.array(case["starts"]), np.array(case["goals"])
            scenario = fsapio.Scenario(
                starts, goals=goals, parameters={"sim.duration": case["duration"]}
            )
            _, positions, _ = simulate_orca(scenario, radii=radii + 0.5)
            i, j = np.triu_indices(n, 1)
            gaps = np.linalg.norm(positions[:, i] - positions[:, j], axis=2) - (radii[i] + radii[j])
            final = np.linalg.norm(positions[-1] - goals, axis=1)
            rows[n].append((bool(gaps.min() < 0), bool(final.max() > 2.0), float(gaps.min())))
    print("controller, drones, cases, collided, stuck(>2 m at 8x), min gap to r_i+r_j (m)")
    for n in sorted(rows):
        r = rows[n]
        print(
            f"orca, {n}, {len(r)}, {sum(c for c, _, _ in r)}, {sum(s for _, s, _ in r)}, "
            f"{min(g for _, _, g in r):.3f}"
        )


if __name__ == "__main__":
    main(sys.argv[1])
