//! The filter as a stage of the simulation step: after the controller (or the user's
//! commands), before the a_max clip, which the filtered command already respects.
//!
//! Which partners each drone constrains against: every drone within
//! [`FilterParams::neighbor_range`] ([`partner_range`] of the state), read from lists
//! that hold every pair within that range — lists the step already has (the
//! simulator's, when they reach that far and no cap cut them) or lists of its own —
//! never from capped lists, so the indicators' `safety.max_neighbors` does not hide a
//! closing drone from the filter. The range covers the braking distance at the largest
//! closing speed the swarm can reach during the step, so a pair outside it has h > 0
//! and would not constrain anything.
//!
//! # The world of docs/method.md §7
//! [`StepFilter::apply_in_world`] takes what the filter knows beyond the true state
//! ([`FilterWorld`]); with nothing beyond it (and no planar flight or actuator lag) it
//! is [`StepFilter::apply`], bit for bit. Otherwise, per drone i:
//!
//! - a drone that does not cooperate is not filtered (its command stays; it is not
//!   counted among the filtered drone-steps); a cooperative drone treats it as a partner
//!   that does not brake (αⱼ = 0): i's share of the pair is 1 and the pair's braking
//!   budget is αᵢ alone;
//! - the states are the beliefs of [`crate::world::perception`]: i's own estimate, and
//!   for each partner its latest received state extrapolated (a partner none of whose
//!   messages arrived is not seen); partners are within the partner range *and* the
//!   perception radius R (nothing beyond R is known);
//! - with an actuator lag τ_a both states are predicted τ_a ahead (i with its delivered
//!   acceleration, the partner at constant velocity: the predictor for an input delay of
//!   Jankovic, "Control barrier functions for constrained control of linear systems
//!   with input delay", ACC 2018, for the lag's equivalent delay τ_a, which a first-order
//!   lag's response never trails);
//! - each pair and surface carries the margins of [`super::robust`] for the age of its
//!   information;
//! - in planar flight the pair barrier is the horizontal one: with the altitudes fixed
//!   (Δz constant), d ≥ D_s is the horizontal distance ≥ √(D_s² − Δz²), and a pair with
//!   |Δz| ≥ D_s cannot come closer than D_s; a surface's outward normal is replaced by
//!   its horizontal direction (a surface above or below the drone's level, whose normal
//!   has no horizontal part, cannot be approached in the plane and is left out); the
//!   command is horizontal, and so is the QP's answer (the least-violation point's
//!   vertical part, free when every normal is horizontal, is dropped).

use super::drone::{filter_drone, DroneLimits, Partner, Surface};
use super::robust::{Margins, Uncertainty, BUDGET_FLOOR};
use super::solver::{HalfSpace, Scratch};
use crate::math::Vector;
use crate::parallel::Parallelism;
use crate::world::dynamics::{horizontal, SimParams};
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use crate::world::perception::{Belief, Perception};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Parameters of the safety filter (`filter.*`, docs/method.md §4b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterParams {
    /// Filter every controller's command (default false: the paper's controllers as
    /// they are; the `cbf` controller filters whatever this says).
    pub cbf: bool,
    /// D_s = rᵢ + rⱼ + margin, m. Default 2 m, one diameter of the default body
    /// (`metrics.body_radius` = 1 m): for drones of that size D_s = 4 m = 4 r_body, the
    /// closest the passing field (docs/method.md §3) holds two drones parked at their
    /// goals, so the filter never holds apart two drones the field lets park, and for
    /// larger bodies it keeps 2 m between their surfaces. The
    /// conflict distance (`metrics.conflict_distance`, 15 m) is the field's to keep; the
    /// filter guarantees that no two bodies come within 2 m. With 13 m (D_s = 15 m for
    /// 1 m bodies, the earlier default) every pair of goals closer than rᵢ + rⱼ + 13 m
    /// was unreachable with the filter on — in most dense cases with bodies of 2–8 m
    /// (benchmarks/FSA_VALUE.md) — and the drones parked short without a word; such
    /// pairs are now reported (`filter_unreachable_goals`, [`crate::filter::goals`]).
    pub margin: f64,
    /// D_o = rᵢ + obstacle_margin, m. Default 9 m: the default
    /// `metrics.obstacle_conflict_distance` (10 m) for 1 m bodies.
    pub obstacle_margin: f64,
    /// γ of the class-K term γh³ (s/m², default 1): how fast h may decay toward 0.
    /// Larger lets drones approach the separation faster.
    pub gamma: f64,
    /// Braking budget as a fraction of a_max, in (0, 1/2] (default 1/3): the barrier
    /// assumes each drone brakes with α = braking · a_max for the pair, so a drone
    /// facing several closing partners (two from opposite sides, say) still has the
    /// acceleration to meet all of them; with α = a_max such a drone's QP is infeasible.
    pub braking: f64,
    /// Partner range, m; 0 (default) derives it: see [`Self::neighbor_range`].
    pub range: f64,
}

impl Default for FilterParams {
    fn default() -> Self {
        Self { cbf: false, margin: 2.0, obstacle_margin: 9.0, gamma: 1.0, braking: 1.0 / 3.0, range: 0.0 }
    }
}

impl FilterParams {
    /// The braking budget α = braking · a_max, m/s².
    pub fn alpha(&self, sim: &SimParams) -> f64 {
        self.braking * sim.a_max
    }

    /// The drone-partner range, m: `range` when > 0, else
    /// `2 r_max + margin + v_c²/(2·2α) + v_c Δt` with v_c = 2 (u + a_max Δt) the
    /// largest closing speed possible during this step, u the swarm's fastest speed
    /// now (≤ v_max) — D_s plus the pair's braking distance at that speed plus one
    /// step of travel. A pair farther apart has h ≥ sqrt(v_c² + 2A v_c Δt) − v_c > 0
    /// through the step whatever the velocities, so its constraint cannot bind.
    pub fn neighbor_range(&self, max_radius: f64, fastest: f64, sim: &SimParams) -> f64 {
        if self.range > 0.0 {
            return self.range;
        }
        let closing = 2.0 * (fastest.min(sim.v_max) + sim.a_max * sim.dt);
        2.0 * max_radius + self.margin + closing * closing / (4.0 * self.alpha(sim)) + closing * sim.dt
    }

    /// The drone-surface range, m: `r_max + obstacle_margin + u_c²/(2α) + u_c Δt` with
    /// u_c = u + a_max Δt (`range` when > 0).
    pub fn obstacle_range(&self, max_radius: f64, fastest: f64, sim: &SimParams) -> f64 {
        if self.range > 0.0 {
            return self.range;
        }
        let closing = fastest.min(sim.v_max) + sim.a_max * sim.dt;
        max_radius + self.obstacle_margin + closing * closing / (2.0 * self.alpha(sim)) + closing * sim.dt
    }
}

/// The drone-partner range of a state: [`FilterParams::neighbor_range`] for the
/// largest body radius of `radii` (m) and the fastest speed of `velocities` (m/s).
pub fn partner_range(velocities: &[Vector], radii: &[f64], params: &FilterParams, sim: &SimParams) -> f64 {
    let max_radius = radii.iter().copied().fold(0.0, f64::max);
    let fastest = velocities.iter().map(Vector::norm).fold(0.0, f64::max);
    params.neighbor_range(max_radius, fastest, sim)
}

/// The probability per pair and step with which a partner's information may be older
/// than the age the partner range is sized for (docs/method.md §7): its constraint could
/// then bind beyond the range.
pub const RANGE_AGE_EXCEEDED: f64 = 1e-6;

/// What the safety filter knows of the world beyond the true state (docs/method.md §7;
/// the module docs say how it is used). [`FilterWorld::IDEAL`]: nothing beyond it.
#[derive(Debug, Clone, Copy)]
pub struct FilterWorld<'a> {
    /// The drones' beliefs; `None`: every drone knows the true state.
    pub perception: Option<&'a Perception>,
    /// Whether each drone cooperates (empty: every drone does).
    pub cooperative: &'a [bool],
    /// Each drone's delivered acceleration, m/s² (the actuator's state; empty without a
    /// lag).
    pub delivered: &'a [Vector],
    /// The perception radius R, m: with beliefs, no partner beyond it is known.
    pub perception_radius: f64,
    /// The bounds the margins are derived from.
    pub uncertainty: Uncertainty,
    /// Beliefs already drawn for the lists the step shares (`shared` of
    /// [`StepFilter::apply_in_world`]): every drone's own, and one per entry of those
    /// lists (`None`: unseen) — the same [`Perception`]'s, drawn once for the controller
    /// and the filter. `None`: the filter draws its own.
    pub known: Option<(&'a [Belief], &'a [Option<Belief>])>,
}

impl FilterWorld<'_> {
    /// Nothing beyond the true state: [`StepFilter::apply`].
    pub const IDEAL: FilterWorld<'static> = FilterWorld {
        perception: None,
        cooperative: &[],
        delivered: &[],
        perception_radius: f64::INFINITY,
        uncertainty: Uncertainty {
            position_noise: 0.0,
            velocity_noise: 0.0,
            lag: 0.0,
            a_max: 0.0,
            drone_disturbance: 0.0,
            pair_disturbance: 0.0,
        },
        known: None,
    };

    /// Whether drone `i` cooperates.
    pub fn cooperates(&self, i: usize) -> bool {
        self.cooperative.get(i).copied().unwrap_or(true)
    }

    /// True when the filter knows the true state and every drone cooperates.
    pub fn is_ideal(&self) -> bool {
        self.perception.is_none() && self.cooperative.iter().all(|&c| c) && self.uncertainty.is_none()
    }

    /// The age of the partners' information the partner range is sized for, s
    /// ([`Perception::age_bound`]: exceeded with probability at most
    /// [`RANGE_AGE_EXCEEDED`] per pair and step), 0 with perfect information.
    fn range_age(&self) -> f64 {
        self.perception.map_or(0.0, |p| p.age_bound(RANGE_AGE_EXCEEDED))
    }

    /// The smallest braking budget of a pair, m/s²: 2α, or α with a drone that does not
    /// cooperate, less the pair's disturbance bound (with the floor of [`super::robust`]).
    fn pair_budget(&self, alpha: f64) -> f64 {
        let budget = if self.cooperative.iter().all(|&c| c) { 2.0 * alpha } else { alpha };
        (budget - self.uncertainty.pair_disturbance).max(BUDGET_FLOOR * budget)
    }
}

/// The drone-partner range of a state in `world`: [`partner_range`] when the world is
/// ideal and the integrator plain; else D_s plus the widest pair margin, plus the
/// braking distance at the largest closing speed (widened by the speed margin) with
/// the smallest pair budget, plus the travel over a step and the lag — and at most the
/// perception radius R when the drones perceive (`filter.range` > 0 replaces the
/// derived range, R still bounding it).
pub fn partner_range_in(
    velocities: &[Vector],
    radii: &[f64],
    params: &FilterParams,
    sim: &SimParams,
    world: &FilterWorld<'_>,
) -> f64 {
    if world.is_ideal() && sim.actuator_lag == 0.0 {
        return partner_range(velocities, radii, params, sim);
    }
    let reach = if params.range > 0.0 {
        params.range
    } else {
        let max_radius = radii.iter().copied().fold(0.0, f64::max);
        let fastest = velocities.iter().map(Vector::norm).fold(0.0, f64::max);
        let margins = world.uncertainty.pair(world.range_age());
        let closing = 2.0 * (fastest.min(sim.v_max) + sim.a_max * sim.dt) + margins.closing;
        let budget = world.pair_budget(params.alpha(sim));
        2.0 * max_radius
            + params.margin
            + margins.position
            + closing * closing / (2.0 * budget)
            + closing * (sim.dt + sim.actuator_lag)
    };
    if world.perception.is_some() {
        reach.min(world.perception_radius)
    } else {
        reach
    }
}

/// The drone-surface range in `world` ([`partner_range_in`]'s counterpart).
fn obstacle_range_in(
    max_radius: f64,
    fastest: f64,
    params: &FilterParams,
    sim: &SimParams,
    world: &FilterWorld<'_>,
) -> f64 {
    if params.range > 0.0 {
        return params.range;
    }
    let margins = world.uncertainty.surface();
    let alpha = params.alpha(sim);
    let budget = (alpha - margins.disturbance).max(BUDGET_FLOOR * alpha);
    let closing = fastest.min(sim.v_max) + sim.a_max * sim.dt + margins.closing;
    max_radius
        + params.obstacle_margin
        + margins.position
        + closing * closing / (2.0 * budget)
        + closing * (sim.dt + sim.actuator_lag)
}

/// The state (`p`, `v`) predicted `lag` s ahead under the acceleration `a` (m/s²).
fn ahead(p: Vector, v: Vector, a: Vector, lag: f64) -> (Vector, Vector) {
    if lag > 0.0 {
        (p + v * lag + a * (0.5 * lag * lag), v + a * lag)
    } else {
        (p, v)
    }
}

/// Per drone-step flags.
const ACTIVE: u8 = 1;
const INFEASIBLE: u8 = 2;
const INSIDE: u8 = 4;

/// The filter stage of a simulation: its neighbour lists, per-drone flags of the last
/// filtered step, and counts over the run.
#[derive(Debug, Clone, Default)]
pub struct StepFilter {
    neighbors: NeighborLists,
    flags: Vec<u8>,
    drone_steps: u64,
    active: u64,
    infeasible: u64,
    inside: u64,
}

impl StepFilter {
    /// Filters `accelerations` (the commands, in place) at the state (`positions`,
    /// `velocities`), drone i with body radius `radii[i]`. The partners are read from
    /// `shared` when those lists are [`NeighborLists::complete_within`] the partner
    /// range (lists of this state, e.g. the simulator's), else from lists of the
    /// filter's own: the same partners in the same order either way.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        positions: &[Vector],
        velocities: &[Vector],
        radii: &[f64],
        field: &ObstacleField,
        params: &FilterParams,
        sim: &SimParams,
        accelerations: &mut [Vector],
        shared: Option<&NeighborLists>,
    ) {
        let n = positions.len();
        let max_radius = radii.iter().copied().fold(0.0, f64::max);
        let fastest = velocities.iter().map(Vector::norm).fold(0.0, f64::max);
        let range = partner_range(velocities, radii, params, sim);
        let neighbors = match shared {
            Some(lists) if lists.complete_within(range) => lists,
            _ => {
                self.neighbors.rebuild(positions, range, None);
                &self.neighbors
            }
        };
        let range_squared = range * range;
        let obstacle_range = params.obstacle_range(max_radius, fastest, sim);
        let limits = DroneLimits { braking: params.alpha(sim), a_max: sim.a_max, gamma: params.gamma };
        self.flags.resize(n, 0);
        let per_drone = |buffers: &mut (Vec<HalfSpace>, Scratch),
                         (i, (a, flag)): (usize, (&mut Vector, &mut u8))| {
            let p = positions[i];
            let within = neighbors.of(i).iter().filter(|nb| nb.distance_squared <= range_squared);
            let partners = within.map(|nb| Partner {
                position: positions[nb.index],
                velocity: velocities[nb.index],
                separation: radii[i] + radii[nb.index] + params.margin,
                braking: limits.braking,
                margins: Margins::NONE,
            });
            let mut surfaces = Vec::new();
            field.for_each_within(&p, obstacle_range, |_, proximity| {
                surfaces.push(Surface {
                    clearance: proximity.clearance,
                    outward: proximity.outward,
                    separation: radii[i] + params.obstacle_margin,
                    margins: Margins::NONE,
                })
            });
            let (constraints, scratch) = buffers;
            let out = filter_drone(p, velocities[i], *a, partners, surfaces, &limits, constraints, scratch);
            *a = out.acceleration;
            *flag = if out.changed { ACTIVE } else { 0 }
                | if out.feasible { 0 } else { INFEASIBLE }
                | if out.inside > 0 { INSIDE } else { 0 };
        };
        let init = || (Vec::new(), Scratch::default());
        let drones = accelerations.par_iter_mut().zip(self.flags.par_iter_mut()).enumerate();
        Parallelism::of_swarm(n).for_each_init(drones, init, per_drone);
        self.drone_steps += n as u64;
        let count = |bit: u8| self.flags.iter().filter(|&&f| f & bit != 0).count() as u64;
        self.active += count(ACTIVE);
        self.infeasible += count(INFEASIBLE);
        self.inside += count(INSIDE);
    }

    /// [`Self::apply`] in `world` (the module docs): exactly [`Self::apply`] when the
    /// world is ideal and the integrator plain.
    #[allow(clippy::too_many_arguments)]
    pub fn apply_in_world(
        &mut self,
        positions: &[Vector],
        velocities: &[Vector],
        radii: &[f64],
        field: &ObstacleField,
        params: &FilterParams,
        sim: &SimParams,
        accelerations: &mut [Vector],
        shared: Option<&NeighborLists>,
        world: &FilterWorld<'_>,
    ) {
        if world.is_ideal() && sim.is_plain() {
            return self.apply(positions, velocities, radii, field, params, sim, accelerations, shared);
        }
        let n = positions.len();
        let max_radius = radii.iter().copied().fold(0.0, f64::max);
        let fastest = velocities.iter().map(Vector::norm).fold(0.0, f64::max);
        let range = partner_range_in(velocities, radii, params, sim, world);
        let (neighbors, known) = match shared {
            Some(lists) if lists.complete_within(range) => (lists, world.known),
            _ => {
                self.neighbors.rebuild(positions, range, None);
                (&self.neighbors, None)
            }
        };
        let range_squared = range * range;
        let obstacle_range = obstacle_range_in(max_radius, fastest, params, sim, world);
        let alpha = params.alpha(sim);
        let limits = DroneLimits { braking: alpha, a_max: sim.a_max, gamma: params.gamma };
        let (lag, planar) = (sim.actuator_lag, sim.planar);
        // The beliefs: drawn once with the controller's when known, else drawn here
        // (the same pure function of the perception either way).
        let own_belief = |i: usize| match (known, world.perception) {
            (Some((own, _)), _) => own[i],
            (None, Some(perception)) => perception.own(i, positions[i], velocities[i]),
            (None, None) => Belief { position: positions[i], velocity: velocities[i], age: 0.0 },
        };
        let belief_of = |i: usize, j: usize, entry: usize| -> Option<Belief> {
            match (known, world.perception) {
                (Some((_, beliefs)), _) => beliefs[entry],
                (None, Some(perception)) => perception.observe(i, j, positions[j], velocities[j]),
                (None, None) => Some(Belief { position: positions[j], velocity: velocities[j], age: 0.0 }),
            }
        };
        self.flags.resize(n, 0);
        let per_drone = |buffers: &mut (Vec<HalfSpace>, Scratch),
                         (i, (a, flag)): (usize, (&mut Vector, &mut u8))| {
            if !world.cooperates(i) {
                *flag = 0;
                return;
            }
            let own = own_belief(i);
            let delivered = world.delivered.get(i).copied().unwrap_or_else(Vector::zeros);
            let (p, v) = ahead(own.position, own.velocity, delivered, lag);
            let first = neighbors.entry_range(i).start;
            let within =
                neighbors.of(i).iter().enumerate().filter(|(_, nb)| nb.distance_squared <= range_squared);
            let partners = within.filter_map(|(k, nb)| {
                let j = nb.index;
                let seen = belief_of(i, j, first + k)?;
                let (mut q, mut w) = ahead(seen.position, seen.velocity, Vector::zeros(), lag);
                let mut separation = radii[i] + radii[j] + params.margin;
                if planar {
                    let dz = p.z - q.z;
                    if dz.abs() >= separation {
                        return None;
                    }
                    separation = (separation * separation - dz * dz).sqrt();
                    (q.z, w) = (p.z, horizontal(w));
                }
                let braking = if world.cooperates(j) { alpha } else { 0.0 };
                let margins = world.uncertainty.pair(seen.age);
                Some(Partner { position: q, velocity: w, separation, braking, margins })
            });
            let mut surfaces = Vec::new();
            let surface_margins = world.uncertainty.surface();
            field.for_each_within(&p, obstacle_range, |_, proximity| {
                let outward = if planar {
                    let flat = horizontal(proximity.outward);
                    let length = flat.norm();
                    if length < 1e-9 {
                        return;
                    }
                    flat / length
                } else {
                    proximity.outward
                };
                surfaces.push(Surface {
                    clearance: proximity.clearance,
                    outward,
                    separation: radii[i] + params.obstacle_margin,
                    margins: surface_margins,
                })
            });
            let (constraints, scratch) = buffers;
            let out = filter_drone(p, v, *a, partners, surfaces, &limits, constraints, scratch);
            *a = if planar { horizontal(out.acceleration) } else { out.acceleration };
            *flag = if out.changed { ACTIVE } else { 0 }
                | if out.feasible { 0 } else { INFEASIBLE }
                | if out.inside > 0 { INSIDE } else { 0 };
        };
        let init = || (Vec::new(), Scratch::default());
        let drones = accelerations.par_iter_mut().zip(self.flags.par_iter_mut()).enumerate();
        Parallelism::of_swarm(n).for_each_init(drones, init, per_drone);
        let filtered = (0..n).filter(|&i| world.cooperates(i)).count();
        self.drone_steps += filtered as u64;
        let count = |bit: u8| self.flags.iter().filter(|&&f| f & bit != 0).count() as u64;
        self.active += count(ACTIVE);
        self.infeasible += count(INFEASIBLE);
        self.inside += count(INSIDE);
    }

    /// Per drone: whether the last filtered step changed its command (empty before).
    pub fn active(&self) -> Vec<bool> {
        self.flags.iter().map(|&f| f & ACTIVE != 0).collect()
    }

    /// Whether any step was filtered.
    pub fn used(&self) -> bool {
        self.drone_steps > 0
    }

    /// Adds `filter_active` (share of filtered drone-steps whose command changed),
    /// `filter_infeasible` (share solved by the least-violation fallback) and
    /// `filter_inside` (share with a partner or surface inside its separation) to
    /// `metrics`, when any step was filtered (a run without the filter has none of the
    /// three, so its metrics are those of a build without the filter).
    pub fn add_metrics(&self, metrics: &mut BTreeMap<String, f64>) {
        if !self.used() {
            return;
        }
        let total = self.drone_steps as f64;
        metrics.insert("filter_active".into(), self.active as f64 / total);
        metrics.insert("filter_infeasible".into(), self.infeasible as f64 / total);
        metrics.insert("filter_inside".into(), self.inside as f64 / total);
    }
}

/// The safety filter's carried-over state (part of a saved simulation state): per-drone flags of its last step (empty
/// before the first) and its counts of drone-steps filtered, changed, infeasible and
/// inside.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FilterState {
    /// Per-drone flag bits of the last filtered step.
    pub flags: Vec<u8>,
    /// Drone-steps filtered, changed, infeasible, inside.
    pub counters: [u64; 4],
}

impl StepFilter {
    /// The state carried from step to step (a simulation saves it with its state): the
    /// per-drone flags of the last step and the counters; the partner lists are rebuilt
    /// every step.
    pub(crate) fn carried(&self) -> FilterState {
        FilterState {
            flags: self.flags.clone(),
            counters: [self.drone_steps, self.active, self.infeasible, self.inside],
        }
    }

    /// Puts back what [`Self::carried`] returned.
    pub(crate) fn restore_carried(&mut self, state: &FilterState) {
        self.flags.clone_from(&state.flags);
        [self.drone_steps, self.active, self.infeasible, self.inside] = state.counters;
    }
}
