"""The paper's Table 3, reproduced honestly: fsapio.compare on the paper scenario.

Run: .venv/bin/python examples/table3.py [--runs 50] [--scenario paper]
Prints the markdown table (mean [95% BCa bootstrap interval] over the runs, then every
controller paired with apf on the shared seeds: mean difference [interval], Wilcoxon
signed-rank p), the conflict ordering, and a table of variants: fsa-pio with the safety
filter and the paper-literal variants (the paper's field, the apf-range frame,
per-snapshot zones, the score-only cost, the literal PIO, and all of them together),
each on the same Monte-Carlo instances (``--variant-runs``, default ``--runs``) and
scored in its own calibration's frame. The README's tables are this script's output
with the defaults.
"""

import argparse
import time
from typing import Any

import fsapio

CONTROLLERS = ("apf", "pso", "pio", "fsa-pio", "fsa-apf", "fsa-pso", "cbf", "orca")

PAPER_LITERAL: dict[str, Any] = {
    "apf.field": "paper",
    "safety.calibration": "apf-range",
    "optimiser.cost": "score",
    "optimiser.pio": "literal",
}

#: (row label, controller, parameters) of the variant table.
VARIANTS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    ("fsa-pio + filter", "fsa-pio", {"filter.cbf": True}),
    ("apf, paper field", "apf", {"apf.field": "paper"}),
    ("fsa-pio, paper field", "fsa-pio", {"apf.field": "paper"}),
    ("fsa-pio, apf-range frame", "fsa-pio", {"safety.calibration": "apf-range"}),
    ("fsa-pio, per-snapshot zones", "fsa-pio", {"safety.per_snapshot": True}),
    ("fsa-pio, score-only cost", "fsa-pio", {"optimiser.cost": "score"}),
    ("fsa-pio, literal PIO", "fsa-pio", {"optimiser.pio": "literal"}),
    ("fsa-pio, all paper-literal", "fsa-pio", PAPER_LITERAL),
    (
        "fsa-pio, all paper-literal + per-snapshot",
        "fsa-pio",
        {**PAPER_LITERAL, "safety.per_snapshot": True},
    ),
)

VARIANT_METRICS = (
    ("conflicts", "Conflicts"),
    ("collisions", "Collisions"),
    ("min_separation", "Min separation (m)"),
    ("arrived_fraction", "Arrived"),
    ("formation_error", "Formation error (m)"),
    ("safety_score", "Safety score"),
)


def cell(comparison: fsapio.Comparison, controller: str, metric: str) -> str:
    """``mean [low, high]`` (``mean (n/a)`` for a degenerate sample)."""
    mean = comparison.mean(controller, metric)
    low, high = comparison.interval_of(controller, metric)
    if low != low:  # NaN: every run gave the same value
        return f"{mean:.4g} (n/a)"
    return f"{mean:.4g} [{low:.4g}, {high:.4g}]"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--variant-runs", type=int, default=None)
    parser.add_argument("--scenario", default="paper")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-variants", action="store_true")
    args = parser.parse_args()
    start = time.perf_counter()
    comparison = fsapio.compare(
        args.scenario, CONTROLLERS, runs=args.runs, seed=args.seed, baseline="apf"
    )
    print(comparison.to_markdown())
    order = sorted(CONTROLLERS, key=lambda c: comparison.mean(c, "conflicts"))
    print(
        "conflicts, fewest first: "
        + " < ".join(f"{c} ({comparison.mean(c, 'conflicts'):.2f})" for c in order)
    )
    print(f"({args.runs} runs per controller in {time.perf_counter() - start:.0f} s)")
    if args.no_variants:
        return
    runs = args.variant_runs or args.runs
    print()
    print(f"Variants ({runs} runs each, same seeds; {comparison.interval_label}):")
    print()
    print("| Variant | " + " | ".join(label for _, label in VARIANT_METRICS) + " | s |")
    print("|---|" + "---|" * (len(VARIANT_METRICS) + 1))
    for label, controller, parameters in VARIANTS:
        began = time.perf_counter()
        variant = fsapio.compare(
            args.scenario, (controller,), runs=runs, seed=args.seed, parameters=parameters
        )
        cells = " | ".join(cell(variant, controller, metric) for metric, _ in VARIANT_METRICS)
        print(f"| {label} | {cells} | {time.perf_counter() - began:.0f} |", flush=True)


if __name__ == "__main__":
    main()
