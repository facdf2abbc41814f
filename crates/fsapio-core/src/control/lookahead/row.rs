//! The predicted indicator row of the look-ahead ([`super::LookAhead::predicted_row`]),
//! evaluated for many candidate accelerations of one drone.
//!
//! Only drone i moves with the candidate: its neighbours' predicted positions
//! `q_j' = q_j + w_j H` and velocities w_j are fixed for the whole optimiser run. They
//! are stored here once, as separate coordinate arrays, and for each candidate state
//! (p', v') one pass over all of them computes the per-neighbour quantities of
//! [`crate::safety::indicators::DroneRow::add`] — d², d = √d², 1/max(d, 0.1 m) and the unit
//! vector (p' − q_j')/d, the closing speed along it, the potential and repulsion
//! terms, and the clustering term |N_j|/d̂ — without a branch, so that the compiler runs
//! it on SIMD lanes (four wide with AVX2, detected at run time); a second, serial pass
//! adds them up in the neighbours' order. Every value is the same operation on the same
//! operands as in `DroneRow::add`, the terms of neighbours beyond R are masked to the
//! identity of their sum (see [`Block`]), and every sum is accumulated in the same order,
//! so the row is the same bit for bit (tests/integration/control/lookahead_lanes.rs).
//!
//! The closest-approach column `ln(R / min_j min_{t∈[0,T]} |Δp + Δv t|)`
//! ([`crate::safety::closest_approach`]) is computed the same way: each neighbour's
//! closest approach (the operations of `pair_closest_approach`) on the lanes, the
//! minimum over i's predicted list serially (a minimum does not depend on the order of
//! its terms).

use crate::math::{Vector, MIN_DISTANCE};
use crate::safety::indicators::{IndicatorParams, RowSums};
use crate::world::neighbors::Neighbor;

/// Neighbours per [`Block`]: four f64 lanes, one AVX2 register.
pub(super) const LANES: usize = 4;

/// The neighbours of one look-ahead (local indices k ≥ 1 stored at k − 1, in blocks of
/// [`LANES`]; the last block padded with lanes at infinity, whose terms are masked) and the
/// per-neighbour quantities of the last candidate state measured.
#[derive(Debug, Clone, Default)]
pub(super) struct PredictedNeighbours {
    blocks: Vec<Block>,
    len: usize,
}

/// Four neighbours' predicted states and their per-neighbour quantities for one
/// candidate state (p', v'), one lane each. Every term after `distance` is masked: for
/// a neighbour beyond R (d² > R²) it is the identity of its sum or extremum (0, −∞ for
/// the approach rate, R for the closest approach), and so are the repulsion terms for
/// d ≥ d0. Adding +0 to the row's sums changes no bit (they start at +0 and never
/// become −0), so the sums over all lanes in order are the sums over i's list.
#[derive(Debug, Clone, Copy, Default)]
struct Block {
    x: [f64; LANES],
    y: [f64; LANES],
    z: [f64; LANES],
    wx: [f64; LANES],
    wy: [f64; LANES],
    wz: [f64; LANES],
    /// |N_j| among the other neighbours (without a cap; [`PredictedNeighbours::set_degrees`]).
    degree: [f64; LANES],
    /// |q_j' − p'|², m².
    distance_squared: [f64; LANES],
    /// 1/max(d, 0.1 m), m⁻¹.
    inverse: [f64; LANES],
    /// (v' − w_j)·(−u), u = (p' − q_j')/d (0 for d = 0): the closing speed, m/s.
    approach: [f64; LANES],
    /// max(0, 1/d̂ − 1/R), m⁻¹.
    excess: [f64; LANES],
    /// excess² (τ = 2; 0 otherwise: the serial pass raises `excess` to τ).
    potential: [f64; LANES],
    /// w_ij |N_j| = |N_j|/d̂: the clustering numerator's term.
    weighted_degree: [f64; LANES],
    /// k_r (1/d̂ − 1/d0)/d̂² (used only for d < d0).
    magnitude: [f64; LANES],
    /// u · magnitude, per axis.
    push_x: [f64; LANES],
    push_y: [f64; LANES],
    push_z: [f64; LANES],
    /// min over t ∈ [0, T] of |Δp + Δv t|, Δp = q_j' − p', Δv = w_j − v', m.
    closest_approach: [f64; LANES],
}

/// The drone's candidate state and the row's constants, for [`Block::measure`].
#[derive(Debug, Clone, Copy)]
struct Candidate {
    p: [f64; 3],
    v: [f64; 3],
    inverse_radius: f64,
    inverse_d0: f64,
    k_r: f64,
    /// T of the closest-approach column, s.
    approach_horizon: f64,
    /// R², m², and R, m.
    r2: f64,
    radius: f64,
    d0: f64,
    /// τ = 2: the potential term is excess² on the lanes.
    square: bool,
}

/// What [`PredictedNeighbours::accumulate`] adds up over i's predicted list.
pub(super) struct Within {
    /// The row's sums and maxima.
    pub(super) sums: RowSums,
    /// The least closest approach, m (the closest-approach column's minimum).
    pub(super) least_closest_approach: f64,
    /// |N_i'|.
    pub(super) count: usize,
    /// Σ w_ij |N_j| with the degrees given.
    pub(super) numerator: f64,
}

impl PredictedNeighbours {
    /// The neighbours at `positions[1..]` with `velocities[1..]` (index 0, drone i,
    /// is skipped).
    pub(super) fn new(positions: &[Vector], velocities: &[Vector]) -> Self {
        let len = positions.len().saturating_sub(1);
        // The padding lanes lie at infinity: beyond R, every masked term the identity.
        let far = [f64::INFINITY; LANES];
        let mut blocks = vec![Block { x: far, y: far, z: far, ..Block::default() }; len.div_ceil(LANES)];
        for (k, (q, w)) in positions.iter().zip(velocities).skip(1).enumerate() {
            let (b, l) = (&mut blocks[k / LANES], k % LANES);
            (b.x[l], b.y[l], b.z[l]) = (q.x, q.y, q.z);
            (b.wx[l], b.wy[l], b.wz[l]) = (w.x, w.y, w.z);
        }
        Self { blocks, len }
    }

    /// |N_j| of every local neighbour j ≥ 1 among the others (`degrees[j]`; without a cap).
    pub(super) fn set_degrees(&mut self, degrees: &[u32]) {
        for (k, &d) in degrees.iter().skip(1).enumerate() {
            self.blocks[k / LANES].degree[k % LANES] = f64::from(d);
        }
    }

    /// Every per-neighbour quantity for drone i at `p` with velocity `v` (module docs),
    /// block by block ([`Block::measure`]). On x86-64 with AVX2 the same operations run
    /// four lanes wide (the same values: no fused multiply-add).
    pub(super) fn measure(&mut self, p: &Vector, v: &Vector, params: &IndicatorParams) {
        let candidate = Candidate {
            p: [p.x, p.y, p.z],
            v: [v.x, v.y, v.z],
            inverse_radius: 1.0 / params.perception_radius,
            inverse_d0: 1.0 / params.d0,
            k_r: params.k_r,
            approach_horizon: params.approach_horizon,
            r2: params.perception_radius * params.perception_radius,
            radius: params.perception_radius,
            d0: params.d0,
            square: params.tau == 2.0,
        };
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            unsafe { measure_avx2(&mut self.blocks, &candidate) };
        } else {
            measure_blocks(&mut self.blocks, &candidate);
        }
        #[cfg(not(target_arch = "x86_64"))]
        measure_blocks(&mut self.blocks, &candidate);
    }

    /// The sums of `DroneRow::add` over the neighbours within R (d² ≤ `r2`; the test of
    /// `NeighborLists::brute_force`), in their order, from the quantities of
    /// [`Self::measure`], with the least closest approach among them (at most `radius`)
    /// and their number.
    ///
    /// Alongside, the clustering's numerator Σ w_ij |N_j| over the same neighbours, in
    /// order, |N_j| = `degrees[j]` (local indices): right when no neighbour left i's
    /// list (count = all), else to be recomputed by [`Self::clustering_numerator`].
    pub(super) fn accumulate(&self, r2: f64, tau: f64, radius: f64) -> Within {
        let mut sums = RowSums::new();
        let (mut least, mut count, mut numerator) = (radius, 0, 0.0);
        let square = tau == 2.0;
        for (n, b) in self.blocks.iter().enumerate() {
            // Branch-free: the lanes' terms are masked (Block).
            for l in 0..LANES.min(self.len - n * LANES) {
                sums.approach_rate = sums.approach_rate.max(b.approach[l]);
                sums.potential_energy += if square { b.potential[l] } else { b.excess[l].powf(tau) };
                sums.repulsion += Vector::new(b.push_x[l], b.push_y[l], b.push_z[l]);
                sums.max_repulsion = sums.max_repulsion.max(b.magnitude[l]);
                sums.weighted_degree += b.inverse[l];
                least = least.min(b.closest_approach[l]);
                numerator += b.weighted_degree[l];
                count += usize::from(b.distance_squared[l] <= r2);
            }
        }
        sums.degree = count;
        Within { sums, least_closest_approach: least, count, numerator }
    }

    /// Σ w_ij |N_j| over the neighbours j within R (d² ≤ `r2`), in order, |N_j| =
    /// `degrees[j]` (local indices): the clustering's numerator (lookahead.rs).
    pub(super) fn clustering_numerator(&self, r2: f64, degrees: &[u32]) -> f64 {
        let mut numerator = 0.0;
        for (n, b) in self.blocks.iter().enumerate() {
            for l in 0..LANES.min(self.len - n * LANES) {
                // inverse is 0 beyond R (masked)
                if b.distance_squared[l] <= r2 {
                    numerator += b.inverse[l] * f64::from(degrees[n * LANES + l + 1]);
                }
            }
        }
        numerator
    }

    /// Whether local neighbour `index` ≥ 1 is within R (d² ≤ `r2`) of the state last measured.
    pub(super) fn is_within(&self, index: usize, r2: f64) -> bool {
        self.blocks[(index - 1) / LANES].distance_squared[(index - 1) % LANES] <= r2
    }

    /// The least closest approach, m, over [0, T] of drone i (the state last measured)
    /// to the neighbours of `own`, at most `radius`: the fold of
    /// [`crate::safety::closest_approach::closest_approach`].
    pub(super) fn least_closest_approach(&self, own: &[Neighbor], radius: f64) -> f64 {
        own.iter()
            .map(|nb| self.blocks[(nb.index - 1) / LANES].closest_approach[(nb.index - 1) % LANES])
            .fold(radius, f64::min)
    }
}

/// [`measure_blocks`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn measure_avx2(blocks: &mut [Block], candidate: &Candidate) {
    measure_blocks(blocks, candidate);
}

/// [`Block::measure`] of every block.
#[inline(always)]
fn measure_blocks(blocks: &mut [Block], candidate: &Candidate) {
    for block in blocks {
        block.measure(candidate);
    }
}

impl Block {
    /// The per-neighbour quantities of the four lanes: each value the operations of
    /// `DroneRow::add` in its order, without a branch, so that the lanes run as one
    /// SIMD operation each.
    #[inline(always)]
    fn measure(&mut self, c: &Candidate) {
        let (p, v) = (c.p, c.v);
        for l in 0..LANES {
            let (dx, dy, dz) = (self.x[l] - p[0], self.y[l] - p[1], self.z[l] - p[2]);
            let d2 = dx * dx + dy * dy + dz * dz;
            self.distance_squared[l] = d2;
            let d = d2.sqrt();
            // d.max(MIN_DISTANCE) as a select (the same value for every d ≥ 0 and NaN).
            let inv = 1.0 / if d > MIN_DISTANCE { d } else { MIN_DISTANCE };
            self.inverse[l] = inv;
            // u = (p − q)/d, p − q = −(q − p) exactly; zero for coincident drones.
            let positive = d > 0.0;
            let (ux, uy, uz) = ((-dx) / d, (-dy) / d, (-dz) / d);
            let (ux, uy, uz) = if positive { (ux, uy, uz) } else { (0.0, 0.0, 0.0) };
            // (v − w)·(−u), as relative.dot(&-away).
            let (rx, ry, rz) = (v[0] - self.wx[l], v[1] - self.wy[l], v[2] - self.wz[l]);
            let approach = rx * -ux + ry * -uy + rz * -uz;
            // (1/d̂ − 1/R).max(0.0) as a select (never NaN: 1/d̂ ≤ 10).
            let e = inv - c.inverse_radius;
            let excess = if e > 0.0 { e } else { 0.0 };
            let m = c.k_r * (inv - c.inverse_d0) * inv * inv;
            // pair_closest_approach(p, v, q, w, T): Δp = q − p, Δv = w − v.
            let (sx, sy, sz) = (self.wx[l] - v[0], self.wy[l] - v[1], self.wz[l] - v[2]);
            let closest = segment_closest([dx, dy, dz], [sx, sy, sz], c.approach_horizon);
            // The masks (see the type's docs): within R (d² ≤ R² also rejects NaN), and
            // within d0 for the repulsion.
            let within = d2 <= c.r2;
            let near = within && d < c.d0;
            self.inverse[l] = if within { inv } else { 0.0 };
            self.approach[l] = if within { approach } else { f64::NEG_INFINITY };
            self.excess[l] = if within { excess } else { 0.0 };
            self.potential[l] = if within && c.square { excess * excess } else { 0.0 };
            self.weighted_degree[l] = if within { inv * self.degree[l] } else { 0.0 };
            self.magnitude[l] = if near { m } else { 0.0 };
            self.push_x[l] = if near { ux * m } else { 0.0 };
            self.push_y[l] = if near { uy * m } else { 0.0 };
            self.push_z[l] = if near { uz * m } else { 0.0 };
            self.closest_approach[l] = if within { closest } else { c.radius };
        }
    }
}

/// min over t ∈ [0, `end`] of |dp + dv t| with the operations of
/// [`crate::safety::closest_approach::pair_closest_approach`] (t* = clamp(−dp·dv/|dv|², 0,
/// end), 0 for dv = 0), its clamp and guard as selects.
#[inline(always)]
pub(super) fn segment_closest(dp: [f64; 3], dv: [f64; 3], end: f64) -> f64 {
    let speed2 = dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2];
    let along = -(dp[0] * dv[0] + dp[1] * dv[1] + dp[2] * dv[2]) / speed2;
    // f64::clamp(0, end) as selects: the same value, NaN included.
    let along = if along < 0.0 { 0.0 } else { along };
    let along = if along > end { end } else { along };
    let t = if speed2 > 0.0 { along } else { 0.0 };
    let (ex, ey, ez) = (dp[0] + dv[0] * t, dp[1] + dv[1] * t, dp[2] + dv[2] * t);
    (ex * ex + ey * ey + ez * ez).sqrt()
}

/// `ln(R / max(d, 0.1 m))`, at least 0: the closest-approach column of a least
/// closest approach `d` ≤ R (as [`crate::safety::closest_approach`]).
pub(super) fn closest_approach_column(d: f64, radius: f64) -> f64 {
    (radius / d.max(MIN_DISTANCE)).ln().max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The AVX2 build of the lanes and the portable one give the same values (compared
    /// through their shortest round-trip text, which tells every bit pattern apart but
    /// NaN payloads).
    #[test]
    fn the_avx2_lanes_equal_the_portable_lanes() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut draw = |scale: f64| {
            Vector::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))
                * scale
        };
        for n in [1, 4, 7, 30] {
            let mut positions: Vec<Vector> = (0..=n).map(|_| draw(350.0)).collect();
            positions[n] = positions[0]; // a coincident neighbour
            let velocities: Vec<Vector> = (0..=n).map(|_| draw(10.0)).collect();
            let mut hood = PredictedNeighbours::new(&positions, &velocities);
            hood.set_degrees(&(0..=n as u32).collect::<Vec<_>>());
            let params = IndicatorParams::default();
            let candidate = Candidate {
                p: [positions[0].x, positions[0].y, positions[0].z],
                v: [velocities[0].x, velocities[0].y, velocities[0].z],
                inverse_radius: 1.0 / params.perception_radius,
                inverse_d0: 1.0 / params.d0,
                k_r: params.k_r,
                approach_horizon: params.approach_horizon,
                r2: params.perception_radius * params.perception_radius,
                radius: params.perception_radius,
                d0: params.d0,
                square: true,
            };
            let mut portable = hood.blocks.clone();
            measure_blocks(&mut portable, &candidate);
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: checked just above.
                unsafe { measure_avx2(&mut hood.blocks, &candidate) };
                assert_eq!(format!("{:?}", hood.blocks), format!("{portable:?}"), "n = {n}");
            }
        }
    }
}
