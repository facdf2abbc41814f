//! Per-drone observations of a simulation's current state, for the learning
//! environments (`fsapio.envs`): one row of D = 17 + 7k + M numbers per drone.
//!
//! | field | columns | content |
//! | --- | --- | --- |
//! | `velocity` | 3 | own velocity vᵢ, m/s |
//! | `to_target` | 3 | gᵢ(t) − pᵢ, m: to the drone's current target (it moves with its leader) |
//! | `neighbor_positions` | 3k | pⱼ − pᵢ of the k nearest neighbours within the perception radius R, nearest first (ties: lower index first), m |
//! | `neighbor_velocities` | 3k | vⱼ − vᵢ of the same neighbours, m/s |
//! | `neighbor_mask` | k | 1 for a real neighbour, 0 for padding (fewer than k within R): padded rows are 0 |
//! | `obstacle_clearance` | 1 | signed clearance to the nearest obstacle surface, m, capped at R (R: no obstacle within R, or none at all) |
//! | `obstacle_direction` | 3 | unit vector from the drone towards that surface (0 when the clearance is capped) |
//! | `score` | 1 | the drone's safety score in the scenario's frozen frame, in [0, 1] |
//! | `zone` | 3 | its zone one-hot: safe, alert, high-risk |
//! | `indicators` | M | its indicator row (the 8 drone–drone indicators, plus the obstacle ones when the world has obstacles) |
//!
//! Neighbours are those of the assessment (within R, `safety.indicators.max_neighbors`
//! if set), so a policy senses what the safety assessment senses. The numbers are
//! stored as f32, the precision learning libraries use.

use crate::math::Vector;
use crate::parallel::Parallelism;
use crate::simulation::engine::Simulation;
use rayon::prelude::*;

/// Where each field sits in an observation row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObservationLayout {
    /// Neighbours observed, k.
    pub k: usize,
    /// Indicator columns, M.
    pub m: usize,
}

impl ObservationLayout {
    /// The field names, in row order.
    pub const FIELDS: [&'static str; 10] = [
        "velocity",
        "to_target",
        "neighbor_positions",
        "neighbor_velocities",
        "neighbor_mask",
        "obstacle_clearance",
        "obstacle_direction",
        "score",
        "zone",
        "indicators",
    ];

    /// Columns of each field, in [`Self::FIELDS`] order.
    pub fn widths(&self) -> [usize; 10] {
        [3, 3, 3 * self.k, 3 * self.k, self.k, 1, 3, 1, 3, self.m]
    }

    /// Row width D = 17 + 7k + M.
    pub fn width(&self) -> usize {
        self.widths().iter().sum()
    }

    /// (name, first column, one past the last) of every field.
    pub fn fields(&self) -> Vec<(&'static str, usize, usize)> {
        let mut start = 0;
        Self::FIELDS
            .iter()
            .zip(self.widths())
            .map(|(&name, w)| {
                start += w;
                (name, start - w, start)
            })
            .collect()
    }
}

/// Writes the N × D observation rows of `sim`'s current state into `out` (row-major,
/// `out.len()` = N·D). Each row is computed on its own, serially or in parallel by
/// [`Parallelism::of_swarm`]: the same numbers either way.
pub fn observe(sim: &Simulation<'_>, layout: &ObservationLayout, out: &mut [f32]) {
    let d = layout.width();
    let n = sim.positions().len();
    assert_eq!(out.len(), n * d, "N rows of D");
    let rows = out.par_chunks_mut(d).enumerate();
    Parallelism::of_swarm(n).for_each(rows, |(i, row)| observe_drone(sim, layout, i, row));
}

fn observe_drone(sim: &Simulation<'_>, layout: &ObservationLayout, i: usize, row: &mut [f32]) {
    let (p, v) = (sim.positions(), sim.velocities());
    let (pi, vi) = (p[i], v[i]);
    let k = layout.k;
    let mut put = |at: usize, values: &[f64]| {
        for (slot, &x) in row[at..at + values.len()].iter_mut().zip(values) {
            *slot = x as f32;
        }
    };
    put(0, &[vi.x, vi.y, vi.z]);
    let to_target = sim.targets()[i] - pi;
    put(3, &[to_target.x, to_target.y, to_target.z]);
    let mut nearest: Vec<(f64, usize)> =
        sim.neighbor_lists().of(i).iter().map(|nb| (nb.distance_squared, nb.index)).collect();
    nearest.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let (positions_at, velocities_at, mask_at) = (6, 6 + 3 * k, 6 + 6 * k);
    for slot in 0..k {
        let (dp, dv, mask) = match nearest.get(slot) {
            Some(&(_, j)) => (p[j] - pi, v[j] - vi, 1.0),
            None => (Vector::zeros(), Vector::zeros(), 0.0),
        };
        put(positions_at + 3 * slot, &[dp.x, dp.y, dp.z]);
        put(velocities_at + 3 * slot, &[dv.x, dv.y, dv.z]);
        put(mask_at + slot, &[mask]);
    }
    let radius = sim.scenario().safety.indicators.perception_radius;
    let at = 6 + 7 * k;
    let (clearance, towards) = match sim.obstacle_field().nearest_clearance(&pi) {
        Some((_, near)) if near.clearance < radius => (near.clearance, -near.outward),
        _ => (radius, Vector::zeros()),
    };
    put(at, &[clearance]);
    put(at + 1, &[towards.x, towards.y, towards.z]);
    put(at + 4, &[sim.scores()[i]]);
    let zone = sim.zones()[i].code() as usize;
    put(at + 5, &[f64::from(zone == 0), f64::from(zone == 1), f64::from(zone == 2)]);
    let m = layout.m;
    put(at + 8, &sim.indicator_rows()[i * m..(i + 1) * m]);
}
