"""Dense random cases: small groups of drones with random starts and goals close
together, flown by every controller and by ORCA on the same cases.

The cases are the kind a new user tries first and that learned multi-agent policies
are benchmarked on (GA3C-CADRL, Everett et al., IROS 2018, report failed shares of
this kind): ``n`` drones (2–10), starts and goals uniform in a square of ``side`` m
(150), at one altitude, at rest;

* no two goals closer than ``goal_spacing`` m (10) — the goals may be closer than the
  scenario's conflict distance (15 m), which a field must not refuse — nor closer than
  r_i + r_j + ``goal_margin`` (the CLI's ``--filter-margin``, else 1 m): drones of
  radii 2–8 m whose goals lie 10 m apart cannot both park without a collision, and
  such a case measures the case, not the controller (in 19% of the 10-drone cases
  drawn without this rule; every case cbf and ORCA failed in the first 60 was one);
* every start within ``start_spacing`` collision distances (1.5 × 2 r_body = 3 m) to
  ``start_spacing + 1`` of at least one other start: drones begin next to a neighbour,
  drawn as a random chain (each new start placed beside an earlier one, then shifted
  into the square);
* an optional radius per drone (``radii``): drawn in ``[r_min, r_max]`` and given to
  the scenario (``fsapio.Scenario(radii=)``), so the library's ``collisions`` metric
  judges each pair at r_i + r_j and the safety filter keeps r_i + r_j +
  ``filter.margin``. ``metrics.body_radius`` keeps its default (1 m), so the
  controllers' own body-size terms (e.g. the passing field's pair margin, at least
  4 r_body) do not see the sizes: with r_body = the largest radius, as before the radii
  reached the scenario, ``cbf`` was stuck in 10 of the first 10 six-drone cases, with
  1 m in none. ORCA flies the same cases with agent radii r_i + ``filter.margin``/2
  (so it keeps the separation the filter keeps) and is scored by
  :func:`fsapio.evaluate` with the same scenario.

A case **fails** when a collision occurs (``metrics.collisions`` > 0: a pair closer
than r_i + r_j, or a drone closer than r_i to a cylinder) or some drone is more than
``tolerance`` m (2) from its goal at the timeout, ``timeout_factor`` (8) × the longest
straight-line time ``max_i |goal_i − start_i| / cruise_speed`` (+ 10 s for starting
from rest).

Importable (:func:`make_case`, :func:`case_scenario`, :func:`run_case`,
:func:`failed_shares`) and a CLI::

    python benchmarks/dense_cases.py --counts 2 4 6 8 10 --cases 100 \\
        --controllers apf fsa-apf fsa-pio orca --field passing paper

    python benchmarks/dense_cases.py --counts 2 6 10 --cases 100 \\
        --controllers cbf orca --radii 2 8 --filter-margin 1

prints the failed share (with its 95% Wilson interval) per controller and count.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

import fsapio

ALTITUDE = 60.0


@dataclass(frozen=True)
class Case:
    """One dense random case: (n, 3) starts and goals (m), per-drone radii (m)."""

    seed: int
    starts: np.ndarray
    goals: np.ndarray
    radii: np.ndarray


def make_case(
    n: int,
    seed: int,
    *,
    side: float = 150.0,
    goal_spacing: float = 10.0,
    start_spacing: float = 1.5,
    body_radius: float = 1.0,
    radii: tuple[float, float] | None = None,
    goal_margin: float = 1.0,
) -> Case:
    """A random case of ``n`` drones from ``seed`` (see the module docs)."""
    if n < 1:
        raise ValueError(f"n must be >= 1; got {n}")
    rng = np.random.default_rng([seed, n])
    radius = np.full(n, body_radius) if radii is None else rng.uniform(radii[0], radii[1], size=n)
    collision = 2.0 * float(radius.max())
    near = start_spacing * collision
    starts = np.empty((n, 2))
    starts[0] = rng.uniform(0.0, side, 2)
    for i in range(1, n):
        for _ in range(1000):
            anchor = starts[rng.integers(i)]
            angle = rng.uniform(0.0, 2.0 * math.pi)
            distance = rng.uniform(near, near + 1.0)
            candidate = anchor + distance * np.array([math.cos(angle), math.sin(angle)])
            if np.all(np.linalg.norm(starts[:i] - candidate, axis=1) >= near):
                starts[i] = candidate
                break
        else:
            raise RuntimeError(f"no room for start {i} of {n} (seed {seed})")
    # Shift the chain into the square where it fits (it is small beside the square).
    low, high = starts.min(axis=0), starts.max(axis=0)
    room = np.maximum(side - (high - low), 0.0)
    starts += -low + rng.uniform(0.0, 1.0, 2) * room
    goals = np.empty((n, 2))
    for i in range(n):
        for _ in range(10000):
            candidate = rng.uniform(0.0, side, 2)
            spacing = np.maximum(goal_spacing, radius[:i] + radius[i] + goal_margin)
            if i == 0 or np.all(np.linalg.norm(goals[:i] - candidate, axis=1) >= spacing):
                goals[i] = candidate
                break
        else:
            raise RuntimeError(f"no room for goal {i} of {n} (seed {seed})")
    lift = np.full((n, 1), ALTITUDE)
    return Case(seed, np.hstack([starts, lift]), np.hstack([goals, lift]), radius)


def timeout(case: Case, cruise_speed: float = 10.0, factor: float = 8.0) -> float:
    """The case's timeout, s: ``factor`` × the longest straight-line time + 10 s."""
    longest = float(np.linalg.norm(case.goals - case.starts, axis=1).max())
    return factor * longest / cruise_speed + 10.0


def case_scenario(
    case: Case,
    field: str | None = None,
    factor: float = 8.0,
    filter_margin: float | None = None,
) -> fsapio.Scenario:
    """The case as a scenario flown until its timeout, its drones of the case's radii
    (``field``: ``apf.field``; ``filter_margin``: ``filter.margin``, m)."""
    parameters: dict[str, object] = {"sim.duration": timeout(case, factor=factor)}
    if field is not None:
        parameters["apf.field"] = field
    if filter_margin is not None:
        parameters["filter.margin"] = filter_margin
    return fsapio.Scenario(
        case.starts,
        goals=case.goals,
        radii=case.radii,
        parameters=parameters,
        name=f"dense-{len(case.starts)}",
    )


FILTERED = "+filter"
"""A controller name ending so flies with the safety filter (e.g. ``fsa-pio+filter``)."""


def _fly(
    scenario: fsapio.Scenario, controller: str, seed: int, frame: fsapio.SafetyModel | None
) -> tuple[np.ndarray, dict[str, float], fsapio.SafetyModel]:
    """Final positions, metrics and frame of one flight; ORCA with agent radii
    r_i + ``filter.margin``/2, scored by :func:`fsapio.evaluate`; ``NAME+filter`` flies
    controller NAME with ``filter.cbf = true``."""
    if controller.endswith(FILTERED):
        controller = controller.removesuffix(FILTERED)
        scenario = scenario.with_parameters({"filter.cbf": True})
    if controller == "orca":
        from fsapio.orca import simulate_orca

        radii = scenario.radii + 0.5 * scenario.parameters()["filter.margin"]
        times, positions, velocities = simulate_orca(scenario, radii=radii)
        result = fsapio.evaluate(scenario, times, positions, velocities, frame)
        return positions[-1], result.metrics, result.safety_model
    steps = round(scenario.parameters()["sim.duration"] / scenario.parameters()["sim.dt"])
    result = fsapio.simulate(
        scenario,
        controller,
        seed=seed,
        record_every=steps,
        safety_model=frame,
        record=("positions",),
    )
    assert result.positions is not None
    return result.positions[-1], result.metrics, result.safety_model


def run_case(
    case: Case,
    controllers: Sequence[str],
    field: str | None = None,
    tolerance: float = 2.0,
    factor: float = 8.0,
    filter_margin: float | None = None,
) -> dict[str, dict[str, float]]:
    """Flies ``case`` with every controller (``"orca"`` included); per controller:
    ``failed`` (1.0 or 0.0), ``collisions``, ``worst`` (largest final distance to a
    goal, m) and ``arrived`` (share of drones within ``tolerance``). The first flight's
    frame scores the others."""
    scenario = case_scenario(case, field, factor, filter_margin)
    frame = None
    out = {}
    for controller in controllers:
        final, metrics, model = _fly(scenario, controller, case.seed, frame)
        frame = model if frame is None else frame
        distance = np.linalg.norm(final - scenario.goals, axis=1)
        collisions = float(metrics["collisions"])
        out[controller] = {
            "failed": float(collisions > 0 or bool(np.any(distance > tolerance))),
            "collisions": collisions,
            "worst": float(distance.max()),
            "arrived": float(np.mean(distance <= tolerance)),
        }
    return out


def wilson(failures: int, total: int) -> tuple[float, float]:
    """The 95% Wilson interval of a share."""
    if total == 0:
        return (math.nan, math.nan)
    z = 1.959963984540054
    p = failures / total
    centre = (p + z * z / (2 * total)) / (1 + z * z / total)
    half = z * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / (1 + z * z / total)
    return (max(0.0, centre - half), min(1.0, centre + half))


def failed_shares(
    counts: Iterable[int],
    cases: int,
    controllers: Sequence[str],
    field: str | None = None,
    first_seed: int = 0,
    radii: tuple[float, float] | None = None,
    filter_margin: float | None = None,
) -> dict[tuple[int, str], tuple[int, int, int]]:
    """(failures, cases, collided) per (count, controller), every controller on the same
    cases (``collided``: the cases failed by a collision)."""
    order = list(controllers)
    if "apf" in order:  # flown first: its frame is reused by the others
        order.remove("apf")
        order.insert(0, "apf")
    table: dict[tuple[int, str], tuple[int, int, int]] = {}
    for n in counts:
        tally = dict.fromkeys(order, 0)
        collided = dict.fromkeys(order, 0)
        for k in range(cases):
            margin = 1.0 if filter_margin is None else filter_margin
            case = make_case(n, first_seed + k, radii=radii, goal_margin=margin)
            for controller, row in run_case(
                case, order, field, filter_margin=filter_margin
            ).items():
                tally[controller] += int(row["failed"])
                collided[controller] += int(row["collisions"] > 0)
        for controller in order:
            table[(n, controller)] = (tally[controller], cases, collided[controller])
    return table


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--counts", type=int, nargs="+", default=[2, 4, 6, 8, 10])
    parser.add_argument("--cases", type=int, default=100, help="cases per count")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument(
        "--controllers",
        nargs="+",
        default=[*fsapio.CONTROLLER_NAMES, "orca"],
        help="controller names, 'orca', or NAME+filter (NAME with filter.cbf = true)",
    )
    parser.add_argument(
        "--field", nargs="+", default=[None], help="apf.field values (default: the default)"
    )
    parser.add_argument("--radii", type=float, nargs=2, default=None, metavar=("MIN", "MAX"))
    parser.add_argument(
        "--filter-margin", type=float, default=None, help="filter.margin, m (default: its default)"
    )
    args = parser.parse_args(argv)
    for field in args.field:
        controllers = args.controllers
        if field is not None and field != args.field[0]:
            controllers = [c for c in controllers if c != "orca"]  # ORCA has no field
        start = time.perf_counter()
        table = failed_shares(
            args.counts,
            args.cases,
            controllers,
            field,
            args.first_seed,
            tuple(args.radii) if args.radii else None,
            args.filter_margin,
        )
        label = field or "default"
        print(
            f"\napf.field = {label}: failed share (95% Wilson; cases with a collision) over "
            f"{args.cases} cases per count"
        )
        print("| controller | " + " | ".join(f"n = {n}" for n in args.counts) + " |")
        print("|---" * (len(args.counts) + 1) + "|")
        for controller in dict.fromkeys(c for _, c in table):
            cells = []
            for n in args.counts:
                failures, total, collided = table[(n, controller)]
                low, high = wilson(failures, total)
                cells.append(
                    f"{failures}/{total} = {failures / total:.1%} [{low:.1%}, {high:.1%}]"
                    f" ({collided} coll.)"
                )
            print(f"| {controller} | " + " | ".join(cells) + " |")
        print(f"({time.perf_counter() - start:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
