"""fsapio vs NumPy: one PIO refinement of a drone's direction on the look-ahead cost,
and the paper scenario under every fsapio controller.

1. **The cost.** :class:`NumpyLookAhead` is the look-ahead cost ``f_i(a)`` of docs/method.md §4
   written in NumPy from docs/method.md §1–§2 and evaluated on a whole batch of accelerations
   at once: ``a ← clip(a, a_max)``, ``v' = clip(v + aH, v_max)``,
   ``p' = p + ½(v + v')H``; neighbours (within R now) at constant velocity; drone i's
   indicator row over the predicted local neighbourhood (plus the two cylinder columns
   at p' when the frame has 10 features); standardised with the frame's means and stds
   (a column with ``std ≤ 1e-12·max(1, |mean|)`` → 0), projected on the loadings,
   weighted by γ, min–max with the frame's score_min / score_max, clipped to [0, 1].
   It is checked against ``fsapio.lookahead_cost`` on random accelerations (printed as
   ``cost agrees: yes/no (max dev)``, tolerance 1e-12), with and without obstacles.
2. **The PIO call.** Two NumPy PIOs, each vectorised over the pigeons (one batch of
   array operations per iteration, no Python loop over pigeons), with the controllers'
   population 20, pigeon 0 = a/|a|, the others normalise(u0 + 0.3ξ), V = 0:
   :func:`numpy_pio_repaired` is what ``fsapio.optimise_direction`` runs (the repaired
   operators of docs/method.md §4 "Repairs" with the controllers' stops: tolerance 1e-3 and a
   stall window of 10 iterations), so its ratio compares one algorithm in two
   implementations; :func:`numpy_pio` is the paper's literal improved PIO (100
   map-and-compass iterations with r = 0.02, one uniform pull per pigeon per iteration;
   80 landmark iterations: stable sort by cost, keep ``max(3, ceil(N/2))``, weights
   ``1/(f − min(0, f_min) + 1e-12)``, ring centres over k−1, k, k+1, ``u ← normalise(u +
   rand·(c − u))``), every iteration, 2 269 evaluations. NumPy's random stream is not
   Rust's, so the runs search (and stop) differently; every nfev and best cost is
   printed. All three are timed at 4, 20 and 100 neighbours (best of ``--repeats``; the
   timings include building the neighbourhood from the snapshot).
3. **The paper scenario.** ``fsapio.simulate(Scenario.paper(seed=0), name,
   safety_model=frame, record_every=4000)`` for every controller of
   ``fsapio.CONTROLLER_NAMES`` except "orca" (Python, 2-D), with one frame calibrated
   on the nominal geometry ``Scenario.paper(seed=0, perturbation=0.0)``.

Geometry of the PIO benchmark (the same construction as ``crates/fsapio-core/benches/
pio.rs``, with NumPy's own seeded stream): drone 0 at the origin, k others uniform in a
ball of 250 m around it (so drone 0 has exactly k neighbours within R = 300 m, while the
others are not all neighbours of each other), velocities uniform in ±5 m/s per axis; the
frame is ``fsapio.SafetyModel.fit`` on the cluster's own indicator matrix; the APF
command is 8 m/s² toward drone 0's nearest neighbour.

Run: ``.venv/bin/python benchmarks/bench_pio.py [--repeats K] [--quick]``.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
from collections.abc import Callable, Sequence

import numpy as np
from timing import interleaved

import fsapio

NEIGHBOURS = (4, 20, 100)
CLUSTER_RADIUS = 250.0  # m, < R
SPEED = 5.0  # m/s, half-width of the velocity cube
COMMAND = 8.0  # m/s², |a^APF|
COST_TOLERANCE = 1e-12
DISTANCE_FLOOR = 0.1  # m, docs/method.md §1's floor in every 1/d
CONSTANT_COLUMN = 1e-12  # docs/method.md §2 step 1
EPSILON = 1e-12  # the landmark weights' ε (fsapio's default)

# The controllers' PIO parameters (docs/method.md §4, the paper's Table 2).
POPULATION = 20
MAP_COMPASS_ITERS = 100
LANDMARK_ITERS = 80
MAP_COMPASS_FACTOR = 0.02
INIT_SPREAD = 0.3
MIN_SURVIVORS = 3


def clip_rows(x: np.ndarray, limit: float) -> np.ndarray:
    """``x·min(1, limit/|x|)`` row by row (docs/method.md §3, Limits)."""
    norm = np.sqrt(np.einsum("...k,...k->...", x, x))
    scale = np.where(norm > limit, limit / np.where(norm > 0, norm, 1.0), 1.0)
    return x * scale[..., None]


def unit_rows(x: np.ndarray) -> np.ndarray:
    """Each row normalised to |u| = 1; a zero row becomes (1, 0, 0) (fsapio's rule)."""
    norm = np.sqrt(np.einsum("ij,ij->i", x, x))
    out = x / np.where(norm > 0, norm, 1.0)[:, None]
    out[norm == 0] = (1.0, 0.0, 0.0)
    return out


def cylinder_proximity(points: np.ndarray, cylinders: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed clearance (B, n) and outward unit vector (B, n, 3) of B points to n vertical
    cylinders (cx, cy, radius, height) standing on the ground (0 ≤ z ≤ height).

    Outside: the distance to the solid (side, top or bottom disc, or rim), along
    ``p − closest point``. Inside: minus the distance to the nearest exit (side, top,
    bottom), outward through it. (fsapio's fallback within 1e-9 m of the surface, where
    the direction is rounding noise, is not reproduced: the benchmark never samples there.)
    """
    cx, cy, radius, height = (cylinders[:, k] for k in range(4))
    dx = points[:, None, 0] - cx
    dy = points[:, None, 1] - cy
    z = points[:, None, 2] + 0.0 * cx
    rho = np.hypot(dx, dy)
    safe_rho = np.where(rho > 0, rho, 1.0)
    ux, uy = np.where(rho > 0, dx / safe_rho, 1.0), np.where(rho > 0, dy / safe_rho, 0.0)
    radial = rho - radius
    below, above = -z, z - height
    inside = (radial < 0) & (below < 0) & (above < 0)
    # Outside: components of p − closest point in (radial, z).
    d_rho = np.maximum(radial, 0.0)
    d_z = z - np.clip(z, 0.0, height)
    outside_clearance = np.hypot(d_rho, d_z)
    safe = np.where(outside_clearance > 0, outside_clearance, 1.0)
    out_x, out_y, out_z = d_rho * ux / safe, d_rho * uy / safe, d_z / safe
    # Inside: the nearest of the three exits.
    exits = np.stack([-radial, -above, -below], axis=-1)  # side, top, bottom depths
    nearest = np.argmin(exits, axis=-1)
    depth = np.min(exits, axis=-1)
    in_x = np.where(nearest == 0, ux, 0.0)
    in_y = np.where(nearest == 0, uy, 0.0)
    in_z = np.select([nearest == 1, nearest == 2], [1.0, -1.0], 0.0)
    clearance = np.where(inside, -depth, outside_clearance)
    outward = np.stack(
        [
            np.where(inside, in_x, out_x),
            np.where(inside, in_y, out_y),
            np.where(inside, in_z, out_z),
        ],
        axis=-1,
    )
    return clearance, outward


class NumpyLookAhead:
    """The look-ahead cost f_i(a) of drone ``index`` (module docs), vectorised over a
    batch of accelerations. Everything that does not depend on a (the neighbourhood,
    the neighbours' predicted positions and their adjacency, the frame) is set up once."""

    def __init__(
        self,
        positions: np.ndarray,
        velocities: np.ndarray,
        index: int,
        model: fsapio.SafetyModel,
        *,
        perception_radius: float = 300.0,
        tau: float = 2.0,
        k_r: float = 15.0,
        d0: float = 200.0,
        horizon: float = 1.0,
        v_max: float = 15.0,
        a_max: float = 10.0,
        obstacles: Sequence[fsapio.Cylinder] = (),
    ) -> None:
        positions = np.asarray(positions, dtype=np.float64)
        velocities = np.asarray(velocities, dtype=np.float64)
        self.radius, self.tau, self.k_r, self.d0 = perception_radius, tau, k_r, d0
        self.horizon, self.v_max, self.a_max = horizon, v_max, a_max
        self.n_total = len(positions)
        self.p, self.v = positions[index], velocities[index]
        # Current neighbours (within R now), in index order, extrapolated over H.
        d2 = np.sum((positions - self.p) ** 2, axis=1)
        others = np.flatnonzero((d2 <= perception_radius**2) & (np.arange(self.n_total) != index))
        self.pn = positions[others] + velocities[others] * horizon
        self.vn = velocities[others]
        # Their mutual adjacency within R (it does not depend on a); R is symmetric.
        gap = self.pn[:, None, :] - self.pn[None, :, :]
        adjacency = np.sum(gap**2, axis=-1) <= perception_radius**2
        np.fill_diagonal(adjacency, False)
        self.adjacency = adjacency.astype(np.float64)
        self.cylinders = np.array([c.as_tuple() for c in obstacles], dtype=np.float64).reshape(
            -1, 4
        )
        expected = 8 + (2 if len(obstacles) else 0)
        if model.n_features != expected:
            raise ValueError(f"safety_model has {model.n_features} features; expected {expected}")
        self.means, self.stds = model.means, model.stds
        self.informative = self.stds > CONSTANT_COLUMN * np.maximum(1.0, np.abs(self.means))
        self.safe_stds = np.where(self.informative, self.stds, 1.0)
        self.loadings = model.loadings  # (M, M')
        self.gammas = model.explained_variance_ratio[: model.n_components]
        self.score_min, self.score_max = model.score_min, model.score_max

    def predicted_state(self, accelerations: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(B, 3) positions and velocities of drone i after H under each acceleration."""
        a = clip_rows(accelerations, self.a_max)
        v_end = clip_rows(self.v + a * self.horizon, self.v_max)
        return self.p + (self.v + v_end) * (0.5 * self.horizon), v_end

    def rows(self, accelerations: np.ndarray) -> np.ndarray:
        """(B, M) indicator rows of drone i at its predicted states (docs/method.md §1)."""
        p, v = self.predicted_state(accelerations)
        batch = len(p)
        diff = self.pn[None, :, :] - p[:, None, :]  # p_j − p_i, (B, k, 3)
        d2 = np.einsum("bkc,bkc->bk", diff, diff)
        member = d2 <= self.radius**2
        d = np.sqrt(d2)
        inverse = 1.0 / np.maximum(d, DISTANCE_FLOOR)
        toward = diff / np.where(d > 0, d, 1.0)[..., None]  # (p_j − p_i)/d, 0 if d = 0
        toward[d == 0] = 0.0
        closing = np.einsum("bkc,bkc->bk", v[:, None, :] - self.vn[None, :, :], toward)
        degree = member.sum(axis=1)
        rows = np.zeros((batch, 8 + 2 * (len(self.cylinders) > 0)))
        rows[:, 0] = np.where(
            degree > 0, np.where(member, closing, -np.inf).max(axis=1, initial=-np.inf), 0.0
        )
        rows[:, 1] = np.sum(
            np.where(member, np.maximum(inverse - 1.0 / self.radius, 0.0) ** self.tau, 0.0), axis=1
        )
        repelled = member & (d < self.d0)
        magnitude = np.where(repelled, self.k_r * (inverse - 1.0 / self.d0) * inverse**2, 0.0)
        repulsion = -np.einsum("bk,bkc->bc", magnitude, toward)  # Σ m (p_i − p_j)/d
        rows[:, 2] = np.sqrt(np.einsum("bc,bc->b", repulsion, repulsion))
        rows[:, 3] = np.maximum(magnitude.max(axis=1, initial=0.0), 0.0)
        rows[:, 4] = degree
        weights = np.where(member, inverse, 0.0)
        strength = weights.sum(axis=1)
        rows[:, 5] = strength
        rows[:, 6] = strength / self.n_total
        # Barrat: Σ_{j≠h ∈ N_i, h ∈ N_j} (w_ij + w_ih)/2 = Σ_j w_ij t_j, t_j = |N_i ∩ N_j|
        # (the relation is symmetric without a neighbour cap).
        shared = member.astype(np.float64) @ self.adjacency
        numerator = np.einsum("bk,bk->b", weights, shared)
        denominator = strength * (degree - 1)
        rows[:, 7] = np.where(
            (degree >= 2) & (strength > 0),
            numerator / np.where(denominator > 0, denominator, 1.0),
            0.0,
        )
        if len(self.cylinders):
            rows[:, 8], rows[:, 9] = self._obstacle_columns(p)
        return rows

    def _obstacle_columns(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        clearance, outward = cylinder_proximity(p, self.cylinders)
        inverse = 1.0 / np.maximum(clearance, DISTANCE_FLOOR)
        energy = np.where(
            clearance <= self.radius, np.maximum(inverse - 1.0 / self.radius, 0.0) ** self.tau, 0.0
        ).sum(axis=1)
        magnitude = np.where(
            clearance < self.d0, self.k_r * (inverse - 1.0 / self.d0) * inverse**2, 0.0
        )
        force = np.einsum("bn,bnc->bc", magnitude, outward)
        return energy, np.sqrt(np.einsum("bc,bc->b", force, force))

    def score(self, rows: np.ndarray) -> np.ndarray:
        """Scores of (B, M) rows in the frozen frame (docs/method.md §2), clipped to [0, 1]."""
        z = np.where(self.informative, (rows - self.means) / self.safe_stds, 0.0)
        raw = (z @ self.loadings) @ self.gammas
        span = self.score_max - self.score_min
        if span <= 1e-12 * max(abs(self.score_max), abs(self.score_min), 1.0):
            return np.zeros(len(rows))
        return np.clip((raw - self.score_min) / span, 0.0, 1.0)

    def cost(self, accelerations: np.ndarray) -> np.ndarray:
        """f_i(a) for each row of a (B, 3) batch of accelerations."""
        return self.score(self.rows(np.atleast_2d(accelerations)))


def initial_flock(
    look: NumpyLookAhead, u0: np.ndarray, magnitude: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Pigeon 0 = u0, the others normalise(u0 + 0.3ξ), and their costs."""
    pigeons = np.empty((POPULATION, 3))
    pigeons[0] = u0
    pigeons[1:] = u0 + INIT_SPREAD * rng.standard_normal((POPULATION - 1, 3))
    pigeons = unit_rows(pigeons)
    return pigeons, look.cost(magnitude * pigeons)


def ring_centres(pigeons: np.ndarray, costs: np.ndarray) -> np.ndarray:
    """The improved landmark centres over k−1, k, k+1 with weights
    ``1/(f − min(0, f_min) + ε)``."""
    weights = 1.0 / (costs - min(0.0, float(costs.min())) + EPSILON)
    weighted = weights[:, None] * pigeons
    ring = weighted + np.roll(weighted, 1, axis=0) + np.roll(weighted, -1, axis=0)
    ring_weight = weights + np.roll(weights, 1) + np.roll(weights, -1)
    return ring / ring_weight[:, None]


def numpy_pio(
    look: NumpyLookAhead, acceleration: np.ndarray, seed: int
) -> tuple[np.ndarray, np.ndarray, float, float, int]:
    """Improved PIO over the unit direction (module docs) and the fusion:
    (fused acceleration, u_best, best cost, APF cost, nfev)."""
    rng = np.random.default_rng(seed)
    acceleration = np.asarray(acceleration, dtype=np.float64)
    apf_cost = float(look.cost(acceleration)[0])
    magnitude = float(np.linalg.norm(acceleration))
    if magnitude == 0.0:
        return acceleration, np.zeros(3), apf_cost, apf_cost, 0
    pigeons, costs = initial_flock(look, acceleration / magnitude, magnitude, rng)
    nfev = POPULATION
    best = int(np.argmin(costs))  # the first of equal minima, like fsapio
    best_u, best_f = pigeons[best].copy(), float(costs[best])
    velocity = np.zeros_like(pigeons)
    for t in range(1, MAP_COMPASS_ITERS + 1):
        pull = rng.random(POPULATION)[:, None]
        velocity = velocity * math.exp(-MAP_COMPASS_FACTOR * t) + pull * (best_u - pigeons)
        pigeons = unit_rows(pigeons + velocity)
        costs = look.cost(magnitude * pigeons)
        nfev += POPULATION
        k = int(np.argmin(costs))
        if costs[k] < best_f:
            best_u, best_f = pigeons[k].copy(), float(costs[k])
    n = POPULATION
    for _ in range(LANDMARK_ITERS):
        n = min(n, max(MIN_SURVIVORS, math.ceil(n / 2)))
        order = np.argsort(costs, kind="stable")[:n]
        pigeons, costs = pigeons[order], costs[order]
        centres = ring_centres(pigeons, costs)
        pull = rng.random(n)[:, None]
        pigeons = unit_rows(pigeons + pull * (centres - pigeons))
        costs = look.cost(magnitude * pigeons)
        nfev += n
        k = int(np.argmin(costs))
        if costs[k] < best_f:
            best_u, best_f = pigeons[k].copy(), float(costs[k])
    fused = magnitude * best_u if best_f < apf_cost else acceleration
    return fused, best_u, best_f, apf_cost, nfev


PULL = 1.49618  # the repaired operators' pull coefficient (fsapio's PSO constant)
TOLERANCE = 1e-3  # the controllers' optimiser.tolerance
STALL_ITERATIONS = 10  # the controllers' stall window W


def numpy_pio_repaired(
    look: NumpyLookAhead, acceleration: np.ndarray, seed: int
) -> tuple[np.ndarray, np.ndarray, float, float, int]:
    """Improved PIO with the repaired operators and the stops fsapio's controllers use
    (docs/method.md §4 "Repairs", ``fsapio_core::pio``): per-component pulls ``c r1 (m − x) +
    c r2 (x_best − x)`` toward each pigeon's remembered best m and x_best; the landmark
    phase from the remembered places, each survivor proposing ``x + 2 rand (c_k − x)``
    and keeping it only if better; the run stops when the flock has collapsed to within
    the tolerance of x_best, or when x_best has not moved by more than the tolerance in
    ``STALL_ITERATIONS`` iterations. Vectorised over the pigeons like :func:`numpy_pio`;
    NumPy's stream is not Rust's, so the two search (and stop) differently."""
    rng = np.random.default_rng(seed)
    acceleration = np.asarray(acceleration, dtype=np.float64)
    apf_cost = float(look.cost(acceleration)[0])
    magnitude = float(np.linalg.norm(acceleration))
    if magnitude == 0.0:
        return acceleration, np.zeros(3), apf_cost, apf_cost, 0
    pigeons, costs = initial_flock(look, acceleration / magnitude, magnitude, rng)
    nfev = POPULATION
    best = int(np.argmin(costs))
    best_u, best_f = pigeons[best].copy(), float(costs[best])
    memory, memory_costs = pigeons.copy(), costs.copy()
    velocity = np.zeros_like(pigeons)
    anchor_u, anchor_t, t_all = best_u.copy(), 0, 0

    def spread(points: np.ndarray) -> float:
        return float(np.max(np.abs(points - best_u)))

    def stalled() -> bool:
        nonlocal anchor_u, anchor_t
        if np.max(np.abs(best_u - anchor_u)) > TOLERANCE:
            anchor_u, anchor_t = best_u.copy(), t_all
        return t_all - anchor_t >= STALL_ITERATIONS

    def finish() -> tuple[np.ndarray, np.ndarray, float, float, int]:
        fused = magnitude * best_u if best_f < apf_cost else acceleration
        return fused, best_u, best_f, apf_cost, nfev

    for t in range(1, MAP_COMPASS_ITERS + 1):
        if (
            spread(pigeons) <= TOLERANCE
            and spread(memory) <= TOLERANCE
            and np.max(np.abs(velocity)) <= TOLERANCE
        ):
            break
        r1, r2 = rng.random((POPULATION, 3)), rng.random((POPULATION, 3))
        velocity = velocity * math.exp(-MAP_COMPASS_FACTOR * t) + PULL * (
            r1 * (memory - pigeons) + r2 * (best_u - pigeons)
        )
        pigeons = unit_rows(pigeons + velocity)
        costs = look.cost(magnitude * pigeons)
        nfev += POPULATION
        better = costs < memory_costs
        memory[better], memory_costs[better] = pigeons[better], costs[better]
        k = int(np.argmin(costs))
        if costs[k] < best_f:
            best_u, best_f = pigeons[k].copy(), float(costs[k])
        t_all += 1
        if stalled():
            return finish()
    pigeons, costs = memory, memory_costs
    n = POPULATION
    for _ in range(LANDMARK_ITERS):
        if spread(pigeons) <= TOLERANCE:
            break
        n = min(n, max(MIN_SURVIVORS, math.ceil(n / 2)))
        order = np.argsort(costs, kind="stable")[:n]
        pigeons, costs = pigeons[order], costs[order]
        centres = ring_centres(pigeons, costs)
        proposed = unit_rows(pigeons + 2.0 * rng.random(n)[:, None] * (centres - pigeons))
        moved = np.any(proposed != pigeons, axis=1)
        if moved.any():
            proposed_costs = look.cost(magnitude * proposed[moved])
            nfev += int(moved.sum())
            k = int(np.argmin(proposed_costs))
            if proposed_costs[k] < best_f:
                best_u, best_f = proposed[moved][k].copy(), float(proposed_costs[k])
            improves = proposed_costs < costs[moved]
            keep = np.flatnonzero(moved)[improves]
            pigeons[keep] = proposed[keep]
            costs[keep] = proposed_costs[improves]
        t_all += 1
        if stalled():
            break
    return finish()


def cluster(k: int, seed: int) -> tuple[np.ndarray, np.ndarray, fsapio.SafetyModel, np.ndarray]:
    """Drone 0 with exactly k neighbours (module docs): positions, velocities, frame,
    APF command."""
    rng = np.random.default_rng(seed)
    points: list[np.ndarray] = [np.zeros(3)]
    while len(points) < k + 1:
        p = rng.uniform(-1.0, 1.0, 3)
        if 0.0 < np.linalg.norm(p) <= 1.0:
            points.append(p * CLUSTER_RADIUS)
    positions = np.array(points)
    velocities = rng.uniform(-SPEED, SPEED, (k + 1, 3))
    model = fsapio.SafetyModel.fit(fsapio.indicators(positions, velocities).matrix())
    nearest = positions[1 + np.argmin(np.linalg.norm(positions[1:], axis=1))]
    return positions, velocities, model, COMMAND * nearest / np.linalg.norm(nearest)


def best_of(repeats: int, call: Callable[[], object]) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return min(times)


def check_costs(seed: int = 1, samples: int = 200) -> tuple[bool, float]:
    """Largest |NumPy − fsapio| look-ahead cost over random accelerations (some beyond
    a_max) at every benchmark size, plus a snapshot with cylinders (10-column frame)."""
    rng = np.random.default_rng(seed)
    worst = 0.0
    cases = []
    for k in NEIGHBOURS:
        positions, velocities, model, _ = cluster(k, seed=k)
        cases.append((positions, velocities, model, ()))
    # Obstacles: a cylinder field around a 30-drone cluster, one cylinder next to drone 0.
    positions, velocities, _, _ = cluster(29, seed=99)
    positions[:, 2] += 150.0  # fly above the ground, partly below the cylinders' tops
    cylinders = (
        fsapio.Cylinder(40.0, 0.0, 20.0, 300.0),
        fsapio.Cylinder(-150.0, 80.0, 30.0, 120.0),
        fsapio.Cylinder(0.0, -210.0, 15.0, 400.0),
    )
    matrix = fsapio.indicators(positions, velocities, obstacles=cylinders).matrix()
    cases.append((positions, velocities, fsapio.SafetyModel.fit(matrix), cylinders))
    for positions, velocities, model, obstacles in cases:
        for index in (0, 1):
            look = NumpyLookAhead(positions, velocities, index, model, obstacles=obstacles)
            directions = unit_rows(rng.standard_normal((samples, 3)))
            accelerations = directions * rng.uniform(0.0, 2.0 * COMMAND, (samples, 1))
            ours = look.cost(accelerations)
            for a, cost in zip(accelerations, ours, strict=True):
                theirs = fsapio.lookahead_cost(
                    positions, velocities, index, a, model, obstacles=obstacles
                )
                worst = max(worst, abs(cost - theirs))
    return worst <= COST_TOLERANCE, worst


def pio_table(repeats: int) -> None:
    print(
        f"\none PIO call (improved, {POPULATION} pigeons, at most {MAP_COMPASS_ITERS}+"
        f"{LANDMARK_ITERS} iterations), best of {repeats} interleaved rounds; ratios of CPU "
        "time"
    )
    print(
        "fsapio: the controllers' PIO (repaired operators, tolerance 1e-3, stall window 10);\n"
        "numpy repaired: the same algorithm and stops (its own random stream, so its own "
        "nfev);\nnumpy literal: the paper's operators, every iteration (2 269 evaluations)"
    )
    header = (
        f"{'N_neighbours':>12s} {'nfev fsapio/repaired/literal':>28s} {'fsapio ms':>10s} "
        f"{'fsapio cpu':>10s} {'repaired ms':>12s} {'cpu ratio':>8s} {'literal ms':>11s} "
        f"{'cpu ratio':>8s}"
        f" {'f*/f_apf fsapio':>16s} {'repaired':>16s} {'literal':>16s}"
    )
    print(header)
    for k in NEIGHBOURS:
        positions, velocities, model, command = cluster(k, seed=k)
        native = fsapio.optimise_direction(positions, velocities, 0, command, model, seed=7)

        def literal(p=positions, v=velocities, m=model, a=command):
            return numpy_pio(NumpyLookAhead(p, v, 0, m), a, seed=7)

        def repaired(p=positions, v=velocities, m=model, a=command):
            return numpy_pio_repaired(NumpyLookAhead(p, v, 0, m), a, seed=7)

        found = {}
        for name, run in (("literal", literal), ("repaired", repaired)):
            fused, _, best_f, apf_f, nfev = run()
            assert abs(apf_f - native.apf_cost) <= COST_TOLERANCE
            assert best_f <= apf_f and np.isclose(np.linalg.norm(fused), COMMAND)
            found[name] = (best_f, apf_f, nfev)

        def native_call(p=positions, v=velocities, m=model, a=command):
            return fsapio.optimise_direction(p, v, 0, a, m, seed=7)

        times = interleaved(
            repeats, {"fsapio": native_call, "repaired": repaired, "literal": literal}
        )
        (fsapio_s, fsapio_cpu), (repaired_s, repaired_cpu), (literal_s, literal_cpu) = (
            times["fsapio"],
            times["repaired"],
            times["literal"],
        )
        nfevs = f"{native.nfev}/{found['repaired'][2]}/{found['literal'][2]}"
        costs = "".join(f" {f[0]:7.4f}/{f[1]:<8.4f}" for f in (found["repaired"], found["literal"]))
        print(
            f"{k:12d} {nfevs:>28s} {1e3 * fsapio_s:10.3f} {1e3 * fsapio_cpu:10.3f} "
            f"{1e3 * repaired_s:12.2f} {repaired_cpu / fsapio_cpu:7.1f}x "
            f"{1e3 * literal_s:11.2f} {literal_cpu / fsapio_cpu:7.1f}x "
            f"{native.best_cost:7.4f}/{native.apf_cost:<8.4f}{costs}"
        )


def paper_table(repeats: int) -> None:
    nominal = fsapio.Scenario.paper(seed=0, perturbation=0.0)
    frame = fsapio.simulate(nominal, "apf", record_every=4000).safety_model
    paper = fsapio.Scenario.paper(seed=0)
    steps = round(paper.parameters()["sim.duration"] / paper.parameters()["sim.dt"])
    print(
        f"\npaper scenario (seed 0): {paper.n_drones} drones x {steps} steps, frame from the "
        f"nominal geometry, record_every=4000, best of {repeats}"
    )
    print(f"{'controller':10s} {'s/run':>10s} {'agent-steps/s':>15s} {'high-risk share':>16s}")
    for name in fsapio.CONTROLLER_NAMES:
        if name == "orca":
            continue
        result = fsapio.simulate(paper, name, safety_model=frame, record_every=4000)
        seconds = best_of(
            repeats,
            lambda c=name: fsapio.simulate(paper, c, safety_model=frame, record_every=4000),
        )
        print(
            f"{name:10s} {seconds:10.3f} {paper.n_drones * steps / seconds:15.3g} "
            f"{result.metrics['zone_high_risk']:16.4f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="skip the paper-scenario table")
    args = parser.parse_args()
    print(f"machine : {platform.platform()} ({platform.machine()}), {os.cpu_count()} CPUs")
    print(
        f"python  : {platform.python_version()}, numpy {np.__version__}, "
        f"fsapio {fsapio.__version__}"
    )
    agrees, deviation = check_costs()
    print(f"cost agrees: {'yes' if agrees else 'no'} (max dev {deviation:.3g})")
    pio_table(args.repeats)
    if not args.quick:
        paper_table(max(1, args.repeats // 2))


if __name__ == "__main__":
    main()
