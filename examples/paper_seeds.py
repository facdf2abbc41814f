"""apf vs fsa-apf on the paper scenario over 20 Monte-Carlo seeds (the README table).

One frozen frame, fitted on a plain-APF run of the nominal geometry, scores every run.
Prints mean ± 95% CI half-width (1.96 s/√n) of each metric, then the per-snapshot vs
frozen-frame high-risk occupancy of one run. Run: .venv/bin/python examples/paper_seeds.py
"""

import numpy as np

import fsapio

RUNS = 20
KEYS = (
    "conflicts",
    "drone_conflicts",
    "obstacle_conflicts",
    "collisions",
    "min_separation",
    "arrived_fraction",
    "formation_error",
    "safety_score",
    "zone_high_risk",
    "stalled",
)


def main() -> None:
    nominal = fsapio.Scenario.paper(seed=0, perturbation=0.0)
    frame = fsapio.simulate(nominal, "apf").safety_model
    table = {}
    for controller in fsapio.CONTROLLER_NAMES:
        runs = [
            fsapio.simulate(
                fsapio.Scenario.paper(seed=s),
                controller,
                seed=s,
                record_every=4000,
                safety_model=frame,
            ).metrics
            for s in range(RUNS)
        ]
        table[controller] = {k: np.array([m[k] for m in runs]) for k in KEYS}
    print("| metric | " + " | ".join(table) + " |")
    print("|---|" + "---|" * len(table))
    for k in KEYS:
        cells = [
            f"{v[k].mean():.3g} ± {1.96 * v[k].std(ddof=1) / np.sqrt(RUNS):.2g}"
            for v in table.values()
        ]
        print(f"| {k} | " + " | ".join(cells) + " |")
    print(
        "| worst min_separation | "
        + " | ".join(f"{v['min_separation'].min():.3g}" for v in table.values())
        + " |"
    )
    print(
        "| total collisions | "
        + " | ".join(f"{v['collisions'].sum():.0f}" for v in table.values())
        + " |"
    )

    run = fsapio.simulate(
        fsapio.Scenario.paper(seed=0), "fsa-apf", safety_model=frame, record_every=10
    )
    snapshot = np.array([fsapio.pca_score(m) for m in run.indicators])
    print(
        f"\nhigh-risk drone-steps: frozen frame {np.mean(run.zones == 2):.2%}, "
        f"per-snapshot {np.mean(snapshot >= 0.7):.2%}; steps with a high-risk drone: "
        f"frozen {np.mean((run.zones == 2).any(axis=1)):.2%}, "
        f"per-snapshot {np.mean((snapshot >= 0.7).any(axis=1)):.2%}"
    )


if __name__ == "__main__":
    main()
