"""The paper's Table 3, reproduced honestly: fsapio.compare on the paper scenario.

Run: .venv/bin/python examples/table3.py [--runs 50] [--scenario paper]
Prints the markdown table (mean [95% BCa bootstrap interval] over the runs, then every
controller paired with apf on the shared seeds: mean difference [interval], Wilcoxon
signed-rank p) and the conflict ordering; the README's tables are this script's
output with the defaults.
"""

import argparse
import time

import fsapio

CONTROLLERS = ("apf", "pso", "pio", "fsa-pio", "fsa-apf", "fsa-pso", "cbf", "orca")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--scenario", default="paper")
    parser.add_argument("--seed", type=int, default=0)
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


if __name__ == "__main__":
    main()
