"""Monte-Carlo of the optimiser-based controllers with the repaired and paper-literal
PIO operators and look-ahead costs (``optimiser.pio``, ``optimiser.cost``).

Per scenario: ``--runs`` instances ``Scenario.named(name, seed=k)``, one frame
(``fsapio.comparison.calibrated_frame`` on the nominal geometry) for every controller,
the same seeds; rows ``apf``, ``pso``, ``pio``, ``fsa-apf``, ``fsa-pio`` with the repaired
defaults, then ``pio``/``fsa-pio`` with ``optimiser.pio = literal`` and ``optimiser.cost
= score`` (the paper-literal variants). Printed: mean ± 95% CI half-width of conflicts,
collisions, formation error and arrival (``Comparison.to_markdown``).

Run: ``.venv/bin/python benchmarks/mc_pio_variants.py [--runs K] [--scenarios paper ...]``.
"""

from __future__ import annotations

import argparse
import time

import fsapio
from fsapio import _fsapio
from fsapio.comparison import _NOMINAL, Comparison, calibrated_frame
from fsapio.scenario import Scenario


def batch(name: str, runs: int, controllers, choices, frame) -> dict:
    instances = [Scenario.named(name, seed=k) for k in range(runs)]
    natives = [s._native.with_parameters(list(choices.items())) for s in instances]
    jobs = [(n, c, k) for c in controllers for k, n in enumerate(natives)]
    metrics = _fsapio.run_batch_metrics(jobs, frame._native)
    return {c: metrics[i * runs : (i + 1) * runs] for i, c in enumerate(controllers)}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--scenarios", nargs="+", default=list(fsapio.SCENARIO_NAMES))
    args = parser.parse_args()
    for name in args.scenarios:
        start = time.perf_counter()
        nominal = Scenario.named(name, seed=0, **_NOMINAL.get(name, {}))
        frame = calibrated_frame(nominal)
        per_run = batch(name, args.runs, ["apf", "pso", "pio", "fsa-apf", "fsa-pio"], {}, frame)
        literal = batch(
            name,
            args.runs,
            ["pio", "fsa-pio"],
            {"optimiser.pio": "literal", "optimiser.cost": "score"},
            frame,
        )
        per_run["pio (literal, score)"] = literal["pio"]
        per_run["fsa-pio (literal, score)"] = literal["fsa-pio"]
        score_only = batch(name, args.runs, ["fsa-pio"], {"optimiser.cost": "score"}, frame)
        per_run["fsa-pio (repaired, score)"] = score_only["fsa-pio"]
        print(f"## {name} ({args.runs} runs, {time.perf_counter() - start:.0f} s)\n")
        print(Comparison(name, args.runs, 0, per_run).to_markdown(), flush=True)


if __name__ == "__main__":
    main()
