//! The paper's artificial potential field (docs/method.md §3, `apf.field = "paper"`; the
//! default `"passing"` field of [`crate::control::passing`] keeps its terms and derives the
//! ranges from speed and braking distance), non-dimensionalised so that the
//! paper's gains (k_a = 5, k_r = 15, d0 = 200 m) are the defaults and produce the
//! intended behaviour.
//!
//! # The units trap and how it is solved
//! Taken literally in SI units, the paper's repulsion `k_r (1/d − 1/d0)/d²` is
//! ~1e-4 m/s² at 50 m while `k_a |x − x_g|` saturates a_max at once, so nothing avoids
//! anything. fsapio measures distances in the potential in units of their own range
//! and reads the gains as accelerations (m/s²):
//!
//! * repulsion, with `ρ = d / d0` (d the clearance to an obstacle surface, or the
//!   centre distance to a neighbour, floored at 0.1 m):
//!   `F_rep = k_r (1/ρ − 1)(1/ρ²) ∇d` for ρ < 1, the negative gradient of
//!   `U_rep = ½ k_r d0 (1/ρ − 1)²`. With k_r = 15: 60 m/s² at ρ = 0.5, 6 m/s² at
//!   ρ = 0.8, 0 at ρ ≥ 1 — it overrides attraction inside ≈ 0.75 d0;
//! * attraction to the target x_g (the drone's formation slot, see
//!   [`crate::world::guidance`]), with `e = x − x_g` and the attraction length L:
//!   `F_att = −k_a e / L` for |e| ≤ L and `−k_a e/|e|` beyond (conical), the negative
//!   gradient of `½ (k_a/L)|e|²` (resp. `k_a(|e| − L/2)`): never more than k_a m/s²;
//! * velocity damping toward the target's velocity: `−k_v (v − v_g)`;
//! * inter-drone repulsion uses its own range `d0_drone` (default 40 m): a single
//!   200 m range would fight a formation spaced at tens of metres (docs/method.md §3).
//!
//! Total: `a = F_att + Σ_obstacles F_rep + Σ_neighbours F_rep + F_damp + F_swirl`,
//! then clipped to a_max by the simulator.
//!
//! # Local minima
//! A drone whose goal lies exactly behind a cylinder sees attraction and repulsion
//! cancel on the axis (the classic APF local minimum). fsapio adds a small tangential
//! "swirl" to each obstacle's repulsion, `k_swirl |F_rep| (ẑ × n̂)` signed so that it
//! turns the drone around the side its target lies on (+ on exact symmetry): a
//! documented remedy that is not the gradient of any potential. Drone pairs get the
//! same swirl with a fixed handedness (`k_swirl |F_rep| (ẑ × n̂)`, so two drones turn
//! the same way around each other), which breaks the symmetric head-on deadlock of
//! the antipodal circle (without it, 10 drones on a circle stall at the centre). Set
//! `swirl = 0` for the pure field; the simulator reports drones that stall far from
//! their targets (metric `stalled`).
//!
//! Adaptive gains (FSA, docs/method.md §3): `k_r^i = k_r (1 + α s_i)`,
//! `k_a^i = k_a (1 − β s_i)` for the safety score s_i ∈ [0, 1] (the paper's
//! `k_a (1 − β)` ignores the score, contradicting its own Table 1). The velocity
//! damping (fsapio's, not the paper's) follows the suppressed spring,
//! `k_v^i = k_v √(1 − β s_i)`, so the attraction keeps its damping ratio
//! ζ = k_v/(2√(k_a/L)): with k_v fixed, a high-risk drone (s = 1, k_a/4) is damped
//! at twice its ratio and crawls to a goal it is next to (time constant ≈
//! k_v L/k_a^i: 36 s instead of 9 s), which left 10-drone dense cases with a drone
//! 2–8 m off its goal at the timeout (`benchmarks/dense_cases.py`).

use crate::math::{Vector, MIN_DISTANCE};
use crate::world::dynamics::Limits;
use crate::world::neighbors::Neighbor;
use crate::world::obstacles::ObstacleField;
use crate::world::separation::Separation;

/// Which potential field the APF-based controllers fly (`apf.field`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ApfField {
    /// `"passing"` (default): the paper's terms with ranges from closing speed and
    /// braking distance and the inter-drone range tied to the asked separation
    /// ([`crate::control::passing`]).
    #[default]
    Passing,
    /// `"paper"`: the field of the module docs, the paper's terms with the fixed
    /// ranges d0 and d0_drone.
    Paper,
}

crate::error::named_choice!(ApfField, "apf.field", { Passing => "passing", Paper => "paper" });

/// APF gains and ranges; defaults are the paper's Table 2 plus documented choices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApfParams {
    /// The field (`apf.field`).
    pub field: ApfField,
    /// Attraction gain k_a, m/s² (paper: 5).
    pub k_a: f64,
    /// Repulsion gain k_r, m/s² (paper: 15).
    pub k_r: f64,
    /// Obstacle repulsion range d0, m (paper: 200).
    pub d0: f64,
    /// Inter-drone repulsion range, m (fsapio: 40).
    pub d0_drone: f64,
    /// Attraction length L, m: the field is linear within L of the target, conical beyond (fsapio: 50).
    pub attraction_length: f64,
    /// Velocity damping k_v, 1/s (fsapio: 0.9; the spring k_a/L = 0.1 s⁻² is critically
    /// damped at 0.63, so this is slightly over-damped: no overshoot into neighbours).
    pub k_v: f64,
    /// Tangential swirl around obstacles, as a fraction of the repulsion (fsapio: 0.5).
    pub swirl: f64,
    /// Score sensitivity of the repulsion gain α (paper: 0.75).
    pub alpha: f64,
    /// Score sensitivity of the attraction gain β (paper: 0.75).
    pub beta: f64,
}

impl Default for ApfParams {
    fn default() -> Self {
        Self {
            field: ApfField::default(),
            k_a: 5.0,
            k_r: 15.0,
            d0: 200.0,
            d0_drone: 40.0,
            attraction_length: 50.0,
            k_v: 0.9,
            swirl: 0.5,
            alpha: 0.75,
            beta: 0.75,
        }
    }
}

/// The gains applied to one drone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Attraction gain, m/s².
    pub k_a: f64,
    /// Repulsion gain, m/s².
    pub k_r: f64,
    /// Velocity damping, 1/s.
    pub k_v: f64,
}

impl ApfParams {
    /// The fixed gains of plain APF.
    pub fn fixed_gains(&self) -> Gains {
        Gains { k_a: self.k_a, k_r: self.k_r, k_v: self.k_v }
    }

    /// The adaptive gains for safety score `s` ∈ [0, 1] (module docs): the damping
    /// scales with the square root of the attraction so that ζ stays k_v's.
    pub fn adaptive_gains(&self, s: f64) -> Gains {
        let spring = 1.0 - self.beta * s;
        Gains {
            k_a: self.k_a * spring,
            k_r: self.k_r * (1.0 + self.alpha * s),
            k_v: self.k_v * spring.sqrt(),
        }
    }
}

/// Adds an obstacle's push to the acceleration `a`, m/s²: the repulsion `magnitude`
/// along `outward` (the unit normal from the surface to the drone), then, with
/// `swirl` > 0, the swirl term `swirl · magnitude` along ẑ × n̂, signed to turn the
/// drone toward the side its target lies on (`to_target`, from the drone). Both fields
/// (paper and passing) push this way; the two terms are added to `a` one after the
/// other, in this order, so the sum rounds as it always has.
pub fn add_obstacle_push(a: &mut Vector, outward: Vector, magnitude: f64, to_target: &Vector, swirl: f64) {
    *a += outward * magnitude;
    if swirl > 0.0 {
        let tangent = Vector::z().cross(&outward);
        let side = if tangent.dot(to_target) >= 0.0 { 1.0 } else { -1.0 };
        *a += tangent * (side * swirl * magnitude);
    }
}

/// Magnitude of the repulsion at distance `d` for range `d0` and gain `k_r`:
/// `k_r (1/ρ − 1)/ρ²`, ρ = max(d, 0.1 m)/d0; 0 for d ≥ d0.
pub fn repulsion_magnitude(d: f64, d0: f64, k_r: f64) -> f64 {
    if d >= d0 {
        return 0.0;
    }
    let rho = d.max(MIN_DISTANCE) / d0;
    k_r * (1.0 / rho - 1.0) / (rho * rho)
}

/// The repulsive potential `½ k_r d0 (1/ρ − 1)²` (ρ < 1; 0 beyond), whose negative
/// gradient is [`repulsion_magnitude`] along ∇d. In (m/s²)·m.
pub fn repulsion_potential(d: f64, d0: f64, k_r: f64) -> f64 {
    if d >= d0 {
        return 0.0;
    }
    let rho = d.max(MIN_DISTANCE) / d0;
    0.5 * k_r * d0 * (1.0 / rho - 1.0).powi(2)
}

/// Conical-quadratic attraction toward the target: `−k_a e/L` within L, `−k_a ê` beyond.
pub fn attraction(offset_from_target: &Vector, k_a: f64, length: f64) -> Vector {
    let distance = offset_from_target.norm();
    if distance <= length {
        -offset_from_target * (k_a / length)
    } else {
        -offset_from_target * (k_a / distance)
    }
}

/// The attraction potential matching [`attraction`].
pub fn attraction_potential(offset_from_target: &Vector, k_a: f64, length: f64) -> f64 {
    let distance = offset_from_target.norm();
    if distance <= length {
        0.5 * k_a / length * distance * distance
    } else {
        k_a * (distance - 0.5 * length)
    }
}

/// The scenario's limits and asked distances the passing field derives its ranges
/// from (the paper field does not use them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldLimits {
    /// a_max, m/s² (`sim.a_max`).
    pub a_max: f64,
    /// v_max, m/s (`sim.v_max`).
    pub v_max: f64,
    /// The drone–drone separation asked for, m (`metrics.conflict_distance`).
    pub separation: f64,
    /// The drone–obstacle clearance asked for, m (`metrics.obstacle_conflict_distance`).
    pub clearance: f64,
    /// The body radius r_body, m (`metrics.body_radius`).
    pub body_radius: f64,
}

impl Default for FieldLimits {
    /// The default scenario's values.
    fn default() -> Self {
        Self::new(Limits::default(), &Separation::default())
    }
}

impl FieldLimits {
    /// The limits of a scenario's parameters.
    pub fn new(limits: Limits, separation: &Separation) -> Self {
        Self {
            a_max: limits.a_max,
            v_max: limits.v_max,
            separation: separation.conflict_distance,
            clearance: separation.obstacle_conflict_distance,
            body_radius: separation.body_radius,
        }
    }
}

/// Everything the field of drone i depends on.
#[derive(Debug, Clone, Copy)]
pub struct DroneState<'a> {
    /// Index i.
    pub index: usize,
    /// All positions, m.
    pub positions: &'a [Vector],
    /// All velocities, m/s (the passing field's closing speeds).
    pub velocities: &'a [Vector],
    /// All targets, m (the passing field's pair ranges).
    pub targets: &'a [Vector],
    /// All targets' velocities, m/s (the passing field's pair ranges).
    pub target_velocities: &'a [Vector],
    /// The scenario's limits (the passing field's ranges).
    pub limits: FieldLimits,
    /// Every drone's body radius, m (the passing field's pair and obstacle margins;
    /// empty: every drone `limits.body_radius`).
    pub radii: &'a [f64],
    /// Drone i's velocity, m/s.
    pub velocity: Vector,
    /// Drone i's target (slot) position, m.
    pub target: Vector,
    /// The target's velocity, m/s.
    pub target_velocity: Vector,
}

impl DroneState<'_> {
    /// Drone j's body radius r_j, m.
    pub fn radius(&self, j: usize) -> f64 {
        self.radii.get(j).copied().unwrap_or(self.limits.body_radius)
    }
}

/// The paper field's acceleration of one drone (before the a_max clip), m/s².
pub fn paper_acceleration(
    state: &DroneState<'_>,
    neighbours: &[Neighbor],
    obstacles: &ObstacleField,
    params: &ApfParams,
    gains: Gains,
) -> Vector {
    let p = state.positions[state.index];
    let offset = p - state.target;
    let mut a = attraction(&offset, gains.k_a, params.attraction_length);
    a -= (state.velocity - state.target_velocity) * gains.k_v;
    let to_target = state.target - p;
    obstacles.for_each_within(&p, params.d0, |_, proximity| {
        let magnitude = repulsion_magnitude(proximity.clearance, params.d0, gains.k_r);
        add_obstacle_push(&mut a, proximity.outward, magnitude, &to_target, params.swirl);
    });
    let d0 = params.d0_drone;
    for nb in neighbours {
        if nb.distance_squared >= d0 * d0 {
            continue;
        }
        let d = nb.distance_squared.sqrt();
        if d > 0.0 {
            let away = (p - state.positions[nb.index]) / d;
            let magnitude = repulsion_magnitude(d, d0, gains.k_r);
            a += away * magnitude;
            if params.swirl > 0.0 {
                // Fixed handedness for drone pairs: both turn the same way around each
                // other (ẑ × n̂ for i, and its opposite for j), which breaks the
                // symmetric head-on deadlock.
                a += Vector::z().cross(&away) * (params.swirl * magnitude);
            }
        }
    }
    a
}

/// The total potential of drone i in the paper field (attraction + obstacle and
/// neighbour repulsion; no damping or swirl), whose negative gradient in p_i is the
/// conservative part of [`paper_acceleration`]. Used to test the field by finite differences.
pub fn apf_potential(
    state: &DroneState<'_>,
    obstacles: &ObstacleField,
    params: &ApfParams,
    gains: Gains,
) -> f64 {
    let p = state.positions[state.index];
    let mut u = attraction_potential(&(p - state.target), gains.k_a, params.attraction_length);
    for obstacle in obstacles.obstacles() {
        u += repulsion_potential(obstacle.proximity(&p).clearance, params.d0, gains.k_r);
    }
    for (j, q) in state.positions.iter().enumerate() {
        if j != state.index {
            u += repulsion_potential((p - q).norm(), params.d0_drone, gains.k_r);
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_adaptive_damping_keeps_the_attraction_s_damping_ratio() {
        let params = ApfParams::default();
        let ratio = |g: Gains| g.k_v / (2.0 * (g.k_a / params.attraction_length).sqrt());
        let fixed = ratio(params.fixed_gains());
        for s in [0.0, 0.1, 0.5, 0.9, 1.0] {
            let got = ratio(params.adaptive_gains(s));
            assert!((got - fixed).abs() < 1e-12 * fixed, "s = {s}: ζ {got} against {fixed}");
        }
    }
}
