"""Would persistence of the high-risk zone help §2a? An offline study, nothing in the
library changes.

DAIDALUS (the DO-365 detect-and-avoid alerting logic) keeps an alert for a while after
its condition clears (hysteresis) and may ask for m of the last n samples before it
raises one (against flicker). On the §2a reference flights of ``--scenarios`` (plain
APF, the paper's field, no filter; seeds 1..runs; scored in the default general frame,
every step recorded) this script applies, after the fact, to each drone's high-risk
flag h(t) = [score(t) ≥ θ2]:

* hold H s: flagged at t when h(t') for some t' in [t − H, t];
* m of n: flagged at t when h holds at ≥ m of the last n steps (t included);

and prints recall and share (docs/method.md §2a) for each against the danger label
(``fsapio.danger_labels``). H = 0 / 1 of 1 is the zone as the library computes it, a
check against ``benchmarks/zones_general.py``.

    .venv/bin/python benchmarks/zone_persistence.py --runs 10
"""

from __future__ import annotations

import argparse

import numpy as np

import fsapio

OPTIONS = {"antipodal": {"n": 20, "noise": 1.0}}
HOLDS = (0.0, 0.5, 1.0, 2.0, 3.0)
CONFIRMS = ((2, 3), (3, 5))


def flights(name: str, runs: int):
    for seed in range(1, runs + 1):
        scenario = fsapio.Scenario.named(name, seed=seed, **OPTIONS.get(name, {}))
        reference = scenario.with_parameters({"apf.field": "paper", "filter.cbf": False})
        run = fsapio.simulate(reference, "apf", record=("positions", "scores"))
        labels = fsapio.danger_labels(reference, run.times, run.positions)
        theta2 = reference.parameters()["safety.theta2"]
        yield run.scores >= theta2, labels, float(run.times[1] - run.times[0])


def held(high: np.ndarray, steps: int) -> np.ndarray:
    """h(t') for some t' in [t − steps, t] (per column)."""
    out = high.copy()
    for k in range(1, steps + 1):
        out[k:] |= high[:-k]
    return out


def confirmed(high: np.ndarray, m: int, n: int) -> np.ndarray:
    counts = np.zeros(high.shape, dtype=int)
    for k in range(n):
        counts[k:] += high[: len(high) - k]
    return counts >= m


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--scenarios", nargs="+", default=["paper", "forest", "corridor"])
    args = parser.parse_args()
    print("| scenario | rule | recall | share |")
    print("|---|---|---|---|")
    for name in args.scenarios:
        data = list(flights(name, args.runs))
        dt = data[0][2]
        holds = [(h, round(h / dt)) for h in HOLDS]
        rules = [(f"hold {h:g} s", lambda x, s=s: held(x, s)) for h, s in holds]
        rules += [(f"{m} of {n}", lambda x, m=m, n=n: confirmed(x, m, n)) for m, n in CONFIRMS]
        for label, rule in rules:
            flagged = np.concatenate([rule(high).ravel() for high, _, _ in data])
            danger = np.concatenate([labels.ravel() for _, labels, _ in data])
            recall = flagged[danger].mean() if danger.any() else float("nan")
            print(f"| {name} | {label} | {recall:.1%} | {flagged.mean():.1%} |", flush=True)


if __name__ == "__main__":
    main()
