"""A vectorised NumPy implementation of one fsapio ``fsa-apf`` run.

Written from docs/method.md §1-§3 and from reading the Rust core (``crates/fsapio-core/src``);
it never calls fsapio's simulator. It takes from fsapio only the scenario's data
(:meth:`fsapio.Scenario.to_dict`: starts, groups, cylinders, parameters) and the frozen
safety frame (a :class:`fsapio.SafetyModel`, e.g. ``fsapio.simulate(...).safety_model``):
the frame is *given*, not re-fitted, so that what is compared is the pipeline, not the
calibration run (docs/method.md §2; ``simulation/frame/calibrate.rs`` fits it on plain-APF flights).

It lives in ``tests/`` because ``tests/test_numpy_pipeline.py`` uses it as the reference
of fsapio's simulator, beside ``reference.py`` whose indicators and frozen-frame score it
reuses; ``benchmarks/bench_pipeline.py`` imports it from here, as ``bench_safety.py``
imports ``reference.py``.

One step, as ``Simulation::step`` + ``assess`` in ``simulator.rs`` (Δt, step index k,
time t_k = k Δt):

1. assess the state: the eight drone–drone indicators
   (:func:`reference.vectorised_indicators`, docs/method.md §1, with ``safety.*`` parameters),
   plus — when the scenario has cylinders — the two obstacle columns of ``obstacles.rs``
   (``obstacle_potential_energy = Σ_{c ≤ R} max(0, 1/ĉ − 1/R)^τ``,
   ``obstacle_repulsive_force = |Σ_{c < d0} k_r (1/ĉ − 1/d0)/ĉ² n̂|``, ĉ = max(c, 0.1 m),
   c the signed clearance to the cylinder's surface and n̂ its outward direction);
   the score in the frozen frame (:func:`reference.reference_model_score`: standardise,
   project on the kept loadings weighted by γ — or on the frame's danger weights —,
   then min–max with the fitted range and clip, or the frame's piecewise-linear score
   map);
   the zones (``zones.rs``: safe s ≤ θ1, high-risk s ≥ θ2, alert between);
2. the ``fsa-apf`` acceleration (``controller.rs`` ``FsaApf`` and ``apf.rs``
   ``apf_acceleration``), with s_eff = 1 in the high-risk zone and s otherwise:
   ``k_a^i = k_a (1 − β s_eff)``, ``k_r^i = k_r (1 + α s_eff)``;

   * attraction to the slot x_g (``e = p − x_g``): ``−k_a^i e / L`` for |e| ≤ L, else
     ``−k_a^i e/|e|`` (L = ``apf.attraction_length``);
   * damping ``−k_v^i (v − v_g)``, v_g the slot's velocity, ``k_v^i = k_v √(1 − β s_eff)``
     (the damping ratio of the suppressed spring stays k_v's);
   * obstacle repulsion for every cylinder with clearance c ≤ d0 (``apf.d0``):
     ``m = k_r^i (1/ρ − 1)/ρ²``, ρ = max(c, 0.1)/d0 (0 for c ≥ d0), along n̂, plus the
     swirl ``swirl · m · σ (ẑ × n̂)`` with σ = +1 if ``(ẑ × n̂)·(x_g − p) ≥ 0`` else −1;
   * drone–drone repulsion for each perception neighbour j (d_ij ≤ R) with
     d_ij < ``apf.d0_drone``, d_ij > 0: the same magnitude with range d0_drone along
     ``(p_i − p_j)/d_ij``, plus the fixed-handedness swirl ``swirl · m (ẑ × n̂_ij)``;
3. ``a ← a·min(1, a_max/|a|)``, ``v ← clip(v + a Δt, v_max)``, ``p ← p + v Δt``
   (``clip_norm`` in ``simulator.rs``: the norm is scaled only when it exceeds the limit);
4. the targets at t_{k+1} (``guidance.rs``): each group's virtual leader flies from start
   to goal at cruise speed, ``p_L = start + û min(V t, |goal − start|)``, velocity ``V û``
   until it arrives and 0 after; slot ``x_g,i = p_L + Rot_z(ψ) δ_i``, ψ = atan2(û_y, û_x)
   (0 for a vertical route), v_g = the leader's velocity.

Cylinders (``obstacles.rs``, parry3d's point projection with ``solid = false``): a
vertical cylinder (cx, cy, r, h) spans z ∈ [0, h]. Outside, the clearance is the distance
to the closest point of the solid, ``q = (c_xy + r·clamp_radial, clamp(z, 0, h))``, and
n̂ = (p − q)/c. Inside, the nearest exit among the side (r − ρ_xy, radially out), the top
(h − z, +ẑ) and the bottom (z, −ẑ); the clearance is minus that depth. Within
1e-9·(1 + |p − centroid|) of the surface n̂ is the unit vector from the centroid
(cx, cy, h/2) to p, as in ``Obstacle::proximity``.

Departures from fsapio (none of them reached in the runs the tests compare):

* the metrics (``metrics.rs``) are not computed — only the trajectories, indicators,
  scores and zones the controller acts on;
* inside a cylinder, ties between the side and a cap are broken side first, then top,
  and a point exactly on the axis exits along +x (parry's choice, per the docs of
  ``obstacles.rs``); the paper run never enters a cylinder;
* neighbour caps (``safety.max_neighbors``) and ``safety.per_snapshot`` are refused;
* the swirl terms are applied for any ``apf.swirl != 0`` (Rust: ``> 0``; fsapio refuses
  a negative swirl), so that a test can flip their sign through ``parameters``;
* the sums run in a different order than Rust's (BVH order for obstacles, index
  order for neighbours), so results agree to rounding (~1e-15 relative per step), not
  bit for bit.

Memory: the indicators are the dense NxN reference (about 130 bytes per drone pair, so
~130 MB at N = 1 000); the drone–drone repulsion is computed in blocks of
``chunk_rows`` rows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tests.support.reference import (
    DISTANCE_FLOOR,
    INDICATOR_NAMES,
    ReferenceModel,
    constant_columns,
    indicator_matrix,
    reference_model_score,
    vectorised_indicators,
)

SURFACE_TOLERANCE = 1e-9  # obstacles.rs: outward falls back to the centroid direction


def frozen_frame(safety_model) -> ReferenceModel:
    """The reference counterpart of a fitted :class:`fsapio.SafetyModel` (its numbers
    copied, not re-fitted)."""
    means = np.asarray(safety_model.means, dtype=np.float64)
    stds = np.asarray(safety_model.stds, dtype=np.float64)
    low, high = float(safety_model.score_min), float(safety_model.score_max)
    degenerate = high - low <= 1e-12 * max(1.0, abs(high), abs(low))
    return ReferenceModel(
        means=means,
        stds=stds,
        constant=constant_columns(means, stds),
        loadings=np.asarray(safety_model.loadings, dtype=np.float64),
        explained_variance_ratio=np.asarray(
            safety_model.explained_variance_ratio, dtype=np.float64
        ),
        n_components=int(safety_model.n_components),
        raw_scores=np.zeros(0),
        score_min=low,
        score_max=high,
        degenerate=bool(degenerate),
        scores=np.zeros(0),
        danger_weights=np.asarray(safety_model.danger_weights, dtype=np.float64),
        score_map=np.asarray(safety_model.score_map, dtype=np.float64).reshape(-1, 2),
    )


def clip_norm(x: np.ndarray, limit: float) -> np.ndarray:
    """Row-wise ``x·min(1, limit/|x|)``, scaling only rows whose norm exceeds the limit."""
    norm = np.sqrt(np.einsum("ij,ij->i", x, x))
    over = norm > limit
    scale = np.where(over, limit / np.where(over, norm, 1.0), 1.0)
    return np.where(over[:, None], x * scale[:, None], x)


def repulsion_magnitude(d: np.ndarray, d0: float, k_r: np.ndarray) -> np.ndarray:
    """``k_r (1/ρ − 1)/ρ²``, ρ = max(d, 0.1 m)/d0; 0 for d ≥ d0 (``apf.rs``)."""
    rho = np.maximum(d, DISTANCE_FLOOR) / d0
    return np.where(d < d0, k_r * (1.0 / rho - 1.0) / (rho * rho), 0.0)


def cylinder_proximity(p: np.ndarray, cylinders: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed clearances (N, C) and outward unit vectors (N, C, 3) of points ``p`` (N, 3)
    to vertical cylinders (C, 4) = (cx, cy, r, h) (module docs)."""
    cx, cy, r, h = (cylinders[:, k][None, :] for k in range(4))
    dx = p[:, 0:1] - cx
    dy = p[:, 1:2] - cy
    z = np.broadcast_to(p[:, 2:3], dx.shape)
    planar = np.sqrt(dx * dx + dy * dy)
    safe_planar = np.where(planar > 0.0, planar, 1.0)
    ux = np.where(planar > 0.0, dx / safe_planar, 1.0)  # +x on the axis
    uy = np.where(planar > 0.0, dy / safe_planar, 0.0)
    inside = (planar <= r) & (z >= 0.0) & (z <= h)
    # outside: closest point of the solid
    radial_excess = np.maximum(planar - r, 0.0)
    below = np.minimum(z, 0.0)  # ≤ 0
    above = np.maximum(z - h, 0.0)  # ≥ 0
    ox = radial_excess * ux
    oy = radial_excess * uy
    oz = below + above
    outside_distance = np.sqrt(ox * ox + oy * oy + oz * oz)
    # inside: nearest exit
    side, top, bottom = r - planar, h - z, z
    depth = np.minimum(side, np.minimum(top, bottom))
    exit_side = side <= np.minimum(top, bottom)
    exit_top = ~exit_side & (top <= bottom)
    ix = np.where(exit_side, ux, 0.0)
    iy = np.where(exit_side, uy, 0.0)
    iz = np.where(exit_side, 0.0, np.where(exit_top, 1.0, -1.0))

    distance = np.where(inside, depth, outside_distance)
    clearance = np.where(inside, -depth, outside_distance)
    safe_distance = np.where(outside_distance > 0.0, outside_distance, 1.0)
    outward = np.stack(
        [
            np.where(inside, ix, ox / safe_distance),
            np.where(inside, iy, oy / safe_distance),
            np.where(inside, iz, oz / safe_distance),
        ],
        axis=-1,
    )
    # on the surface: the direction from the centroid (cx, cy, h/2)
    centroid_offset = np.stack([dx, dy, z - h / 2.0], axis=-1)
    centroid_distance = np.linalg.norm(centroid_offset, axis=-1)
    on_surface = distance <= SURFACE_TOLERANCE * (1.0 + centroid_distance)
    if on_surface.any():
        safe = np.where(centroid_distance > 0.0, centroid_distance, 1.0)[..., None]
        fallback = np.where(
            (centroid_distance > 0.0)[..., None], centroid_offset / safe, np.array([1.0, 0, 0])
        )
        outward = np.where(on_surface[..., None], fallback, outward)
    return clearance, outward


@dataclass
class PipelineRun:
    """Recorded arrays of a NumPy run (every ``record_every``-th step, step 0 included),
    shaped like :class:`fsapio.SimResult`'s."""

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    scores: np.ndarray
    zones: np.ndarray
    indicators: np.ndarray


@dataclass
class NumpyPipeline:
    """The ``fsa-apf`` simulation of one :class:`fsapio.Scenario` in NumPy (module docs).

    ``safety_model`` is the frozen frame (a :class:`fsapio.SafetyModel`); ``parameters``
    overrides entries of the scenario's parameters (dotted names, e.g.
    ``{"apf.swirl": -0.5}``) — for the tests that check a changed pipeline is detected.
    """

    scenario: object
    safety_model: object
    parameters: dict = field(default_factory=dict)
    chunk_rows: int = 512

    def __post_init__(self) -> None:
        data = self.scenario.to_dict()
        par = {**data["parameters"], **self.parameters}
        if par.get("apf.field", "paper") != "paper":
            raise ValueError(
                f"NumpyPipeline implements apf.field = 'paper'; got {par['apf.field']!r}"
            )
        if par["safety.max_neighbors"] is not None or par["safety.per_snapshot"]:
            raise ValueError("the NumPy pipeline supports neither max_neighbors nor per_snapshot")
        self.par = par
        self.start_positions = np.asarray(data["positions"], dtype=np.float64).reshape(-1, 3)
        self.start_velocities = np.asarray(data["velocities"], dtype=np.float64).reshape(-1, 3)
        self.n = len(self.start_positions)
        self.cylinders = np.asarray(data["obstacles"], dtype=np.float64).reshape(-1, 4)
        self.frame = frozen_frame(self.safety_model)
        expected = len(INDICATOR_NAMES) + (2 if len(self.cylinders) else 0)
        if self.frame.means.shape != (expected,):
            raise ValueError(f"the frame has {len(self.frame.means)} features, not {expected}")
        self._build_guidance(data["groups"])

    # ------------------------------------------------------------------ guidance.rs

    def _build_guidance(self, groups) -> None:
        n = self.n
        self.g_start = np.zeros((n, 3))
        self.g_direction = np.zeros((n, 3))
        self.g_length = np.zeros(n)
        self.g_speed = np.zeros(n)
        self.g_goal = np.zeros((n, 3))
        self.g_slot_world = np.zeros((n, 3))
        for group in groups:
            start = np.asarray(group["start"], dtype=np.float64)
            goal = np.asarray(group["goal"], dtype=np.float64)
            route = goal - start
            length = float(np.linalg.norm(route))
            direction = route / length if length > 0.0 else np.array([1.0, 0.0, 0.0])
            if direction[0] == 0.0 and direction[1] == 0.0:
                heading = 0.0
            else:
                heading = float(np.arctan2(direction[1], direction[0]))
            c, s = np.cos(heading), np.sin(heading)
            rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            members = np.asarray(group["members"], dtype=np.int64)
            slots = np.asarray(group["slots"], dtype=np.float64).reshape(-1, 3)
            self.g_start[members] = start
            self.g_goal[members] = goal
            self.g_direction[members] = direction
            self.g_length[members] = length
            self.g_speed[members] = float(group["cruise_speed"])
            self.g_slot_world[members] = slots @ rotation.T

    def targets_at(self, time: float) -> tuple[np.ndarray, np.ndarray]:
        """Every drone's slot position and velocity at ``time`` s."""
        travelled = self.g_speed * max(time, 0.0)
        arrived = travelled >= self.g_length
        leader = np.where(
            arrived[:, None], self.g_goal, self.g_start + self.g_direction * travelled[:, None]
        )
        velocity = np.where(arrived[:, None], 0.0, self.g_direction * self.g_speed[:, None])
        return leader + self.g_slot_world, velocity

    # ------------------------------------------------------------------ assessment

    def indicator_rows(self, p: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(N, M) indicator rows: the eight of docs/method.md §1 and, with cylinders, the two
        obstacle columns (``simulator.rs`` ``indicator_rows``)."""
        par = self.par
        radius, tau = par["safety.perception_radius"], par["safety.tau"]
        k_r, d0 = par["safety.k_r"], par["safety.d0"]
        rows = indicator_matrix(vectorised_indicators(p, v, radius, tau, k_r, d0))
        if not len(self.cylinders):
            return rows
        clearance, outward = cylinder_proximity(p, self.cylinders)
        inverse = 1.0 / np.maximum(clearance, DISTANCE_FLOOR)
        excess = np.maximum(inverse - 1.0 / radius, 0.0)
        energy = np.where(clearance <= radius, excess * excess if tau == 2.0 else excess**tau, 0.0)
        magnitude = np.where(clearance < d0, k_r * (inverse - 1.0 / d0) * inverse * inverse, 0.0)
        force = np.linalg.norm(np.einsum("nc,nck->nk", magnitude, outward), axis=1)
        return np.column_stack([rows, energy.sum(axis=1), force])

    def assess(self, p: np.ndarray, v: np.ndarray):
        """Indicator rows, frozen-frame scores and zones (int8) of a state."""
        rows = self.indicator_rows(p, v)
        scores = reference_model_score(self.frame, rows)
        theta1, theta2 = self.par["safety.theta1"], self.par["safety.theta2"]
        zones = np.where(scores <= theta1, 0, np.where(scores >= theta2, 2, 1)).astype(np.int8)
        return rows, scores, zones

    # ------------------------------------------------------------------ control

    def accelerations(self, p, v, targets, target_velocities, scores, zones) -> np.ndarray:
        """The ``fsa-apf`` command of every drone, before the a_max clip (module docs)."""
        par = self.par
        s = np.where(zones == 2, 1.0, scores)
        k_a = par["apf.k_a"] * (1.0 - par["apf.beta"] * s)
        k_r = par["apf.k_r"] * (1.0 + par["apf.alpha"] * s)
        k_v = par["apf.k_v"] * np.sqrt(1.0 - par["apf.beta"] * s)
        length, swirl = par["apf.attraction_length"], par["apf.swirl"]

        offset = p - targets
        distance = np.sqrt(np.einsum("ij,ij->i", offset, offset))
        gain = np.where(distance <= length, k_a / length, k_a / np.where(distance > 0, distance, 1))
        a = -offset * gain[:, None]
        a = a - (v - target_velocities) * k_v[:, None]

        if len(self.cylinders):
            d0 = par["apf.d0"]
            clearance, outward = cylinder_proximity(p, self.cylinders)
            magnitude = repulsion_magnitude(clearance, d0, k_r[:, None])  # 0 beyond d0
            a = a + np.einsum("nc,nck->nk", magnitude, outward)
            if swirl != 0.0:
                tangent = np.stack(
                    [-outward[..., 1], outward[..., 0], np.zeros_like(outward[..., 0])], axis=-1
                )
                to_target = targets - p
                side = np.where(np.einsum("nck,nk->nc", tangent, to_target) >= 0.0, 1.0, -1.0)
                a = a + np.einsum("nc,nck->nk", side * swirl * magnitude, tangent)

        a = a + self._drone_repulsion(p, k_r, swirl)
        return a

    def _drone_repulsion(self, p: np.ndarray, k_r: np.ndarray, swirl: float) -> np.ndarray:
        """Σ_j repulsion + swirl from neighbours within d0_drone, in blocks of rows."""
        par = self.par
        d0 = par["apf.d0_drone"]
        radius_sq = par["safety.perception_radius"] ** 2
        out = np.zeros_like(p)
        for start in range(0, self.n, self.chunk_rows):
            rows = np.arange(start, min(start + self.chunk_rows, self.n))
            away_raw = p[rows, None, :] - p[None, :, :]  # p_i − p_j
            d2 = away_raw[..., 0] * away_raw[..., 0] + away_raw[..., 1] * away_raw[..., 1]
            d2 = d2 + away_raw[..., 2] * away_raw[..., 2]
            d2[np.arange(len(rows)), rows] = np.inf
            active = (d2 <= radius_sq) & (d2 < d0 * d0) & (d2 > 0.0)
            if not active.any():
                continue
            d = np.sqrt(np.where(active, d2, 1.0))
            magnitude = np.where(active, repulsion_magnitude(d, d0, k_r[rows, None]), 0.0)
            scaled = magnitude / d  # magnitude · (p_i − p_j)/d
            push = np.einsum("ij,ijk->ik", scaled, away_raw)
            if swirl != 0.0:
                # Σ swirl·m (ẑ × n̂) = swirl · ẑ × Σ m n̂
                push = push + swirl * np.stack(
                    [-push[:, 1], push[:, 0], np.zeros(len(rows))], axis=1
                )
            out[rows] = push
        return out

    # ------------------------------------------------------------------ stepping

    @property
    def total_steps(self) -> int:
        return round(self.par["sim.duration"] / self.par["sim.dt"])

    def step(self, p, v, step_index, scores, zones):
        """One Δt from the state at step ``step_index`` whose scores and zones are given;
        returns the new positions and velocities (``Simulation::step``)."""
        par = self.par
        dt = par["sim.dt"]
        targets, target_velocities = self.targets_at(step_index * dt)
        a = self.accelerations(p, v, targets, target_velocities, scores, zones)
        a = clip_norm(a, par["sim.a_max"])
        v = clip_norm(v + a * dt, par["sim.v_max"])
        p = p + v * dt
        return p, v

    def run(self, record_every: int = 1, steps: int | None = None) -> PipelineRun:
        """The whole run (or its first ``steps`` steps), recording like ``simulate``."""
        dt = self.par["sim.dt"]
        steps = self.total_steps if steps is None else steps
        p, v = self.start_positions.copy(), self.start_velocities.copy()
        rows, scores, zones = self.assess(p, v)
        recorded: dict[str, list] = {k: [] for k in PipelineRun.__dataclass_fields__}

        def record(k):
            recorded["times"].append(k * dt)
            recorded["positions"].append(p)
            recorded["velocities"].append(v)
            recorded["scores"].append(scores)
            recorded["zones"].append(zones)
            recorded["indicators"].append(rows)

        record(0)
        for k in range(steps):
            p, v = self.step(p, v, k, scores, zones)
            rows, scores, zones = self.assess(p, v)
            if (k + 1) % record_every == 0:
                record(k + 1)
        return PipelineRun(**{k: np.array(x) for k, x in recorded.items()})
