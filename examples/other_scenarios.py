"""compare() on the other built-in scenarios, ORCA included where the scenario is planar,
and the two ORCA reference cases of the issue (the symmetric 10-agent circle and a
1 000-agent circle). Run: .venv/bin/python examples/other_scenarios.py [--runs 10]
[--only-reference-cases | --skip-reference-cases]
"""

import argparse
import math
import time

import numpy as np

import fsapio

SHOWN = (
    "conflicts",
    "collisions",
    "min_separation",
    "arrived_fraction",
    "arrival_time",
    "formation_error",
    "safety_score",
)


def row(comparison: fsapio.Comparison, controller: str, label: str) -> str:
    # mean ± the 95% Student-t half-width (0 when every run gave the same value)
    cells = [
        f"{comparison.mean(controller, m):.3g} ± "
        f"{np.nan_to_num(comparison.ci95(controller, m), nan=0.0):.2g}"
        for m in SHOWN
    ]
    return f"| {label} | " + " | ".join(cells) + " |"


def table(comparison: fsapio.Comparison, filtered: fsapio.Comparison) -> str:
    """Every controller of ``comparison``, then fsa-pio of ``filtered`` (the filter on)."""
    lines = ["| controller | " + " | ".join(SHOWN) + " |", "|---|" + "---|" * len(SHOWN)]
    lines += [row(comparison, c, c) for c in comparison.controllers]
    lines.append(row(filtered, "fsa-pio", "fsa-pio + filter"))
    return "\n".join(lines)


def overlaps(result: fsapio.SimResult, radius: float) -> tuple[int, float]:
    """Pairs (over all recorded steps) closer than two radii, and the deepest overlap as a
    fraction of two radii."""
    pairs, deepest = 0, 0.0
    for p in result.positions:
        d = np.linalg.norm(p[:, None, :2] - p[None, :, :2], axis=2)
        iu = np.triu_indices(len(p), 1)
        close = d[iu] < 2 * radius
        pairs += int(close.sum())
        if close.any():
            deepest = max(deepest, float(1 - d[iu][close].min() / (2 * radius)))
    return pairs, deepest


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument(
        "--only-reference-cases", action="store_true", help="only ORCA's two reference cases"
    )
    parser.add_argument(
        "--skip-reference-cases", action="store_true", help="only the built-in scenarios"
    )
    args = parser.parse_args()
    planar = ("apf", "pso", "pio", "fsa-apf", "fsa-pio", "cbf", "orca")
    for name, options in (
        ()
        if args.only_reference_cases
        else (
            ("antipodal", {"n": 10, "noise": 1.0}),
            ("crossing", {}),
            ("forest", {}),
            ("corridor", {}),
        )
    ):
        c = fsapio.compare(name, planar, runs=args.runs, **options)
        filtered = fsapio.compare(
            name, ("fsa-pio",), runs=args.runs, parameters={"filter.cbf": True}, **options
        )
        print(
            f"\n### {name} {options or ''} ({args.runs} runs)\n\n{table(c, filtered)}", flush=True
        )
    if args.skip_reference_cases:
        return

    print("\n### ORCA's reference cases\n")
    symmetric = fsapio.Scenario.antipodal(n=10, radius=200.0)
    for controller in ("orca", "fsa-pio", "apf"):
        m = fsapio.simulate(symmetric, controller, record_every=100).metrics
        print(
            f"symmetric 10-agent circle, {controller}: {m['arrived_fraction'] * 10:.0f} of 10 "
            f"arrive, min separation {m['min_separation']:.1f} m"
        )
    n = 1000
    # ORCA's topological cap (10 nearest) for both, so that neither sees 1 000 neighbours
    # when the circle converges on its centre; one frozen frame (calibrated once) for both.
    big = fsapio.Scenario.antipodal(
        n=n, radius=20.0 * n / (2 * math.pi), noise=1.0
    ).with_parameters({"safety.max_neighbors": 10})
    frame = fsapio.runs.calibrated_frame(big)
    for controller in ("orca", "apf", "fsa-apf", "fsa-pio"):
        started = time.perf_counter()
        r = fsapio.simulate(big, controller, record_every=100, safety_model=frame)
        print(f"({controller}: {time.perf_counter() - started:.0f} s)", flush=True)
        pairs, deepest = overlaps(r, radius=8.25)
        m = r.metrics
        print(
            f"{n}-agent circle, {controller}: collisions {m['collisions']:.0f}, conflicts "
            f"{m['conflicts']:.0f}, min separation {m['min_separation']:.2f} m, arrived "
            f"{m['arrived_fraction']:.2%}; sampled pairs closer than two ORCA radii (16.5 m): "
            f"{pairs}, deepest "
            f"{deepest:.1%}; zones safe/alert/high-risk {m['zone_safe']:.2%}/"
            f"{m['zone_alert']:.2%}/{m['zone_high_risk']:.2%}"
        )


if __name__ == "__main__":
    main()
