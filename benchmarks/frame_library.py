"""The library of generated scenarios the general safety frame is fitted on
(docs/method.md §2a "The general frame"; ``benchmarks/fit_general_frame.py`` fits it).

None of these is a built-in scenario: the built-ins (paper, antipodal, crossing,
forest, corridor and the dense variants) are what the frame is *tested* on, at their
evaluation seeds, so the library uses geometries of its own, drawn from NumPy's
generator seeded with ``[LIBRARY_SEED, family, k]``. Five families, each in 3-D
(altitudes drawn per drone) and planar (every drone at one altitude), half each:

* ``traffic`` — N ∈ [4, 24] drones with their own starts and goals uniform in a square
  of side L ∈ [150, 600] m (so the density varies 16-fold), starts at least 20 m apart
  and goals at least 20 m apart, cruise speed ∈ [6, 14] m/s, starting at rest or at
  cruise speed toward their goals;
* ``encounter`` — 2 or 3 formations (V, abreast or in trail, 3–7 members, slots 20–40 m
  apart) on routes that cross one point at random angles (head-on to 30°), each
  reaching it at about the same time, give or take a few seconds;
* ``obstacles`` — a formation or a line of independent drones crossing an obstacle
  world: a random field of cylinders (radius 5–40 m, 40–150 m apart surface to
  surface);
* ``passage`` — the same drones through a gate (two cylinders, gap 60–300 m), a wall of
  cylinders with one opening, or between two rows of cylinders along the route (gap
  80–320 m, 300–900 m long), with oncoming traffic meeting them there;
* ``swarm`` — 6–16 drones converging from a ring of irregular spacing to random points
  of the opposite side (not antipodal: the goals are drawn, not mirrored).

Cylinders are 200 m tall (nothing flies over them), as in the built-ins. The flights
are the reference flights of docs/method.md §2a (plain APF, the paper's field, no
filter), which :func:`fsapio.calibrate_on` flies.
"""

from __future__ import annotations

import math

import numpy as np

import fsapio

LIBRARY_SEED = 20_250
FAMILIES = ("traffic", "encounter", "obstacles", "passage", "swarm")
HEIGHT = 200.0


def _altitudes(rng: np.random.Generator, n: int, planar: bool) -> np.ndarray:
    return np.full(n, 60.0) if planar else rng.uniform(40.0, 80.0, n)


def _spread(rng: np.random.Generator, n: int, side: float, spacing: float) -> np.ndarray:
    """n points uniform in [0, side]² at least ``spacing`` apart (rejection sampling)."""
    points: list[np.ndarray] = []
    for _ in range(200 * n):
        candidate = rng.uniform(0.0, side, 2)
        if all(np.hypot(*(candidate - q)) >= spacing for q in points):
            points.append(candidate)
            if len(points) == n:
                return np.array(points)
    raise RuntimeError(f"no room for {n} points {spacing} m apart in {side} m")


def _duration(starts: np.ndarray, goals: np.ndarray, speed: float) -> float:
    return float(np.linalg.norm(goals - starts, axis=1).max() / speed + 40.0)


def traffic(rng: np.random.Generator, planar: bool) -> fsapio.Scenario:
    n = int(rng.integers(6, 31))
    side = float(rng.uniform(100.0, 400.0))
    side = max(side, 30.0 * math.sqrt(n))
    starts = _spread(rng, n, side, 20.0)
    goals = _spread(rng, n, side, 20.0)
    z0, z1 = _altitudes(rng, n, planar), _altitudes(rng, n, planar)
    starts3 = np.column_stack([starts, z0])
    goals3 = np.column_stack([goals, z1])
    speed = float(rng.uniform(8.0, 15.0))
    route = goals3 - starts3
    length = np.maximum(np.linalg.norm(route, axis=1, keepdims=True), 1e-9)
    moving = rng.random() < 0.7
    velocities = route / length * speed if moving else np.zeros_like(starts3)
    return fsapio.Scenario(
        starts3,
        velocities,
        goals=goals3,
        cruise_speed=speed,
        parameters={"sim.duration": _duration(starts3, goals3, speed)},
        name="library-traffic",
    )


def _slots(rng: np.random.Generator, kind: str, k: int, spacing: float) -> np.ndarray:
    slots = np.zeros((k, 3))
    for m in range(1, k):
        rank = (m + 1) // 2
        side = 1.0 if m % 2 else -1.0
        if kind == "v":
            slots[m] = (-spacing * rank, side * spacing * rank, 0.0)
        elif kind == "abreast":
            slots[m] = (0.0, side * spacing * rank, 0.0)
        else:  # trail
            slots[m] = (-spacing * m, 0.0, 0.0)
    return slots


def encounter(rng: np.random.Generator, planar: bool) -> fsapio.Scenario:
    count = int(rng.integers(2, 5))
    formations = []
    heading0 = rng.uniform(0.0, 2.0 * math.pi)
    speed = float(rng.uniform(8.0, 15.0))
    meet = 60.0 + rng.uniform(0.0, 30.0)  # s until the leaders reach the crossing point
    for g in range(count):
        if g == 0:
            heading = heading0
        else:
            heading = heading0 + math.pi + rng.uniform(-1.0, 1.0) * (math.pi - math.pi / 6)
        kind = str(rng.choice(["v", "abreast", "trail"]))
        k = int(rng.integers(3, 8))
        spacing = float(rng.uniform(15.0, 35.0))
        altitude = 60.0 if planar else float(rng.uniform(50.0, 70.0))
        slots = _slots(rng, kind, k, spacing)
        if not planar:
            slots[:, 2] = rng.uniform(-10.0, 10.0, k)
        direction = np.array([math.cos(heading), math.sin(heading), 0.0])
        offset = rng.uniform(-10.0, 10.0, 2)
        centre = np.array([offset[0], offset[1], altitude])
        lead = meet + rng.uniform(-5.0, 5.0)
        start = centre - direction * speed * lead
        goal = centre + direction * speed * 60.0
        formations.append(fsapio.Formation(slots, start, goal, cruise_speed=speed))
    duration = max(np.linalg.norm(f.goal - f.start) for f in formations) / speed + 40.0
    return fsapio.Scenario(
        formations=formations,
        parameters={"sim.duration": float(duration)},
        name="library-encounter",
    )


def _cylinders(rng: np.random.Generator, kind: str, length: float, width: float):
    cylinders: list[tuple[float, float, float]] = []
    if kind == "field":
        spacing = float(rng.uniform(40.0, 150.0))
        target = int(rng.integers(8, 60))
        for _ in range(100 * target):
            c = (
                rng.uniform(250.0, length - 250.0),
                rng.uniform(-width, width),
                rng.uniform(5.0, 40.0),
            )
            if all(
                math.hypot(c[0] - o[0], c[1] - o[1]) - c[2] - o[2] >= spacing for o in cylinders
            ):
                cylinders.append(c)
                if len(cylinders) == target:
                    break
    elif kind == "gate":
        gap = float(rng.uniform(60.0, 300.0))
        radius = float(rng.uniform(10.0, 40.0))
        x = rng.uniform(0.35, 0.65) * length
        shift = rng.uniform(-30.0, 30.0)
        cylinders = [(x, shift + gap / 2 + radius, radius), (x, shift - gap / 2 - radius, radius)]
    elif kind == "rows":  # two rows of cylinders along the route: a passage
        radius = float(rng.uniform(8.0, 30.0))
        pitch = 2 * radius + rng.uniform(5.0, 60.0)
        gap = float(rng.uniform(80.0, 320.0))
        start = rng.uniform(0.2, 0.4) * length
        end = start + rng.uniform(300.0, 900.0)
        centre = rng.uniform(-20.0, 20.0)
        x = start
        while x < min(end, length - 200.0):
            cylinders += [
                (x, centre + gap / 2 + radius, radius),
                (x, centre - gap / 2 - radius, radius),
            ]
            x += pitch
    else:  # wall with an opening
        radius = float(rng.uniform(8.0, 25.0))
        pitch = 2 * radius + rng.uniform(5.0, 30.0)
        gap = float(rng.uniform(60.0, 200.0))
        x = rng.uniform(0.35, 0.65) * length
        centre = rng.uniform(-40.0, 40.0)
        y = centre + gap / 2 + radius
        while y < width + 100:
            cylinders += [(x, y, radius), (x, 2 * centre - y, radius)]
            y += pitch
    return [fsapio.Cylinder(cx, cy, r, HEIGHT) for cx, cy, r in cylinders]


def _obstacle_world(rng: np.random.Generator, planar: bool, passage: bool) -> fsapio.Scenario:
    length = float(rng.uniform(1000.0, 2000.0))
    speed = float(rng.uniform(8.0, 15.0))
    k = int(rng.integers(3, 12))
    spacing = float(rng.uniform(15.0, 50.0))
    width = spacing * k / 2 + rng.uniform(50.0, 250.0)
    world = str(rng.choice(["gate", "wall", "rows"])) if passage else "field"
    cylinders = _cylinders(rng, world, length, width)
    altitude = 60.0
    formations = []
    if rng.random() < 0.5:
        kind = str(rng.choice(["v", "abreast", "trail"]))
        slots = _slots(rng, kind, k, spacing)
        if not planar:
            slots[:, 2] = rng.uniform(-15.0, 15.0, k)
        formations.append(
            fsapio.Formation(slots, (0.0, 0.0, altitude), (length, 0.0, altitude), speed)
        )
    else:  # independent drones abreast, each its own carrot
        for m in range(k):
            y = spacing * (m - (k - 1) / 2)
            z = altitude if planar else float(rng.uniform(40.0, 100.0))
            formations.append(
                fsapio.Formation([[0.0, 0.0, 0.0]], (0.0, y, z), (length, y, z), speed)
            )
    if passage or rng.random() < 0.3:  # oncoming traffic
        m = int(rng.integers(2, 5))
        y = rng.uniform(-40.0, 40.0)
        # meeting the formation near the obstacles' middle
        start_x = (
            length + rng.uniform(-200.0, 200.0) if passage else length + rng.uniform(0.0, 600.0)
        )
        slots = _slots(rng, "trail", m, float(rng.uniform(20.0, 40.0)))
        formations.append(
            fsapio.Formation(slots, (start_x, y, altitude), (-200.0, y, altitude), speed)
        )
    scenario_formations = formations
    positions = np.concatenate([f.initial_positions() for f in scenario_formations])
    # Drop cylinders that would hold a start (a drone must not begin inside one).
    cylinders = [
        c
        for c in cylinders
        if np.all(
            np.hypot(positions[:, 0] - c.center_x, positions[:, 1] - c.center_y) > c.radius + 30.0
        )
    ]
    duration = max(np.linalg.norm(f.goal - f.start) for f in formations) / speed + 40.0
    return fsapio.Scenario(
        formations=scenario_formations,
        obstacles=cylinders,
        parameters={"sim.duration": float(duration)},
        name="library-passage" if passage else "library-obstacles",
    )


def obstacles(rng: np.random.Generator, planar: bool) -> fsapio.Scenario:
    return _obstacle_world(rng, planar, passage=False)


def passage(rng: np.random.Generator, planar: bool) -> fsapio.Scenario:
    return _obstacle_world(rng, planar, passage=True)


def swarm(rng: np.random.Generator, planar: bool) -> fsapio.Scenario:
    n = int(rng.integers(8, 31))
    radius = float(rng.uniform(max(60.0, 4.0 * n), 250.0))
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, n))
    # at least 20 m apart on the ring
    angles = angles + np.arange(n) * (20.0 / radius)
    starts = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    goals = np.empty_like(starts)
    for i, a in enumerate(angles):
        for _ in range(1000):
            b = a + math.pi + rng.uniform(-0.5, 0.5)
            r = radius * rng.uniform(0.5, 1.0)
            g = np.array([r * math.cos(b), r * math.sin(b)])
            if i == 0 or np.all(np.hypot(*(goals[:i] - g).T) >= 20.0):
                goals[i] = g
                break
        else:
            raise RuntimeError("no room for a goal")
    z0, z1 = _altitudes(rng, n, planar), _altitudes(rng, n, planar)
    starts3, goals3 = np.column_stack([starts, z0]), np.column_stack([goals, z1])
    speed = float(rng.uniform(8.0, 15.0))
    return fsapio.Scenario(
        starts3,
        np.zeros_like(starts3),
        goals=goals3,
        cruise_speed=speed,
        parameters={"sim.duration": _duration(starts3, goals3, speed)},
        name="library-swarm",
    )


BUILDERS = {
    "traffic": traffic,
    "encounter": encounter,
    "obstacles": obstacles,
    "passage": passage,
    "swarm": swarm,
}


def library(per_family: int, offset: int = 0) -> list[fsapio.Scenario]:
    """``per_family`` scenarios of every family (k = offset … offset + per_family − 1;
    even k planar, odd k 3-D)."""
    scenarios = []
    for f, family in enumerate(FAMILIES):
        for k in range(offset, offset + per_family):
            rng = np.random.default_rng([LIBRARY_SEED, f, k])
            scenarios.append(BUILDERS[family](rng, planar=k % 2 == 0))
    return scenarios
