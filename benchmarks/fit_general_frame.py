"""Fits the general safety frame shipped with fsapio (docs/method.md §2a "The general
frame") and writes ``python/fsapio/frames/general.json``.

One danger-weighted frame per row layout — the closest-approach columns or the paper's
(``safety.columns``), without and with obstacles: 9, 12, 8 and 10 columns — each fitted
by :func:`fsapio.calibrate_on` on the reference flights (plain APF, the paper's field,
no filter) of the generated library of ``benchmarks/frame_library.py``: its
obstacle-free families for the layouts without obstacle columns, its obstacle
families for the others. No built-in scenario is in the library, so every built-in
instance the frame is tested on (``examples/assess_frames.py``) is unseen by it.

The file also records the parameters the frames' meaning rests on, with the values
they were fitted with (the defaults): a scenario that changes one of them is not
scored in the general frame but calibrated on itself (``simulation/frame/general.rs``).

    .venv/bin/python benchmarks/fit_general_frame.py            # writes the file
    .venv/bin/python benchmarks/fit_general_frame.py --check    # refits, compares

After writing, ``make build`` compiles the new file into the core (``include_str!``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from frame_library import FAMILIES, LIBRARY_SEED, library

import fsapio

NAME = "general-1"
PER_FAMILY = 40
OUT = Path(__file__).resolve().parents[1] / "python" / "fsapio" / "frames" / "general.json"
#: The parameters a frame's meaning rests on: the rows (the indicators' constants), the
#: scale (θ1, θ2, μ, the calibration) and the danger label (the conflict distances).
PARAMETERS = (
    "safety.perception_radius",
    "safety.tau",
    "safety.k_r",
    "safety.d0",
    "safety.max_neighbors",
    "safety.approach_horizon",
    "safety.theta1",
    "safety.theta2",
    "safety.variance_threshold",
    "safety.calibration",
    "metrics.conflict_distance",
    "metrics.obstacle_conflict_distance",
)
LAYOUTS = (
    ("closest-approach", False),
    ("closest-approach", True),
    ("paper", False),
    ("paper", True),
)


def fit(per_family: int) -> dict[str, object]:
    scenarios = library(per_family)
    default = fsapio.Scenario.paper()
    defaults = default.parameters()
    # a count's "none" is 0 and a flag 0 or 1, as the core reads a parameter
    values = {name: 0 if defaults[name] is None else defaults[name] for name in PARAMETERS}
    frames = []
    for columns, obstacles in LAYOUTS:
        chosen = [
            s.with_parameters({"safety.columns": columns})
            for s in scenarios
            if bool(s.obstacles) == obstacles
        ]
        start = time.perf_counter()
        frame = fsapio.calibrate_on(chosen, "danger-weighted").with_name(NAME)
        print(
            f"{columns}, {'obstacles' if obstacles else 'no obstacles'}: {frame.n_features} "
            f"columns, {len(chosen)} flights, {time.perf_counter() - start:.0f} s",
            file=sys.stderr,
        )
        frames.append(json.loads(frame.to_json()))
    counts = {family: per_family for family in FAMILIES}
    description = (
        f"Danger-weighted frames (docs/method.md §2a), one per row layout, fitted by "
        f"benchmarks/fit_general_frame.py on the reference flights of the generated "
        f"library of benchmarks/frame_library.py (seed {LIBRARY_SEED}; scenarios per "
        f"family: {counts}; no built-in scenario)."
    )
    return {
        "format": "fsapio.GeneralFrames/1",
        "name": NAME,
        "description": description,
        "parameters": values,
        "frames": frames,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-family", type=int, default=PER_FAMILY)
    parser.add_argument("--check", action="store_true", help="refit and compare, write nothing")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    text = json.dumps(fit(args.per_family), indent=1) + "\n"
    if args.check:
        same = args.out.read_text() == text
        print("the shipped general frames are reproduced" if same else "they differ")
        sys.exit(0 if same else 1)
    args.out.write_text(text)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
