"""The world as drones meet it (docs/method.md §7) on cases nobody tuned for: the
measurements of ``benchmarks/WORLD_RESULTS.md``.

Dense random cases (:mod:`dense_cases`: starts chained next to each other, goals apart by
at least r_i + r_j + 1 m, at rest, one altitude, body radii 2-8 m) in a square of 40 m
(4 drones), 50 m (6) or 60 m (10), flown to 8x the straight-line time; ``filter.margin``
= 1 m. A case **fails** with a collision (3-D, r_i + r_j) or a drone more than 2 m from
its goal at the end. ORCA (pyrvo) flies the same cases with agent radius r_i + 1 m.

    python benchmarks/world_cases.py planar --counts 4 6 10 --cases 200
    python benchmarks/world_cases.py imperfect --counts 4 6 10 --cases 100
    python benchmarks/world_cases.py noncooperative --counts 4 6 10 --cases 100
    python benchmarks/world_cases.py builtin --seeds 20
    python benchmarks/world_cases.py head-on --seeds 20

* ``planar``: ``sim.planar``; cbf, fsa-pio + filter and ORCA; per controller the failed
  cases (Wilson 95%), the cases with a horizontal collision and the largest altitude
  excursion;
* ``imperfect``: σ_p = 0.5 m, σ_v = 0.2 m/s, 0.2 s delay, 10% loss, 0.1 s actuator lag, a
  3 m/s wind along x with 0.5 m/s gusts (:data:`IMPERFECT`), in 3-D and planar: true
  collisions, the least true gap d − (r_i + r_j), and the arrived fraction (within the
  2 m of the failure rule, and within ``metrics.arrival_tolerance``) beside the same
  cases with perfect information;
* ``noncooperative``: 20% of the drones (at least one, drawn from the case's seed) do not
  cooperate; every collision is listed with the pair and whether a cooperative drone was
  in it;
* ``builtin``: the built-in scenarios (paper, antipodal, crossing, forest, corridor) over
  20 seeds each, perfect and imperfect, cbf and fsa-pio + filter (one frame per scenario,
  calibrated on its nominal geometry);
* ``head-on``: the paper scenario with one more drone, non-cooperative, flying the
  formation's route backwards at 10 m/s (from x = 1 800 m, lateral offset drawn in
  ±10 m), over seeds; pair collisions (from the recorded positions) apart from the
  intruder's own obstacle hits (it avoids nothing, obstacles included).

The frame of every dense case of one count is calibrated once, on the first case (the
zones only steer fsa-pio). Runs go to ``--workers`` processes (default 2).
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import dense_cases

import fsapio
from fsapio.runs import calibrated_frame

SIDES = {4: 40.0, 6: 50.0, 10: 60.0}
MARGIN = 1.0
TOLERANCE = 2.0
IMPERFECT = {
    "sense.position_noise": 0.5,
    "sense.velocity_noise": 0.2,
    "comms.delay": 0.2,
    "comms.loss": 0.1,
    "sim.actuator_lag": 0.1,
    "wind.x": 3.0,
    "wind.gust": 0.5,
}
CONTROLLERS = ("cbf", "fsa-pio+filter", "orca")


def case(n: int, seed: int) -> dense_cases.Case:
    side = SIDES.get(n, 60.0)
    return dense_cases.make_case(n, seed, side=side, radii=(2.0, 8.0), goal_margin=MARGIN)


def scenario_of(
    c: dense_cases.Case, parameters: dict[str, object], cooperative=None
) -> fsapio.Scenario:
    base = dense_cases.case_scenario(c, filter_margin=MARGIN)
    return fsapio.Scenario(
        base.positions,
        goals=base.goals,
        radii=base.radii,
        cooperative=cooperative,
        parameters={**base.parameters(), **parameters},
        name=base.name,
    )


def non_cooperative(n: int, seed: int) -> list[bool]:
    """20% of ``n`` drones (at least one) drawn from the seed: False for those."""
    rng = np.random.default_rng([seed, n, 29])
    k = max(1, round(0.2 * n))
    chosen = set(rng.choice(n, size=k, replace=False).tolist())
    return [i not in chosen for i in range(n)]


def fly(scenario: fsapio.Scenario, controller: str, seed: int, frame) -> dict[str, float]:
    """Metrics of one flight plus ``worst`` (largest final distance to a goal, m) and
    ``gap`` (least true d − (r_i + r_j) over the run, m, from the recorded positions)."""
    if controller.endswith("+filter"):
        controller = controller.removesuffix("+filter")
        scenario = scenario.with_parameters({"filter.cbf": True})
    if controller == "orca":
        from fsapio.orca import simulate_orca

        times, positions, velocities = simulate_orca(scenario, radii=scenario.radii + MARGIN)
        metrics = dict(fsapio.evaluate(scenario, times, positions, velocities, frame).metrics)
    else:
        result = fsapio.simulate(
            scenario,
            controller,
            seed=seed,
            safety_model=frame,
            record_every=1,
            record=("positions",),
        )
        positions, metrics = result.positions, dict(result.metrics)
    assert positions is not None
    radii = scenario.radii
    i, j = np.triu_indices(len(radii), 1)
    distances = np.linalg.norm(positions[:, i] - positions[:, j], axis=2)
    gaps = distances - (radii[i] + radii[j])
    final = np.linalg.norm(positions[-1] - scenario.goals, axis=1)
    metrics["worst"] = float(final.max())
    metrics["gap"] = float(gaps.min())
    metrics["arrived_2m"] = float(np.mean(final <= TOLERANCE))
    worst_pair = np.unravel_index(np.argmin(gaps), gaps.shape)
    metrics["pair"] = (int(i[worst_pair[1]]), int(j[worst_pair[1]]))
    metrics["pair_collision"] = float(metrics["gap"] < 0.0)
    metrics["failed"] = float(metrics["collisions"] > 0 or final.max() > TOLERANCE)
    return metrics


def _job(args: tuple) -> tuple:
    key, scenario_dict, controller, seed, frame_json = args
    scenario = fsapio.Scenario.from_dict(scenario_dict)
    frame = fsapio.SafetyModel.from_json(frame_json)
    return key, fly(scenario, controller, seed, frame)


def run_jobs(jobs: list[tuple], workers: int) -> dict:
    out = {}
    if workers <= 1:
        for job in jobs:
            key, metrics = _job(job)
            out[key] = metrics
        return out
    # Spawned, not forked: the parent's native thread pool (the frames' calibration) does
    # not survive a fork, and forked workers wait on it forever.
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=context) as pool:
        for key, metrics in pool.map(_job, jobs, chunksize=1):
            out[key] = metrics
    return out


def frame_for(scenario: fsapio.Scenario) -> str:
    """The scenario's calibrated frame (docs/method.md §2a), as JSON."""
    return calibrated_frame(scenario).to_json()


def header(*columns: str) -> None:
    """Prints a Markdown table's header row and separator."""
    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns))


def wilson(k: int, n: int) -> str:
    low, high = dense_cases.wilson(k, n)
    return f"{k}/{n} = {k / n:.1%} [{low:.1%}, {high:.1%}]"


def dense_jobs(counts, cases, configs, controllers, first_seed) -> tuple[list, dict]:
    """Jobs for every (config, count, case, controller); configs map a label to
    (parameters, cooperative rule)."""
    jobs, frames = [], {}
    for n in counts:
        frames[n] = frame_for(scenario_of(case(n, first_seed), {}))
        for k in range(cases):
            seed = first_seed + k
            c = case(n, seed)
            for label, (parameters, cooperation) in configs.items():
                flags = non_cooperative(n, seed) if cooperation else None
                s = scenario_of(c, parameters, flags)
                for controller in controllers:
                    jobs.append(
                        ((label, n, seed, controller), s.to_dict(), controller, seed, frames[n])
                    )
    return jobs, frames


def planar(args) -> None:
    configs = {"planar": ({"sim.planar": True}, False)}
    jobs, _ = dense_jobs(args.counts, args.cases, configs, CONTROLLERS, args.first_seed)
    results = run_jobs(jobs, args.workers)
    print(f"\nPlanar flight, filter.margin = {MARGIN} m, ORCA radius r_i + {MARGIN} m")
    header(
        "controller",
        "n",
        "failed (95% Wilson)",
        "collided",
        "horizontal collision",
        "stuck (> 2 m)",
        "largest altitude excursion, m",
    )
    for controller in CONTROLLERS:
        for n in args.counts:
            rows = [
                results[("planar", n, args.first_seed + k, controller)] for k in range(args.cases)
            ]
            failed = sum(int(r["failed"]) for r in rows)
            collided = sum(int(r["collisions"] > 0) for r in rows)
            horizontal = sum(int(r["horizontal_collisions"] > 0) for r in rows)
            stuck = sum(int(r["worst"] > TOLERANCE) for r in rows)
            spread = max(r["altitude_excursion"] for r in rows)
            print(
                f"| {controller} | {n} | {wilson(failed, len(rows))} | {collided} | {horizontal} | "
                f"{stuck} | {spread:g} |"
            )


def imperfect(args) -> None:
    configs = {
        "perfect 3-D": ({}, False),
        "imperfect 3-D": (IMPERFECT, False),
        "perfect planar": ({"sim.planar": True}, False),
        "imperfect planar": ({**IMPERFECT, "sim.planar": True}, False),
    }
    controllers = ("cbf", "fsa-pio+filter")
    jobs, _ = dense_jobs(args.counts, args.cases, configs, controllers, args.first_seed)
    results = run_jobs(jobs, args.workers)
    print(f"\nImperfect information ({IMPERFECT}) beside perfect, dense cases, margin {MARGIN} m")
    header(
        "world",
        "controller",
        "n",
        "cases with a true collision",
        "least true gap d − (r_i + r_j), m",
        "arrived within 2 m",
        "arrived within 10 m",
        "mean perceived zone mismatch",
    )
    for label in configs:
        for controller in controllers:
            for n in args.counts:
                rows = [
                    results[(label, n, args.first_seed + k, controller)] for k in range(args.cases)
                ]
                collided = sum(int(r["collisions"] > 0) for r in rows)
                gap = min(r["gap"] for r in rows)
                arrived = np.mean([r["arrived_2m"] for r in rows])
                arrived10 = np.mean([r["arrived_fraction"] for r in rows])
                mismatch = np.mean([r.get("perceived_zone_mismatch", 0.0) for r in rows])
                print(
                    f"| {label} | {controller} | {n} | {collided}/{len(rows)} | {gap:.2f} | "
                    f"{arrived:.3f} | {arrived10:.3f} | {mismatch:.4f} |"
                )


def noncooperative(args) -> None:
    configs = {
        "non-cooperative 3-D": ({}, True),
        "non-cooperative planar": ({"sim.planar": True}, True),
    }
    controllers = ("cbf", "fsa-pio+filter")
    jobs, _ = dense_jobs(args.counts, args.cases, configs, controllers, args.first_seed)
    results = run_jobs(jobs, args.workers)
    print("\n20% of the drones non-cooperative (at least one), dense cases, margin 1 m")
    header(
        "world",
        "controller",
        "n",
        "cases with a collision",
        "of which a cooperative drone in the pair",
        "least gap, m",
        "arrived within 2 m",
    )
    listed = []
    for label in configs:
        for controller in controllers:
            for n in args.counts:
                rows = []
                for k in range(args.cases):
                    seed = args.first_seed + k
                    r = results[(label, n, seed, controller)]
                    rows.append(r)
                    if r["collisions"] > 0:
                        flags = non_cooperative(n, seed)
                        a, b = r["pair"]
                        listed.append(
                            (label, controller, n, seed, a, b, flags[a], flags[b], r["gap"])
                        )
                collided = sum(int(r["collisions"] > 0) for r in rows)
                involved = sum(
                    1
                    for (lb, ct, nn, _, a, b, ca, cb, _) in listed
                    if (lb, ct, nn) == (label, controller, n) and (ca or cb)
                )
                gap = min(r["gap"] for r in rows)
                arrived = np.mean([r["arrived_2m"] for r in rows])
                print(
                    f"| {label} | {controller} | {n} | {collided}/{len(rows)} | {involved} | "
                    f"{gap:.2f} | {arrived:.3f} |"
                )
    print(
        "\nEvery collision: world, controller, n, seed, the closest pair (cooperates?), least gap"
    )
    for label, controller, n, seed, a, b, ca, cb, gap in listed:
        print(
            f"- {label}, {controller}, n = {n}, seed {seed}: "
            f"drones {a} ({ca}) and {b} ({cb}), gap {gap:.2f} m"
        )


BUILTIN = ("paper", "antipodal", "crossing", "forest", "corridor")


def builtin(args) -> None:
    controllers = ("cbf", "fsa-pio+filter")
    jobs = []
    for name in BUILTIN:
        flat = {"perturbation": 0.0} if name in ("paper", "crossing", "corridor") else {}
        frame = calibrated_frame(fsapio.Scenario.named(name, seed=0, **flat)).to_json()
        for seed in range(1, args.seeds + 1):
            s = fsapio.Scenario.named(name, seed=seed)
            for label, parameters in (("perfect", {}), ("imperfect", IMPERFECT)):
                world = s.with_parameters(parameters) if parameters else s
                for controller in controllers:
                    jobs.append(
                        ((label, name, seed, controller), world.to_dict(), controller, seed, frame)
                    )
    results = run_jobs(jobs, args.workers)
    print(f"\nBuilt-in scenarios, seeds 1-{args.seeds}, imperfect = {IMPERFECT}")
    header(
        "scenario",
        "controller",
        "world",
        "runs with a true collision",
        "least true gap, m",
        "conflicts per run",
        "arrived fraction (10 m)",
    )
    for name in BUILTIN:
        for controller in controllers:
            for label in ("perfect", "imperfect"):
                rows = [
                    results[(label, name, seed, controller)] for seed in range(1, args.seeds + 1)
                ]
                collided = sum(int(r["collisions"] > 0) for r in rows)
                print(
                    f"| {name} | {controller} | {label} | {collided}/{len(rows)} | "
                    f"{min(r['gap'] for r in rows):.2f} | "
                    f"{np.mean([r['conflicts'] for r in rows]):.2f} | "
                    f"{np.mean([r['arrived_fraction'] for r in rows]):.3f} |"
                )


def head_on(args) -> None:
    controllers = ("cbf", "fsa-pio+filter")
    jobs = []
    frame = frame_for(fsapio.Scenario.paper(seed=0, perturbation=0.0))  # 8 drones' frame, 8 columns
    for seed in range(1, args.seeds + 1):
        paper = fsapio.Scenario.paper(seed=seed)
        d = paper.to_dict()
        offset = float(np.random.default_rng([seed, 33]).uniform(-10.0, 10.0))
        start, goal = [1800.0, offset, 60.0], [0.0, offset, 60.0]
        n = paper.n_drones
        d["positions"] = [*d["positions"], start]
        d["velocities"] = [*d["velocities"], [-10.0, 0.0, 0.0]]
        d["groups"] = [
            *d["groups"],
            {
                "start": start,
                "goal": goal,
                "cruise_speed": 10.0,
                "members": [n],
                "slots": [[0.0, 0.0, 0.0]],
            },
        ]
        d["cooperative"] = [True] * n + [False]
        s = fsapio.Scenario.from_dict(d)
        for label, parameters in (("perfect", {}), ("imperfect", IMPERFECT)):
            world = s.with_parameters(parameters) if parameters else s
            for controller in controllers:
                jobs.append(((label, seed, controller), world.to_dict(), controller, seed, frame))
    results = run_jobs(jobs, args.workers)
    print("\nA non-cooperative drone flying the paper formation's route head-on (offset in ±10 m)")
    header(
        "controller",
        "world",
        "runs with a pair collision (seeds)",
        "runs with any collision (the intruder's obstacle hits included)",
        "least pair gap, m",
        "arrived fraction (10 m)",
    )
    for controller in controllers:
        for label in ("perfect", "imperfect"):
            rows = [results[(label, seed, controller)] for seed in range(1, args.seeds + 1)]
            collided = [
                seed
                for seed, r in zip(range(1, args.seeds + 1), rows, strict=True)
                if r["pair_collision"]
            ]
            print(
                f"| {controller} | {label} | {len(collided)}/{len(rows)} "
                f"{collided if collided else ''} | "
                f"{sum(int(r['collisions'] > 0) for r in rows)} | "
                f"{min(r['gap'] for r in rows):.2f} | "
                f"{np.mean([r['arrived_fraction'] for r in rows]):.3f} |"
            )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "what", choices=["planar", "imperfect", "noncooperative", "builtin", "head-on"]
    )
    parser.add_argument("--counts", type=int, nargs="+", default=[4, 6, 10])
    parser.add_argument("--cases", type=int, default=200)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    start = time.perf_counter()
    {
        "planar": planar,
        "imperfect": imperfect,
        "noncooperative": noncooperative,
        "builtin": builtin,
        "head-on": head_on,
    }[args.what](args)
    print(f"({time.perf_counter() - start:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
