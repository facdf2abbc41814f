"""ORCA (RVO2, through the optional ``pyrvo`` package) as an outside reference.

``fsapio.simulate(scenario, controller="orca")`` flies a planar scenario with ORCA and
scores its trajectory with the same indicators, frozen frame and metrics as every
fsapio controller ([`fsapio.evaluate`][fsapio.evaluate]); the metrics cover every step. Install
with ``pip install fsapio[orca]``.

Choices (documented, settable through ``simulate_orca``):

* planar only: every drone, route and slot at one altitude and no vertical velocity;
  otherwise a ``ValueError`` (ORCA is 2-D);
* preferred velocity toward the drone's current target (its formation slot or carrot):
  ``v_pref = clip(v_target + (x_target − p)/τ, v_max)`` with τ = 2 s;
* agent radius = 0.55 × the conflict distance (8.25 m) for a drone of the default body
  radius ``metrics.body_radius`` (1 m): ORCA keeps pairs at least two radii apart,
  i.e. 10% beyond the separation the conflict metric checks (with exactly half,
  agents held at contact — ORCA's deadlock on the circle — dip below 15 m by rounding
  and count thousands of conflicts); neighbour distance = the perception radius R,
  max neighbours 10, time horizons 5 s;
* mixed body sizes ([`fsapio.Scenario.radii`][fsapio.Scenario.radii]): drone i's ORCA radius is
  ``r_i + (radius − metrics.body_radius)``, its body radius plus the margin the
  default radius keeps over the default body (7.25 m by default), so two drones are
  held at least r_i + r_j + 2 × margin apart; a drone of the default size gets
  ``radius`` itself;
* cylinders become 16-sided polygons circumscribing the circle;
* ORCA has no acceleration limit: a_max is not enforced (its velocities can jump);
* ORCA is deterministic: the seed is not used.
"""

from __future__ import annotations

import math

import numpy as np

from fsapio._fsapio import InvalidArgumentError
from fsapio.scenario import Scenario

PREFERRED_VELOCITY_TIME = 2.0


def _import_pyrvo():
    try:
        import pyrvo
    except ImportError as error:
        raise ModuleNotFoundError(
            "controller 'orca' needs the optional pyrvo package: pip install fsapio[orca]"
        ) from error
    return pyrvo


def require_planar(scenario: Scenario) -> float:
    """The common altitude of a planar scenario; a ``ValueError`` otherwise."""
    z = np.concatenate([scenario.positions[:, 2], scenario.goals[:, 2]])
    for start, goal, _, _, slots in scenario._native.groups:
        z = np.concatenate([z, [start[2], goal[2]], np.asarray(slots)[:, 2] + start[2]])
    if np.ptp(z) > 1e-9 or np.any(np.abs(scenario.velocities[:, 2]) > 1e-12):
        raise InvalidArgumentError(
            f"controller 'orca' is 2-D: scenario {scenario.name!r} is not planar "
            "(drones, routes or slots at different altitudes, or vertical velocities)"
        )
    return float(z[0])


def _orca_radii(bodies: np.ndarray, body_radius: float, radius: float) -> np.ndarray:
    """Every agent's ORCA radius: ``radius`` for a drone of the default body radius,
    ``r_i + (radius − body_radius)`` for the others (see the module docs)."""
    if not (math.isfinite(radius) and radius > 0):
        raise InvalidArgumentError(f"radius must be finite and > 0; got {radius}")
    radii = np.where(bodies == body_radius, radius, bodies + (radius - body_radius))
    if np.any(radii <= 0):
        k = int(np.argmax(radii <= 0))
        raise InvalidArgumentError(
            f"radius {radius} m leaves drone {k} (body radius {bodies[k]} m) an ORCA radius "
            f"of {radii[k]} m; give radius > {body_radius - bodies[k]} m or radii"
        )
    return radii


def simulate_orca(
    scenario: Scenario,
    radius: float | None = None,
    max_neighbors: int = 10,
    time_horizon: float = 5.0,
    time_horizon_obstacles: float = 5.0,
    polygon_sides: int = 16,
    radii: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Flies ``scenario`` with ORCA; returns times (T,), positions and velocities
    (T, N, 3) of every step (T = steps + 1, the initial state included).

    ``radius``, m: the ORCA radius of a drone of the default body radius (default 0.55 ×
    the conflict distance); every other drone gets its body radius r_i
    ([`fsapio.Scenario.radii`][fsapio.Scenario.radii]) plus the same margin, ``r_i + radius −
    metrics.body_radius``. ``radii`` (N,), m: the ORCA radius of every agent, as given
    (overrides both)."""
    pyrvo = _import_pyrvo()
    altitude = require_planar(scenario)
    p = scenario.parameters()
    dt, v_max = p["sim.dt"], p["sim.v_max"]
    steps = round(p["sim.duration"] / dt)
    radius = 0.55 * p["metrics.conflict_distance"] if radius is None else float(radius)
    if radii is None:
        radii = _orca_radii(scenario.radii, p["metrics.body_radius"], radius)
    sim = pyrvo.RVOSimulator(
        dt,
        p["safety.perception_radius"],
        max_neighbors,
        time_horizon,
        time_horizon_obstacles,
        radius,
        v_max,
    )
    radii = np.asarray(radii, dtype=float)
    if radii.shape != (scenario.n_drones,) or not np.all(np.isfinite(radii) & (radii > 0)):
        raise InvalidArgumentError(
            f"radii must be {scenario.n_drones} finite radii > 0; got shape {radii.shape}"
        )
    for position, velocity in zip(scenario.positions, scenario.velocities, strict=True):
        agent = sim.add_agent((float(position[0]), float(position[1])))
        sim.set_agent_velocity(agent, (float(velocity[0]), float(velocity[1])))
        sim.set_agent_radius(agent, float(radii[agent]))
    scale = 1.0 / math.cos(math.pi / polygon_sides)
    for cylinder in scenario.obstacles:
        if cylinder.height < altitude:
            continue
        angles = 2 * math.pi * np.arange(polygon_sides) / polygon_sides
        sim.add_obstacle(
            [
                (
                    cylinder.center_x + scale * cylinder.radius * math.cos(a),
                    cylinder.center_y + scale * cylinder.radius * math.sin(a),
                )
                for a in angles
            ]
        )
    sim.process_obstacles()
    n = scenario.n_drones
    positions = np.empty((steps + 1, n, 3))
    velocities = np.empty((steps + 1, n, 3))
    positions[0], velocities[0] = scenario.positions, scenario.velocities
    for step in range(1, steps + 1):
        targets, target_velocities = scenario._native.targets_at((step - 1) * dt)
        current = positions[step - 1]
        preferred = target_velocities + (targets - current) / PREFERRED_VELOCITY_TIME
        speed = np.linalg.norm(preferred[:, :2], axis=1, keepdims=True)
        preferred[:, :2] *= np.minimum(1.0, v_max / np.maximum(speed, 1e-300))
        for i in range(n):
            sim.set_agent_pref_velocity(i, (float(preferred[i, 0]), float(preferred[i, 1])))
        sim.do_step()
        for i in range(n):
            x, y = sim.get_agent_position(i).to_tuple()
            vx, vy = sim.get_agent_velocity(i).to_tuple()
            positions[step, i] = (x, y, altitude)
            velocities[step, i] = (vx, vy, 0.0)
    times = dt * np.arange(steps + 1)
    return times, positions, velocities
