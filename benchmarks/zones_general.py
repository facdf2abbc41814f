"""docs/method.md §2a with the frame a user gets by default: the general frame.

For every case, ``--runs`` plain-APF reference flights (seeds 1..runs; the assessment
flies them with the paper's field, no filter) are scored in

* ``general-1`` — the shipped general frame of the scenario's row layout, with the
  closest-approach columns (``safety.columns = "closest-approach"``, the default);
* ``general-1 paper`` — the shipped general frame of the paper's columns
  (``safety.columns = "paper"``);
* ``scenario`` — a frame calibrated on the seed-0 instance (danger-weighted,
  ``safety.frame = "scenario"``): what ``simulate`` and ``fsapio run`` calibrated on
  by default before the general frame (the instance they fly);
* ``nominal`` — a frame calibrated on the seed-0 nominal geometry (perturbation or
  noise 0): what ``compare`` and ``assess_frame`` calibrated on before (the same as
  ``scenario`` for the forest, the slalom and the generated scenarios).

The general frames were fitted on the generated library of
``benchmarks/frame_library.py`` (``benchmarks/fit_general_frame.py``): no built-in
scenario and none of the cases below is in it. The "unseen" rows are geometries
nobody tuned for: other sizes and perturbations of the built-ins, a slalom of
cylinders, and generated scenarios of the library's families drawn with other seeds
than the library's (``library(…, offset=1000)``).

    .venv/bin/python benchmarks/zones_general.py              # benchmarks/ZONES.md
    .venv/bin/python benchmarks/zones_general.py --runs 4     # quicker, noisier
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from frame_library import FAMILIES, library

import fsapio

CASES = [
    ("paper", {}),
    ("antipodal", {"n": 20, "noise": 1.0}),
    ("crossing", {}),
    ("forest", {}),
    ("corridor", {}),
]
UNSEEN = [
    ("paper", {"perturbation": 2.0}),
    ("antipodal", {"n": 32, "radius": 300.0, "noise": 1.0}),
    ("forest", {"n": 16, "n_obstacles": 60}),
    ("corridor", {"n": 7, "gap": 120.0}),
    ("crossing", {"n": 9}),
]
FRAMES = {
    "general-1": {},
    "general-1 paper": {"safety.columns": "paper"},
    "scenario": {"safety.frame": "scenario"},
    "nominal": {"safety.frame": "scenario"},
}


def slalom(seed: int) -> fsapio.Scenario:
    """A V of 6 weaving east through 4 staggered cylinders (examples/assess_frames.py)."""
    base = fsapio.Scenario.corridor(n=6, gap=200.0, seed=seed, perturbation=1.0)
    data = base.to_dict()
    shift = 25.0 * ((seed * 7919) % 5 - 2)
    data["obstacles"] = [
        [600.0 + 250.0 * k, (60.0 if k % 2 else -60.0) + shift, 35.0, 200.0] for k in range(4)
    ]
    data["name"] = "slalom"
    return fsapio.Scenario.from_dict(data)


def pct(x: float) -> str:
    return "–" if math.isnan(x) else f"{100 * x:.1f}%"


def row(label: str, frame: str, a: fsapio.FrameAssessment, seconds: float) -> str:
    auc = "–" if math.isnan(a.auc) else f"{a.auc:.3f}"
    verdict = "pass" if a.passes else "**fail**"
    return (
        f"| {label} | {frame} | {auc} | {pct(a.recall)} | {pct(a.share)} | "
        f"{pct(a.danger_safe)} | {a.danger_steps} / {a.drone_steps} | {verdict} | {seconds:.0f} |"
    )


def assess(
    label: str,
    instance: fsapio.Scenario,
    tests: list[fsapio.Scenario],
    frames,
    nominal: fsapio.Scenario | None = None,
) -> None:
    for frame_name, parameters in frames.items():
        start = time.perf_counter()
        fitted_on = nominal if frame_name == "nominal" and nominal is not None else instance
        frame = fsapio.default_frame(fitted_on.with_parameters(parameters))
        runs = [t.with_parameters(parameters) for t in tests]
        a = fsapio.assess_frame(runs, frame)
        print(row(label, frame_name, a, time.perf_counter() - start), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=10)
    parser.add_argument("--frames", default=",".join(FRAMES))
    parser.add_argument(
        "--library", type=int, default=4, help="unseen generated scenarios per family"
    )
    parser.add_argument("--skip-built-in", action="store_true")
    args = parser.parse_args()
    frames = {name: FRAMES[name] for name in args.frames.split(",")}
    print("| case | frame | AUC | recall | share | danger ≤ θ1 | danger / drone-steps | test | s |")
    print("|---|---|---|---|---|---|---|---|---|")
    cases = (
        []
        if args.skip_built_in
        else [(n, o, "") for n, o in CASES] + [(n, o, " (unseen)") for n, o in UNSEEN]
    )
    for name, options, tag in cases:
        label = name + "".join(f" {k}={v}" for k, v in options.items()) + tag
        instance = fsapio.Scenario.named(name, seed=0, **options)
        nominal = fsapio.Scenario.named(
            name, seed=0, **{**options, **fsapio.scenario.NOMINAL_OPTIONS.get(name, {})}
        )
        tests = [fsapio.Scenario.named(name, seed=k, **options) for k in range(1, args.runs + 1)]
        assess(label, instance, tests, frames, nominal)
    if not args.skip_built_in:
        tests = [slalom(seed) for seed in range(1, args.runs + 1)]
        assess("slalom (unseen)", slalom(0), tests, frames)
    if args.library:
        generated = library(args.library, offset=1000)
        for f, family in enumerate(FAMILIES):
            chunk = generated[f * args.library : (f + 1) * args.library]
            # each generated scenario is its own geometry: flown once, the per-scenario
            # frame calibrated on the first
            assess(f"library-{family} ×{len(chunk)} (unseen seeds)", chunk[0], chunk, frames)


if __name__ == "__main__":
    main()
