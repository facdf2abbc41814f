//! The drone–drone part of the look-ahead's collision term
//! ([`super::LookAhead::collision_term`]), evaluated for many candidate end states of one
//! drone.
//!
//! For each neighbour k that can matter (the look-ahead's collision candidates) the
//! closest approach over the conflict horizon is the smaller of two segment minima:
//!
//! ```text
//! d₁ = min_{t∈[0,1]} |Δp₀ + (δq − (p' − p)) t|        Δp₀ = q_k − p,  δq = q_k' − q_k
//! d₂ = min_{t∈[0,1]} |(q_k' − p') + (w_k − v') τ t|    τ = T_c − H (only when τ > 0)
//! ```
//!
//! Δp₀, δq, q_k' and w_k do not depend on the candidate: they are stored once, in blocks of
//! four candidates as separate coordinate arrays, and both minima are computed for four
//! neighbours at a time without a branch (four lanes wide with AVX2, detected at run
//! time). Each value is the same operations as the scalar segment minimum of
//! [`super::row::segment_closest`]; the depths are then added serially in the candidates'
//! order, so the term is the same bit for bit as neighbour by neighbour.

use super::row::{segment_closest, LANES};
use crate::math::Vector;

/// The collision candidates' candidate-independent vectors, in blocks of [`LANES`] (the
/// last block padded with lanes that are never read).
#[derive(Debug, Clone, Default)]
pub(super) struct ConflictCandidates {
    blocks: Vec<Block>,
    len: usize,
}

#[derive(Debug, Clone, Copy, Default)]
struct Block {
    /// Δp₀ = q_k − p, m.
    start: [[f64; LANES]; 3],
    /// δq = q_k' − q_k, m.
    drift: [[f64; LANES]; 3],
    /// q_k', m.
    end: [[f64; LANES]; 3],
    /// w_k, m/s.
    velocity: [[f64; LANES]; 3],
}

/// One candidate end state: p' − p, p', v' and τ = T_c − H.
#[derive(Debug, Clone, Copy)]
pub(super) struct EndState {
    pub(super) step: Vector,
    pub(super) position: Vector,
    pub(super) velocity: Vector,
    pub(super) coast: f64,
}

impl ConflictCandidates {
    /// The candidates `(Δp₀, δq, q', w)` in order.
    pub(super) fn new(candidates: impl IntoIterator<Item = (Vector, Vector, Vector, Vector)>) -> Self {
        let mut out = Self::default();
        for (k, (start, drift, end, velocity)) in candidates.into_iter().enumerate() {
            if k % LANES == 0 {
                out.blocks.push(Block::default());
            }
            let (b, l) = (out.blocks.last_mut().expect("pushed above"), k % LANES);
            for axis in 0..3 {
                b.start[axis][l] = start[axis];
                b.drift[axis][l] = drift[axis];
                b.end[axis][l] = end[axis];
                b.velocity[axis][l] = velocity[axis];
            }
            out.len = k + 1;
        }
        out
    }

    /// `(any, depth)`: whether some candidate's closest approach d_k falls below
    /// `threshold` D', and Σ (D' − d_k)/D' over those, added in the candidates' order.
    pub(super) fn depth(&self, end: &EndState, threshold: f64) -> (bool, f64) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { depth_avx2(&self.blocks, self.len, end, threshold) };
        }
        depth_blocks(&self.blocks, self.len, end, threshold)
    }
}

/// [`depth_blocks`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn depth_avx2(blocks: &[Block], len: usize, end: &EndState, threshold: f64) -> (bool, f64) {
    depth_blocks(blocks, len, end, threshold)
}

/// The loop of [`ConflictCandidates::depth`]: the lanes' minima, then their depths in order.
#[inline(always)]
fn depth_blocks(blocks: &[Block], len: usize, end: &EndState, threshold: f64) -> (bool, f64) {
    let (step, p1, v1, coast) = (end.step, end.position, end.velocity, end.coast);
    let (mut any, mut depth) = (false, 0.0);
    for (n, b) in blocks.iter().enumerate() {
        let mut d = [0.0; LANES];
        for (l, d) in d.iter_mut().enumerate() {
            let start = [b.start[0][l], b.start[1][l], b.start[2][l]];
            // (q' − q) − (p' − p), as in the scalar term
            let relative = [b.drift[0][l] - step.x, b.drift[1][l] - step.y, b.drift[2][l] - step.z];
            let first = segment_closest(start, relative, 1.0);
            let gap = [b.end[0][l] - p1.x, b.end[1][l] - p1.y, b.end[2][l] - p1.z];
            let closing = [
                (b.velocity[0][l] - v1.x) * coast,
                (b.velocity[1][l] - v1.y) * coast,
                (b.velocity[2][l] - v1.z) * coast,
            ];
            let second = segment_closest(gap, closing, 1.0);
            *d = if coast > 0.0 { first.min(second) } else { first };
        }
        for &d in &d[..LANES.min(len - n * LANES)] {
            if d < threshold {
                any = true;
                depth += (threshold - d) / threshold;
            }
        }
    }
    (any, depth)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The AVX2 build of the lanes and the portable one give the same depth, bit for bit.
    #[test]
    fn the_avx2_lanes_equal_the_portable_lanes() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut draw = |scale: f64| {
            Vector::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))
                * scale
        };
        let mut conflicts = 0;
        for n in [1, 4, 9, 33] {
            let candidates: Vec<_> =
                (0..n).map(|_| (draw(40.0), draw(10.0), draw(40.0), draw(10.0))).collect();
            let set = ConflictCandidates::new(candidates);
            for coast in [0.0, 2.0] {
                let end = EndState { step: draw(10.0), position: draw(5.0), velocity: draw(10.0), coast };
                let portable = depth_blocks(&set.blocks, set.len, &end, 16.25);
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: checked just above.
                    let wide = unsafe { depth_avx2(&set.blocks, set.len, &end, 16.25) };
                    assert_eq!((wide.0, wide.1.to_bits()), (portable.0, portable.1.to_bits()), "n = {n}");
                }
                conflicts += usize::from(portable.0);
            }
        }
        assert!(conflicts > 2, "only {conflicts} draws had a conflict");
    }
}
