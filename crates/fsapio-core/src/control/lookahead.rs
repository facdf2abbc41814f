//! The look-ahead cost of the optimiser-based controllers (SPEC.md §4).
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

use crate::control::controller::StepContext;
use crate::math::{clip_norm, Vector};
use crate::safety::clustering::barrat_clustering_of;
use crate::safety::indicators::{drone_row, weight, DroneRow};
use crate::safety::obstacle_indicators::obstacle_row;
use crate::world::neighbors::{Neighbor, NeighborLists};

/// The cost f_i(a) of one drone at one step, ready to be evaluated many times.
#[derive(Debug, Clone)]
pub struct LookAhead<'a> {
    ctx: &'a StepContext<'a>,
    index: usize,
    horizon: f64,
    /// Predicted positions: [p_i' (filled per evaluation), neighbours' ...].
    positions: Vec<Vector>,
    velocities: Vec<Vector>,
    row: Vec<f64>,
    scratch: Vec<f64>,
    /// Without a neighbour cap: the predicted neighbours' lists among themselves
    /// (local indices, sorted), which do not depend on drone i's acceleration, and a
    /// buffer for i's own list. With a cap every evaluation rebuilds all lists.
    fixed_lists: Option<NeighborLists>,
    own: Vec<Neighbor>,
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
        let own = Vec::with_capacity(positions.len());
        Self {
            ctx,
            index,
            horizon,
            positions,
            velocities,
            row: vec![0.0; m],
            scratch: vec![0.0; m],
            fixed_lists,
            own,
        }
    }

    /// Drone i's predicted position and velocity under acceleration `a` (m/s²).
    pub fn predicted_state(&self, a: &Vector) -> (Vector, Vector) {
        let limits = self.ctx.limits;
        let p = self.ctx.positions[self.index];
        let v = self.ctx.velocities[self.index];
        let a = clip_norm(*a, limits.a_max);
        let v_end = clip_norm(v + a * self.horizon, limits.v_max);
        (p + (v + v_end) * (0.5 * self.horizon), v_end)
    }

    /// The indicator row of drone i at its predicted state (8 columns, plus the 2
    /// obstacle columns when the frame has them).
    pub fn predicted_row(&mut self, a: &Vector) -> &[f64] {
        let (p, v) = self.predicted_state(a);
        self.positions[0] = p;
        self.velocities[0] = v;
        let params = self.ctx.indicator_params;
        let n_total = self.ctx.positions.len();
        let base = match &self.fixed_lists {
            Some(fixed) => {
                // Only drone i moves with the decision: rescan its own list (the test
                // and order of NeighborLists::brute_force), then the row as drone_row.
                let r2 = params.perception_radius * params.perception_radius;
                self.own.clear();
                for (j, q) in self.positions.iter().enumerate().skip(1) {
                    let d2 = (q - p).norm_squared();
                    if d2.is_finite() && d2 <= r2 {
                        self.own.push(Neighbor { index: j, distance_squared: d2 });
                    }
                }
                let mut row = DroneRow::new(params);
                for nb in &self.own {
                    row.add(p - self.positions[nb.index], v - self.velocities[nb.index], nb.distance_squared);
                }
                let clustering =
                    barrat_clustering_of(&self.own, |j| fixed.of(j), row.weighted_degree, weight);
                row.finish(clustering, n_total)
            }
            None => {
                let lists = NeighborLists::brute_force(
                    &self.positions,
                    params.perception_radius,
                    params.max_neighbors,
                );
                drone_row(&self.positions, &self.velocities, &lists, params, 0, n_total)
            }
        };
        self.row[..base.len()].copy_from_slice(&base);
        if self.row.len() > base.len() {
            let (energy, force) = obstacle_row(&p, self.ctx.obstacles, params);
            self.row[base.len()] = energy;
            self.row[base.len() + 1] = force;
        }
        &self.row
    }

    /// f_i(a): the predicted safety score in [0, 1].
    pub fn cost(&mut self, a: &Vector) -> f64 {
        self.predicted_row(a);
        self.ctx.model.score_row_with(&self.row, &mut self.scratch)
    }
}
