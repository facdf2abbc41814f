//! The look-ahead cost of the optimiser-based controllers (docs/method.md §4).
//!
//! `f_i(a)` is drone i's safety score, in the scenario's frozen frame, at the state it
//! would reach after applying the acceleration `a` for a horizon H (default 1 s; one
//! 0.05 s step moves a drone ~1 cm and gives no signal):
//!
//! ```text
//! a ← a·min(1, a_max/|a|),  v' = clip(v + a H, v_max),  p' = p + ½ (v + v') H
//! ```
//!
//! (constant acceleration, the speed clip applied at the end of the horizon), with
//! every neighbour extrapolated at constant velocity (`p_j' = p_j + v_j H`) and the
//! obstacle columns taken at p'. The indicator row is computed exactly as in
//! [`crate::safety::indicators`] over the predicted local neighbourhood: the drones in i's
//! current neighbour list (within R now), of which those within R of p' count.
//!
//! Approximations, documented: a drone that enters the perception radius during the
//! horizon (at most 2 v_max H = 30 m beyond R = 300 m) is ignored; with a neighbour
//! cap, the cap is applied to the predicted neighbourhood and "h ∈ N_j" is evaluated
//! among i's predicted neighbours only. A [`crate::control::snapshot::Snapshot`]
//! evaluates this cost outside a simulation.

mod conflict;
mod row;

use crate::control::controller::StepContext;
use crate::control::safe_set::{violation, INSIDE_TOLERANCE};
use crate::filter::HalfSpace;
use crate::math::{clip_norm, Vector};
use crate::safety::closest_approach::{obstacle_closest_approach, ColumnSet};
use crate::safety::indicators::drone_row;
use crate::safety::model::SafetyModel;
use crate::safety::obstacle_indicators::obstacle_row;
use crate::safety::score_scale::apply_knots;
use crate::world::neighbors::{Neighbor, NeighborLists};
use conflict::{ConflictCandidates, EndState};
use row::{closest_approach_column, PredictedNeighbours};

/// The eight drone–drone columns of an indicator row.
const INDICATOR_COLUMNS: usize = crate::safety::indicators::INDICATOR_NAMES.len();

/// The cost f_i(a) of one drone at one step, ready to be evaluated many times.
#[derive(Debug, Clone)]
pub struct LookAhead<'a> {
    ctx: &'a StepContext<'a>,
    index: usize,
    horizon: f64,
    /// Predicted positions: [p_i' (filled per evaluation), neighbours' ...].
    positions: Vec<Vector>,
    velocities: Vec<Vector>,
    /// The neighbours' predicted states as coordinate arrays, and the per-neighbour
    /// quantities of the last candidate ([`row`]).
    hood: PredictedNeighbours,
    /// |q_j − p_i| now, m, of every local neighbour k ≥ 1 (at k − 1), for
    /// [`Self::collision_candidates`].
    current_distance: Vec<f64>,
    row: Vec<f64>,
    scratch: Vec<f64>,
    /// Without a neighbour cap: the predicted neighbours' lists among themselves
    /// (local indices, sorted), which do not depend on drone i's acceleration, and a
    /// buffer for i's own list. With a cap every evaluation rebuilds all lists.
    fixed_lists: Option<NeighborLists>,
    /// With the fixed lists: |N_j| of every local neighbour j among the others (index
    /// 0, drone i, unused), and a buffer for |N_j ∩ N_i'| ([`Self::predicted_row`]).
    degrees: Vec<u32>,
    own_degrees: Vec<u32>,
    own: Vec<Neighbor>,
    kind: CostKind,
    progress_weight: f64,
    /// T_c ≥ H: how far ahead the collision term looks (the drone coasts at v' after H).
    conflict_horizon: f64,
    /// The local indices k ≥ 1 of the neighbours that can come within the widened
    /// conflict distance over T_c ([`Self::collision_candidates`]).
    candidates: Vec<usize>,
    /// The candidates' vectors for the collision term's lanes ([`conflict`]).
    conflicts: ConflictCandidates,
    /// q of the APF command, above which progress may not buy risk
    /// ([`Self::with_risk_ceiling`]); none: no guard.
    risk_ceiling: Option<f64>,
    /// The safety filter's half-spaces for drone i ([`Self::with_safe_set`]); empty: no
    /// filter term.
    safe_set: Vec<HalfSpace>,
}

/// Which look-ahead cost the optimiser minimises (`optimiser.cost`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CostKind {
    /// The repaired cost (docs/method.md §4 "Repairs", [`LookAhead::ranked_cost`]): a smoothly
    /// squashed unclipped score, a progress term and a dominating collision term.
    #[default]
    Ranked,
    /// The paper's literal cost: the predicted score clipped to [0, 1] ([`LookAhead::score`]).
    Score,
}

crate::error::named_choice!(CostKind, "optimiser.cost", { Ranked => "ranked", Score => "score" });

/// The offset of the collision term: every predicted collision costs at least this,
/// more than any collision-free direction can cost (< 1 + progress weight ≤ 2). With a
/// risk ceiling ([`LookAhead::with_risk_ceiling`]) the offset grows by 1 + w_p, the most
/// the guard can add ([`LookAhead::collision_offset`]).
pub const COLLISION_OFFSET: f64 = 2.0;

/// The frame's score of `raw` without the clip to [0, 1]: inside the frame's fitted
/// range (its score map's knots, or [score_min, score_max]) the score the zones see
/// ([`SafetyModel::normalise`]), continued linearly beyond, so that the ranked cost's
/// score term and the zones share one scale.
///
/// * A frame with a score map (the calibrated frames, `safety.calibration`): inside
///   the knots the map itself, `map(raw)`; beyond the end knots the end score plus
///   the map's mean slope σ = (score_last − score_first)/(raw_last − raw_first) times
///   the distance past the knot (the map's end segments may be flat: a flat
///   continuation would make the cost blind outside the fitted range, the reason the
///   cost is unclipped at all). A map with σ = 0 (one score everywhere) continues with
///   the min–max slope 1/(score_max − score_min), or gives the constant score.
/// * A min–max frame: `(raw − score_min)/(score_max − score_min)`, 0 for a degenerate
///   range (as [`SafetyModel::normalise`]).
///
/// Inside the map a flat segment stays flat: the zones cannot tell those raws apart
/// either, and the cost then ranks by its other terms.
pub fn unclipped_normalise(model: &SafetyModel, raw: f64) -> f64 {
    let range = model.score_max - model.score_min;
    let scale = model.score_max.abs().max(model.score_min.abs()).max(1.0);
    let min_max_slope = if range <= 1e-12 * scale { 0.0 } else { 1.0 / range };
    let knots = &model.score_map;
    if knots.is_empty() {
        return (raw - model.score_min) * min_max_slope;
    }
    let ([raw_first, score_first], [raw_last, score_last]) = (knots[0], knots[knots.len() - 1]);
    let mean_slope =
        if raw_last > raw_first { (score_last - score_first) / (raw_last - raw_first) } else { 0.0 };
    let slope = if mean_slope > 0.0 { mean_slope } else { min_max_slope };
    if raw < raw_first {
        score_first - (raw_first - raw) * slope
    } else if raw > raw_last {
        score_last + (raw - raw_last) * slope
    } else {
        apply_knots(knots, raw)
    }
}

impl<'a> LookAhead<'a> {
    /// The look-ahead of drone `index` over `horizon` seconds.
    pub fn new(ctx: &'a StepContext<'a>, index: usize, horizon: f64) -> Self {
        let mut positions = vec![ctx.positions[index]];
        let mut velocities = vec![ctx.velocities[index]];
        for nb in ctx.neighbors.of(index) {
            let j = nb.index;
            positions.push(ctx.positions[j] + ctx.velocities[j] * horizon);
            velocities.push(ctx.velocities[j]);
        }
        let m = ctx.model.n_features;
        let params = ctx.indicator_params;
        // Local index 0 is drone i; far away while the neighbours' lists are built so
        // that no list contains it (barrat_clustering_of never reads it there anyway).
        let fixed_lists = params.max_neighbors.is_none().then(|| {
            let mut others = positions.clone();
            others[0] = Vector::repeat(f64::MAX);
            NeighborLists::brute_force(&others, params.perception_radius, None)
        });
        let degrees: Vec<u32> = match &fixed_lists {
            Some(fixed) => {
                (0..positions.len()).map(|j| if j == 0 { 0 } else { fixed.of(j).len() as u32 }).collect()
            }
            None => Vec::new(),
        };
        let own = Vec::with_capacity(positions.len());
        let mut hood = PredictedNeighbours::new(&positions, &velocities);
        if fixed_lists.is_some() {
            hood.set_degrees(&degrees);
        }
        let p0 = ctx.positions[index];
        let current_distance =
            ctx.neighbors.of(index).iter().map(|nb| (ctx.positions[nb.index] - p0).norm()).collect();
        let mut look = Self {
            ctx,
            index,
            horizon,
            positions,
            velocities,
            hood,
            current_distance,
            row: vec![0.0; m],
            scratch: vec![0.0; m],
            fixed_lists,
            own_degrees: degrees.clone(),
            degrees,
            own,
            kind: CostKind::Score,
            progress_weight: 0.0,
            conflict_horizon: horizon,
            candidates: Vec::new(),
            conflicts: ConflictCandidates::default(),
            risk_ceiling: None,
            safe_set: Vec::new(),
        };
        look.set_collision_candidates();
        look
    }

    /// The neighbours [`Self::collision_term`] must check: over [0, T_c] drone i stays
    /// within max(|v_i|, v_max) T_c of p_i (every point of its chord and coast is a
    /// convex combination of points within that ball) and neighbour j within |v_j| T_c
    /// of p_j, so a neighbour with |p_j − p_i| ≥ D + b + (max(|v_i|, v_max) + |v_j|) T_c
    /// cannot come closer than D + b and adds nothing. Skipping it changes no result;
    /// in a crowd it skips most of the list.
    fn collision_candidates(&self) -> Vec<usize> {
        let own_reach = self.ctx.velocities[self.index].norm().max(self.ctx.limits.v_max);
        let d_conf = self.ctx.separation.conflict_distance + self.chord_bend();
        (1..=self.current_distance.len())
            .filter(|&k| {
                let reach = (own_reach + self.velocities[k].norm()) * self.conflict_horizon;
                // 1 µm of slack: a neighbour at the bound to rounding stays checked.
                self.current_distance[k - 1] < d_conf + reach + 1e-6
            })
            .collect()
    }

    /// [`Self::collision_candidates`] and their vectors for the collision term's lanes.
    fn set_collision_candidates(&mut self) {
        self.candidates = self.collision_candidates();
        let (p0, list) = (self.ctx.positions[self.index], self.ctx.neighbors.of(self.index));
        self.conflicts = ConflictCandidates::new(self.candidates.iter().map(|&k| {
            let q0 = self.ctx.positions[list[k - 1].index];
            let q1 = self.positions[k];
            (q0 - p0, q1 - q0, q1, self.velocities[k])
        }));
    }

    /// The same look-ahead whose ranked cost charges a direction predicted riskier than
    /// `ceiling` (its q above it) the most progress can earn, w_p, plus the excess:
    /// `f = q + w_p g + C + [q > q̄] (w_p + q − q̄)`. With q̄ = q(a^APF) (what
    /// [`crate::control::refined::optimise_direction`] sets), a direction riskier than
    /// the field's command can only win by lowering the collision term C, never by
    /// progress: f(u) − f(a^APF) ≥ (q_u − q̄) + (C_u − C_APF) since w_p (g_u − g_APF) ≥ −w_p.
    ///
    /// Why: with progress alone (w_p = 0.5), the optimiser traded risk for progress and
    /// met conflicts the field avoids; the guard keeps it from choosing a riskier
    /// command than the field's for a gain in progress alone (measurements:
    /// `benchmarks/DESIGN_CHOICES.md`).
    pub fn with_risk_ceiling(mut self, ceiling: f64) -> Self {
        self.risk_ceiling = Some(ceiling);
        self
    }

    /// The same look-ahead whose ranked cost charges a command the safety filter would
    /// change (docs/method.md §4b; [`crate::control::safe_set`]): with `constraints` the
    /// filter's half-spaces `nₖᵀ a ≤ bₖ` for drone i and v = max_k (n̂ₖᵀ a − b̂ₖ) the
    /// largest violation by the command clipped to a_max (m/s²),
    ///
    /// ```text
    /// F = 0 for v ≤ 1e-9,   else c₀ + v/a_max          (c₀ = Self::collision_offset)
    /// ```
    ///
    /// added to the ranked cost: every command the filter would change ranks below every
    /// command it would pass unchanged (and free of predicted conflict), and among the
    /// ones it would change, the nearer to its safe set the better. Why: a direction
    /// the filter changes is not the direction the optimiser chose; planning inside the
    /// filter's set makes the two agree, so the filter has the last word without having
    /// to overrule the plan. The paper's score cost (`optimiser.cost = "score"`) has no
    /// such term.
    pub fn with_safe_set(mut self, constraints: Vec<HalfSpace>) -> Self {
        self.safe_set = constraints;
        self
    }

    /// The safety filter's command for `a` (the QP of [`crate::filter::solver`] on the
    /// safe set) when `a` lies outside the safe set; `None` inside or without one.
    pub fn safe_projection(&self, a: &Vector) -> Option<Vector> {
        let a_max = self.ctx.limits.a_max;
        (!self.safe_set.is_empty() && violation(&self.safe_set, a, a_max) > INSIDE_TOLERANCE)
            .then(|| crate::filter::solve(*a, &self.safe_set, a_max).point)
    }

    /// F of [`Self::with_safe_set`] for command `a` (0 without a safe set).
    pub fn safe_set_term(&self, a: &Vector) -> f64 {
        if self.safe_set.is_empty() {
            return 0.0;
        }
        let v = violation(&self.safe_set, a, self.ctx.limits.a_max);
        if v > INSIDE_TOLERANCE {
            self.collision_offset() + v / self.ctx.limits.a_max
        } else {
            0.0
        }
    }

    /// The least cost of a predicted conflict: [`COLLISION_OFFSET`], plus 1 + w_p with a
    /// risk ceiling (the guard adds less than that: q − q̄ < 1), so that a conflict
    /// still ranks below every conflict-free direction.
    pub fn collision_offset(&self) -> f64 {
        match self.risk_ceiling {
            Some(_) => COLLISION_OFFSET + 1.0 + self.progress_weight,
            None => COLLISION_OFFSET,
        }
    }

    /// q(s) of [`Self::ranked_cost`] for acceleration `a`: the squashed unclipped
    /// predicted score, in (0, 1).
    pub fn squashed_score(&mut self, a: &Vector) -> f64 {
        let z = 2.0 * (self.unclipped_score(a) - 0.5);
        0.5 * (1.0 + z / (1.0 + z.abs()))
    }

    /// The same look-ahead whose collision term looks `conflict_horizon` T_c seconds
    /// ahead (at least H; [`Self::collision_term`]). Without it T_c = H.
    pub fn with_conflict_horizon(mut self, conflict_horizon: f64) -> Self {
        self.conflict_horizon = conflict_horizon.max(self.horizon);
        self.set_collision_candidates();
        self
    }

    /// The same look-ahead with cost `kind` and progress weight `w_p` (in [0, 1]; only
    /// the ranked cost uses it).
    pub fn with_cost(mut self, kind: CostKind, progress_weight: f64) -> Self {
        self.kind = kind;
        self.progress_weight = progress_weight.clamp(0.0, 1.0);
        self
    }

    /// Drone i's predicted position and velocity under acceleration `a` (m/s²)
    /// ([`crate::world::dynamics::predict`]).
    pub fn predicted_state(&self, a: &Vector) -> (Vector, Vector) {
        let (p, v) = (self.ctx.positions[self.index], self.ctx.velocities[self.index]);
        crate::world::dynamics::predict(p, v, a, self.horizon, self.ctx.limits)
    }

    /// The indicator row of drone i at its predicted state (the columns of
    /// [`crate::safety::rows`]: the eight, then the obstacle and closest-approach
    /// columns the frame has).
    pub fn predicted_row(&mut self, a: &Vector) -> &[f64] {
        let (p, v) = self.predicted_state(a);
        self.positions[0] = p;
        self.velocities[0] = v;
        let params = self.ctx.indicator_params;
        let n_total = self.ctx.swarm_size();
        // The closest-approach column's minimum, when the row's pass found it.
        let mut least = None;
        let base = match &self.fixed_lists {
            Some(fixed) => {
                // Only drone i moves with the decision: rescan its own list (the test
                // and order of NeighborLists::brute_force), then the row as drone_row
                // (the arithmetic of DroneRow, per neighbour on SIMD lanes, summed in
                // the list's order: [`row`]).
                let r2 = params.perception_radius * params.perception_radius;
                self.hood.measure(&p, &v, params);
                let within = self.hood.accumulate(r2, params.tau, params.perception_radius);
                least = Some(within.least_closest_approach);
                // Barrat's numerator over ordered pairs (j, h) of i's predicted list with
                // h ∈ N_j: Σ ½ (w_ij + w_ih) = Σ_j w_ij |N_j ∩ N_i'|, since without a cap
                // the lists are symmetric. |N_j ∩ N_i'| is |N_j| less the members of N_j
                // that left i's list (usually none): O(k) instead of O(Σ_j |N_j|). The
                // sum is grouped differently from barrat_clustering_of (≤ 1e-15 relative).
                let k = within.count;
                let left = self.positions.len() - 1 - k;
                if left > 0 {
                    self.own_degrees.copy_from_slice(&self.degrees);
                    for m in 1..self.positions.len() {
                        if !self.hood.is_within(m, r2) {
                            for h in fixed.of(m) {
                                self.own_degrees[h.index] -= 1;
                            }
                        }
                    }
                }
                let numerator = if left > 0 {
                    self.hood.clustering_numerator(r2, &self.own_degrees)
                } else {
                    within.numerator
                };
                let sums = &within.sums;
                let clustering = if k < 2 || sums.weighted_degree() <= 0.0 {
                    0.0
                } else {
                    numerator / (sums.weighted_degree() * (k as f64 - 1.0))
                };
                sums.finish(clustering, n_total)
            }
            None => {
                let lists = NeighborLists::brute_force(
                    &self.positions,
                    params.perception_radius,
                    params.max_neighbors,
                );
                // i's capped list, for the closest-approach column below
                self.own.clear();
                self.own.extend_from_slice(lists.of(0));
                if self.row.len() > INDICATOR_COLUMNS {
                    self.hood.measure(&p, &v, params);
                }
                drone_row(&self.positions, &self.velocities, &lists, params, 0, n_total)
            }
        };
        self.row[..base.len()].copy_from_slice(&base);
        if self.row.len() > base.len() {
            // The columns of crate::safety::rows::fill_row_tail at (p', v'), the
            // closest approach over i's predicted list from the lanes of [`row`].
            let (field, tail) = (self.ctx.obstacles, &mut self.row[base.len()..]);
            let mut k = 0;
            if !field.is_empty() {
                let (energy, force) = obstacle_row(&p, field, params);
                tail[0] = energy;
                tail[1] = force;
                k = 2;
            }
            if params.columns == ColumnSet::ClosestApproach {
                let (horizon, radius) = (params.approach_horizon, params.perception_radius);
                let least = least.unwrap_or_else(|| self.hood.least_closest_approach(&self.own, radius));
                tail[k] = closest_approach_column(least, radius);
                if !field.is_empty() {
                    tail[k + 1] = obstacle_closest_approach(&p, &v, field, horizon, radius);
                }
            }
        }
        &self.row
    }

    /// f_i(a) of the chosen [`CostKind`] (the paper's score unless set by [`Self::with_cost`]).
    pub fn cost(&mut self, a: &Vector) -> f64 {
        match self.kind {
            CostKind::Score => self.score(a),
            CostKind::Ranked => self.ranked_cost(a),
        }
    }

    /// The paper's cost: the predicted safety score in [0, 1].
    pub fn score(&mut self, a: &Vector) -> f64 {
        self.predicted_row(a);
        self.ctx.model.score_row_with(&self.row, &mut self.scratch)
    }

    /// The predicted score without the clip to [0, 1], on the zones' scale:
    /// [`unclipped_normalise`] of the frame's raw score at the predicted row.
    pub fn unclipped_score(&mut self, a: &Vector) -> f64 {
        self.predicted_row(a);
        let model = self.ctx.model;
        let raw = model.raw_score_with(&self.row, &mut self.scratch);
        unclipped_normalise(model, raw)
    }

    /// The repaired cost (docs/method.md §4 "Repairs"):
    ///
    /// ```text
    /// f(a) = q(s) + w_p g + C [+ G] [+ F]
    /// q(s) = ½ (1 + z/(1 + |z|)),  z = 2 (s − ½)            s = unclipped predicted score
    /// g    = ½ (1 + (|p' − x_g| − |p_c − x_g|) / (½ |a| H²))  x_g = the drone's target,
    ///                                                     p_c = p + v H (coasting)
    /// C    = 0 without a predicted conflict, else
    ///        c₀ + Σ_j (D' − d_j)/D' + Σ_o (D_o' − c_o)/D_o'  c₀ = Self::collision_offset
    /// G    = [q > q̄] (w_p + q − q̄)                          with a risk ceiling q̄
    /// F    = the safety filter's term, with the filter on (Self::with_safe_set)
    /// ```
    ///
    /// q is strictly increasing in s and lies in (0, 1): it ranks directions all the way
    /// into a crowd (the clipped score is flat at 1 there) and in open sky (flat at 0),
    /// with a resolution that only degrades like 1/s² far outside [0, 1]. g ∈ [0, 1] is
    /// the progress the command makes over coasting, in units of the most it can make:
    /// the command moves the predicted position by at most |p' − p_c| ≤ ½ |a| H² from
    /// the coasting one (the speed clip only shortens the move), so g = 0 for the
    /// command straight at the target, 1 straight away from it, ½ sideways or for
    /// a = 0 (a is clipped to a_max first); w_p ∈ [0, 1] (`optimiser.progress_weight`)
    /// lets avoiding not mean fleeing. Why not in units of v_max H (15 m at the
    /// defaults): a drone at rest near its goal with a command of 1 m/s² moves 0.5 m in
    /// H, so w_p g varied by at most ±0.017 over all directions and any difference of
    /// the score term outweighed it: the optimiser turned such drones away from a
    /// neighbour parked near their goals and held them there for the whole run
    /// (benchmarks/FSA_VALUE.md). C is the
    /// collision term ([`Self::collision_term`]): d_j is the closest approach to
    /// neighbour j over the conflict horizon T_c (i on the straight segment p → p' over
    /// [0, H], then coasting at v' to T_c; j at constant velocity), counted when below
    /// D' = D + b, the conflict distance D widened by the chord's bend b = a_max H²/8;
    /// c_o the smallest clearance to a cylinder at the points ¼, ½, ¾, 1 of each
    /// segment, counted when below D_o' = D_o + b (D_o: the obstacle conflict distance).
    /// Any direction predicted to come into conflict costs ≥ c₀ > q + w_p g + G, so it ranks
    /// below every direction that is not, and deeper conflicts rank lower still.
    ///
    /// Why T_c and not H: the controllers look T_c = `optimiser.trigger_horizon` (3 s,
    /// the horizon of the danger label, docs/method.md §2a) ahead, because a command that is
    /// conflict-free for H = 1 s can leave the drone on a velocity that meets a
    /// neighbour a second later (measured, and where the longer horizon is not enough:
    /// `benchmarks/DESIGN_CHOICES.md`).
    ///
    /// Approximations: i's path is the chord p → p' (the constant-acceleration arc
    /// bends by at most a_max H²/8 = 1.25 m at the defaults); only the neighbours of the
    /// look-ahead (i's current list) are checked; the clearance is sampled at four points
    /// per segment.
    pub fn ranked_cost(&mut self, a: &Vector) -> f64 {
        let q = self.squashed_score(a);
        let (p1, v1) = self.predicted_state(a);
        let guard = match self.risk_ceiling {
            Some(ceiling) if q > ceiling => self.progress_weight + (q - ceiling),
            _ => 0.0,
        };
        let p0 = self.ctx.positions[self.index];
        let target = self.ctx.targets[self.index];
        let coast = p0 + self.ctx.velocities[self.index] * self.horizon;
        let reach = 0.5 * clip_norm(*a, self.ctx.limits.a_max).norm() * self.horizon * self.horizon;
        let g = if reach > 0.0 {
            (0.5 * (1.0 + ((p1 - target).norm() - (coast - target).norm()) / reach)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        q + self.progress_weight * g + self.collision_term(&p1, &v1) + guard + self.safe_set_term(a)
    }

    /// a_max H²/8, m: the largest distance between the chord p → p' and the arc the
    /// drone flies under a constant acceleration of at most a_max over H (the arc's
    /// sagitta; 1.25 m at the defaults). The collision term widens both conflict
    /// distances by it.
    pub fn chord_bend(&self) -> f64 {
        self.ctx.limits.a_max * self.horizon * self.horizon / 8.0
    }

    /// C of [`Self::ranked_cost`] for drone i ending the horizon H at `p1` with velocity
    /// `v1`, looking T_c ([`Self::with_conflict_horizon`]) ahead: over [0, H] i moves on
    /// the chord p → p1, over [H, T_c] it coasts at v1 (the command's consequence: the
    /// velocity it leaves the drone with), every neighbour at constant velocity
    /// throughout; d_j is the closest approach over both segments, c_o the smallest
    /// clearance at the points ¼, ½, ¾, 1 of each. Both are compared with the conflict
    /// distances widened by the chord's bend b = a_max H²/8 ([`Self::chord_bend`]):
    /// D + b and D_o + b.
    ///
    /// Why the bend: without it the optimisers picked directions whose chord cleared
    /// D by centimetres while the flown arc did not: shallow grazes of the conflict
    /// distances (measured: `benchmarks/DESIGN_CHOICES.md`).
    pub fn collision_term(&self, p1: &Vector, v1: &Vector) -> f64 {
        let thresholds = self.ctx.separation;
        // The chord p → p1 stands for the constant-acceleration arc, which bends away
        // from it by up to a_max H²/8: a chord that clears D by less than that may
        // belong to an arc that does not (see the doc comment).
        let bend = self.chord_bend();
        let d_conf = thresholds.conflict_distance + bend;
        let d_obst = thresholds.obstacle_conflict_distance + bend;
        let p0 = self.ctx.positions[self.index];
        let coast = self.conflict_horizon - self.horizon;
        let p2 = p1 + v1 * coast;
        // Σ over the candidates of the depth of d_j below D', d_j on SIMD lanes
        // ([`conflict`]: the minima over the chord and the coast).
        let end = EndState { step: p1 - p0, position: *p1, velocity: *v1, coast };
        let (mut any, mut depth) = self.conflicts.depth(&end, d_conf);
        if !self.ctx.obstacles.is_empty() {
            let mut nearest: Vec<(usize, f64)> = Vec::new();
            let segments = [(p0, *p1), (*p1, p2)];
            let used = if coast > 0.0 { 2 } else { 1 };
            for &(a, b) in &segments[..used] {
                for lambda in [0.25, 0.5, 0.75, 1.0] {
                    let x = a + (b - a) * lambda;
                    self.ctx.obstacles.for_each_within(&x, d_obst, |o, proximity| {
                        match nearest.iter_mut().find(|(j, _)| *j == o) {
                            Some(entry) => entry.1 = entry.1.min(proximity.clearance),
                            None => nearest.push((o, proximity.clearance)),
                        }
                    });
                }
            }
            for (_, c) in nearest {
                if c < d_obst {
                    any = true;
                    depth += (d_obst - c) / d_obst;
                }
            }
        }
        if any {
            self.collision_offset() + depth
        } else {
            0.0
        }
    }
}
