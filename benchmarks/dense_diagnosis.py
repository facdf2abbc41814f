"""The dense-case study of ``benchmarks/FSA_VALUE.md``: why the FSA layer (zones,
adaptive gains, PIO) made flights worse on dense random cases, and whether the fixes
help, measured on seeds not looked at while fixing.

The flights are flown by the Rust example ``crates/fsapio-core/examples/dense_diagnosis.rs``
(its docs define the cases: n drones of radii 2–8 m, starts and goals uniform in a square
of side 45 √n m, pairwise r_i + r_j + 1 m apart, at rest, one altitude; a flight fails on a
collision or a drone > 2 m from its goal at 8× the straight-line time + 10 s), which
writes one JSON line per (case, controller) with the outcome and a per-drone record of
why (high-risk time, goal-ward command with fixed and adaptive gains, how often and how
far PIO turned the APF command, how often and how much the filter changed it, where a
stuck drone sits). This script runs it, flies ORCA on the same cases (``pyrvo``, agent
radius r_i + ``filter.margin``/2, so that it keeps the separation the filter keeps) and
prints the tables::

    python benchmarks/dense_diagnosis.py table   --counts 4 6 10 --seeds 0 100 --margin 13
    python benchmarks/dense_diagnosis.py diagnose --counts 4 6 10 --seeds 0 100 --margin 1
    python benchmarks/dense_diagnosis.py targets --counts 4 6 10 --seeds 1000 1200 --margin 1
    python benchmarks/dense_diagnosis.py paper   --seeds 0 20

Seeds 0–99 are the ones looked at while fixing; 1000–1199 are reported as unseen.
``--cache DIR`` (default ``out/dense_diagnosis``) keeps the JSON lines, keyed by the
arguments, so a second table of the same flights does not fly them again
(``--refresh`` flies them anyway).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import statistics
import subprocess
import sys
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONTROLLERS = ["apf", "fsa-apf", "fsa-pio", "cbf", "fsa-pio+filter"]
TOLERANCE = 2.0


def _cache_path(cache: Path, kind: str, *parts: object) -> Path:
    key = hashlib.sha256(json.dumps([kind, *map(str, parts)]).encode()).hexdigest()[:16]
    return cache / f"{kind}-{key}.jsonl"


BINARY: Path | None = None
"""A built ``dense_diagnosis`` example to run instead of ``cargo run`` (``--binary``)."""


def _example(args: Sequence[str]) -> list[dict]:
    command = (
        [
            "cargo",
            "run",
            "--release",
            "--quiet",
            "-p",
            "fsapio-core",
            "--example",
            "dense_diagnosis",
            "--",
            *args,
        ]
        if BINARY is None
        else [str(BINARY), *args]
    )
    out = subprocess.run(command, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def flights(
    counts: Sequence[int],
    seeds: tuple[int, int],
    controllers: Sequence[str],
    margin: float | None,
    extra: Sequence[str],
    cache: Path,
    refresh: bool = False,
) -> list[dict]:
    """The example's JSON lines for these cases and controllers (cached)."""
    args = [
        "fly",
        ",".join(map(str, counts)),
        f"{seeds[0]}..{seeds[1]}",
        ",".join(controllers),
        "default" if margin is None else str(margin),
        *extra,
    ]
    path = _cache_path(cache, "fly", *args)
    if path.exists() and not refresh:
        return [json.loads(line) for line in path.read_text().splitlines()]
    rows = _example(args)
    cache.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    return rows


def orca_flights(
    counts: Sequence[int],
    seeds: tuple[int, int],
    margin: float,
    cache: Path,
    refresh: bool = False,
) -> list[dict]:
    """ORCA on the same cases: failed, collided, stuck, arrival time, path length."""
    import fsapio
    from fsapio.orca import simulate_orca

    path = _cache_path(cache, "orca", counts, seeds, margin)
    if path.exists() and not refresh:
        return [json.loads(line) for line in path.read_text().splitlines()]
    cases = _example(["cases", ",".join(map(str, counts)), f"{seeds[0]}..{seeds[1]}"])
    rows = []
    for case in cases:
        radii = np.asarray(case["radii"])
        goals = np.asarray(case["goals"])
        scenario = fsapio.Scenario(
            np.asarray(case["starts"]),
            goals=goals,
            radii=radii,
            parameters={"sim.duration": case["duration"], "metrics.arrival_tolerance": TOLERANCE},
            name=f"dense-{case['n']}",
        )
        times, positions, _ = simulate_orca(scenario, radii=radii + 0.5 * margin)
        rows.append(
            {"n": case["n"], "seed": case["seed"], "controller": "orca", "margin": margin}
            | trajectory_outcome(times, positions, goals, radii, case["straight_time"])
        )
    cache.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    return rows


def trajectory_outcome(
    times: np.ndarray, positions: np.ndarray, goals: np.ndarray, radii: np.ndarray, straight: float
) -> dict:
    """The example's outcome fields for a recorded trajectory (every step)."""
    n = len(radii)
    i, j = np.triu_indices(n, 1)
    gaps = np.linalg.norm(positions[:, i] - positions[:, j], axis=2) - (radii[i] + radii[j])
    distance = np.linalg.norm(positions - goals, axis=2)
    inside = np.all(distance <= TOLERANCE, axis=1)
    arrival = float(times[np.argmax(inside)]) if inside.any() else float(times[-1])
    stuck = int(np.sum(distance[-1] > TOLERANCE))
    collided = bool(np.any(gaps < 0.0))
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=2).sum(axis=0)
    return {
        "collided": collided,
        "stuck": stuck,
        "failed": collided or stuck > 0,
        "min_gap": float(gaps.min()),
        "straight_time": straight,
        "arrival_time": arrival,
        "path_length": float(steps.mean()),
    }


def wilson(k: int, n: int) -> tuple[float, float]:
    """95% Wilson interval of k/n."""
    if n == 0:
        return (math.nan, math.nan)
    z = 1.959963984540054
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def _label(row: dict) -> str:
    c = row["controller"]
    filtered = c.endswith("+filter") or c in ("cbf", "orca")
    return f"{c} (margin {row['margin']:g} m)" if filtered else c


def failure_table(rows: list[dict]) -> str:
    """Failed share per controller and count: failed/cases (Wilson), collided, stuck."""
    counts = sorted({r["n"] for r in rows})
    tally: dict[tuple[str, int], list[int]] = defaultdict(lambda: [0, 0, 0, 0])
    order: dict[str, None] = {}
    for r in rows:
        key = (_label(r), r["n"])
        order.setdefault(key[0])
        t = tally[key]
        t[0] += 1
        t[1] += int(r["failed"])
        t[2] += int(r["collided"])
        t[3] += int(r["stuck"] > 0 and not r["collided"])
    lines = [
        "| controller | "
        + " | ".join(f"{n} drones: failed (collided, stuck)" for n in counts)
        + " |"
    ]
    lines.append("|---" * (len(counts) + 1) + "|")
    for label in order:
        cells = []
        for n in counts:
            total, failed, collided, stuck = tally[(label, n)]
            lo, hi = wilson(failed, total)
            cells.append(f"{failed}/{total} [{lo:.0%}, {hi:.0%}] ({collided}, {stuck})")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def diagnosis_table(rows: list[dict]) -> str:
    """Per controller, over the drones of the failed flights against those of the
    flights that succeeded: share of steps high-risk, goal-ward command with own gains
    over fixed gains, share of steps PIO replaced the command and the mean turn, share
    of steps the filter acted and its mean change."""
    out = [
        "| controller | flights | high-risk share | goal-ward own/fixed, m/s² | PIO replaced"
        " | PIO turn, ° | filter acts | filter change, m/s² |",
        "|---|---|--:|--:|--:|--:|--:|--:|",
    ]
    groups: dict[tuple[str, bool], list[dict]] = defaultdict(list)
    for r in rows:
        if r["controller"] == "orca":
            continue
        groups[(_label(r), r["failed"])].extend(r["drones"])
    for (label, failed), drones in sorted(groups.items(), key=lambda kv: (kv[0][0], not kv[0][1])):

        def mean(key: str, drones: list[dict] = drones) -> float:
            return statistics.fmean(d[key] for d in drones)

        replaced = [d for d in drones if d["replaced"] > 0]
        turn = statistics.fmean(d["replaced_angle_deg"] for d in replaced) if replaced else 0.0
        acting = [d for d in drones if d["filter_active"] > 0]
        change = statistics.fmean(d["filter_change"] for d in acting) if acting else 0.0
        out.append(
            f"| {label} | {'failed' if failed else 'succeeded'} | {mean('high_risk'):.2f} | "
            f"{mean('toward_own'):.2f}/{mean('toward_fixed'):.2f} | {mean('replaced'):.3f} | "
            f"{turn:.0f} | {mean('filter_active'):.4f} | {change:.2f} |"
        )
    return "\n".join(out)


def stuck_table(rows: list[dict]) -> str:
    """Where the stuck drones of the failed flights sit: nearest neighbour's gap, the
    goal gap (|g_i − g_j| − r_i − r_j), whether the goals are closer than the filter's
    D_s, whether the filter acted over the last 5 s, and the drone's speed."""
    out = [
        "| controller | stuck drones | goals closer than D_s"
        " | filter active at the end (> 50% of the last 5 s) | speed < 0.2 m/s"
        " | median gap to nearest, m | median goal gap, m |",
        "|---|--:|--:|--:|--:|--:|--:|",
    ]
    groups: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        if r["controller"] != "orca":
            groups[_label(r)].extend(r["stuck_drones"])
    for label, stuck in groups.items():
        if not stuck:
            out.append(f"| {label} | 0 | | | | | |")
            continue
        closer = sum(s["goal_distance"] < s["d_s"] for s in stuck)
        active = sum(s["late_filter_share"] > 0.5 for s in stuck)
        slow = sum(s["speed"] < 0.2 for s in stuck)
        gap = statistics.median(s["distance"] - s["radii_sum"] for s in stuck)
        goal_gap = statistics.median(s["goal_distance"] - s["radii_sum"] for s in stuck)
        cells = [len(stuck), closer, active, slow, f"{gap:.1f}", f"{goal_gap:.1f}"]
        out.append(f"| {label} | " + " | ".join(map(str, cells)) + " |")
    return "\n".join(out)


def collision_table(rows: list[dict]) -> str:
    """The first collision of each collided flight: the pair's goal gap, its zones, and
    whether PIO had replaced either command at that step."""
    out = [
        "| controller | collided flights | goal gap < 5 m | both high-risk | a PIO command |",
        "|---|--:|--:|--:|--:|",
    ]
    groups: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        if r.get("first_collision"):
            groups[_label(r)].append(r["first_collision"])
    for label, hits in groups.items():
        near = sum(h["goal_distance"] - h["radii_sum"] < 5.0 for h in hits)
        high = sum(h["zones"] == [2, 2] for h in hits)
        pio = sum(any(h["replaced"]) for h in hits)
        out.append(f"| {label} | {len(hits)} | {near} | {high} | {pio} |")
    return "\n".join(out)


def paired(rows: list[dict], a: str, b: str, key) -> tuple[int, float, float, float]:
    """(pairs, mean of a, mean of b, two-sided Wilcoxon p) of ``key(row)`` over the cases
    both flew, paired by (n, seed); nan p when every difference is 0."""
    from scipy.stats import wilcoxon

    by = defaultdict(dict)
    for r in rows:
        by[(r["n"], r["seed"])][r["controller"]] = r
    xs, ys = [], []
    for flown in by.values():
        if a in flown and b in flown:
            x, y = key(flown[a]), key(flown[b])
            if x is not None and y is not None and math.isfinite(x) and math.isfinite(y):
                xs.append(x)
                ys.append(y)
    if not xs:
        return (0, math.nan, math.nan, math.nan)
    diff = np.asarray(xs) - np.asarray(ys)
    p = math.nan if np.all(diff == 0) else float(wilcoxon(xs, ys).pvalue)
    return (len(xs), statistics.fmean(xs), statistics.fmean(ys), p)


def _extra_time(r: dict) -> float | None:
    """Arrival time minus straight-line time, s, of a flight every drone finished."""
    return r["arrival_time"] - r["straight_time"] if not r["failed"] else None


def targets_table(rows: list[dict], ours: str = "fsa-pio+filter", base: str = "cbf") -> str:
    """The paired comparisons of the targets, per count."""
    out = [
        "| drones | measure | pairs | " + f"{ours} | {base} | Wilcoxon p |",
        "|---|---|--:|--:|--:|--:|",
    ]
    measures = {
        "filter acts (share of drone-steps)": lambda r: r.get("filter_active"),
        "formation error, m": lambda r: r.get("formation_error"),
        "extra time to goal, s (cases both finish)": _extra_time,
        "path length, m": lambda r: r.get("path_length"),
    }
    for n in sorted({r["n"] for r in rows}):
        sub = [r for r in rows if r["n"] == n]
        for name, key in measures.items():
            k, x, y, p = paired(sub, ours, base, key)
            out.append(f"| {n} | {name} | {k} | {x:.4g} | {y:.4g} | {p:.3g} |")
    return "\n".join(out)


def extra_time_table(rows: list[dict]) -> str:
    """Mean extra time to goal (arrival − straight-line time, s) per controller and
    count over the cases every listed controller finished, and its ratio to ORCA's."""
    by = defaultdict(dict)
    for r in rows:
        by[(r["n"], r["seed"])][r["controller"]] = r
    names = sorted({r["controller"] for r in rows})
    out = [
        "| drones | cases all finished | " + " | ".join(names) + " |",
        "|---" * (len(names) + 2) + "|",
    ]
    for n in sorted({r["n"] for r in rows}):
        done = [
            f
            for (m, _), f in by.items()
            if m == n and all(c in f and not f[c]["failed"] for c in names)
        ]
        cells = []
        for c in names:
            mean = (
                statistics.fmean(f[c]["arrival_time"] - f[c]["straight_time"] for f in done)
                if done
                else math.nan
            )
            orca = (
                statistics.fmean(
                    f["orca"]["arrival_time"] - f["orca"]["straight_time"] for f in done
                )
                if done and "orca" in names
                else math.nan
            )
            cells.append(
                f"{mean:.1f} s ({mean / orca:.1f}× ORCA)" if c != "orca" else f"{mean:.1f} s"
            )
        out.append(f"| {n} | {len(done)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def paper_rows(seeds: tuple[int, int], controllers: Sequence[str]) -> list[dict]:
    """The paper scenario (``fsapio.Scenario.paper(seed=s)``) per seed and controller."""
    import fsapio

    rows = []
    for seed in range(*seeds):
        scenario = fsapio.Scenario.paper(seed=seed)
        for spec in controllers:
            name, _, flag = spec.partition("+")
            s = scenario.with_parameters({"filter.cbf": True}) if flag == "filter" else scenario
            steps = round(s.parameters()["sim.duration"] / s.parameters()["sim.dt"])
            result = fsapio.simulate(s, name, seed=seed, record_every=steps, record=("positions",))
            m = result.metrics
            rows.append(
                {
                    "n": scenario.n_drones,
                    "seed": seed,
                    "controller": spec,
                    "margin": s.parameters()["filter.margin"],
                    "failed": m["collisions"] > 0 or m["arrived_fraction"] < 1.0,
                    "collided": m["collisions"] > 0,
                    "filter_active": m.get("filter_active", 0.0),
                    "formation_error": m["formation_error"],
                    "arrival_time": m["arrival_time"],
                    "straight_time": 0.0,
                    "path_length": m["path_length"],
                    "conflicts": m["conflicts"],
                }
            )
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("command", choices=["table", "diagnose", "targets", "paper"])
    parser.add_argument("--counts", type=int, nargs="+", default=[4, 6, 10])
    parser.add_argument("--seeds", type=int, nargs=2, default=[0, 100], metavar=("FIRST", "END"))
    parser.add_argument(
        "--margin", type=float, default=None, help="filter.margin, m (default: its default)"
    )
    parser.add_argument("--controllers", nargs="+", default=CONTROLLERS)
    parser.add_argument(
        "--set", nargs="*", default=[], metavar="KEY=VALUE", help="extra parameters for the example"
    )
    parser.add_argument("--cache", type=Path, default=ROOT / "out" / "dense_diagnosis")
    parser.add_argument("--refresh", action="store_true")
    parser.add_argument("--binary", type=Path, default=None, help="a built dense_diagnosis example")
    args = parser.parse_args(argv)
    global BINARY
    BINARY = args.binary
    seeds = (args.seeds[0], args.seeds[1])
    if args.command == "paper":
        rows = paper_rows(seeds, ["cbf", "fsa-pio+filter", "apf", "fsa-pio"])
        print(targets_table(rows))
        for a, b in [("fsa-pio", "apf")]:
            for name, key in [
                ("formation error, m", lambda r: r["formation_error"]),
                ("conflicts", lambda r: r["conflicts"]),
            ]:
                k, x, y, p = paired(rows, a, b, key)
                print(f"{a} vs {b}, {name}: {x:.4g} vs {y:.4g} over {k} seeds, Wilcoxon p {p:.3g}")
        return 0
    rows = flights(
        args.counts, seeds, args.controllers, args.margin, args.set, args.cache, args.refresh
    )
    if args.command == "table":
        print(failure_table(rows))
    elif args.command == "diagnose":
        print(
            failure_table(rows),
            diagnosis_table(rows),
            stuck_table(rows),
            collision_table(rows),
            sep="\n\n",
        )
    else:
        margin = rows[0]["margin"] if args.margin is None else args.margin
        orca = orca_flights(args.counts, seeds, margin, args.cache, args.refresh)
        print(
            failure_table(rows + orca),
            targets_table(rows),
            extra_time_table(rows + orca),
            sep="\n\n",
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
