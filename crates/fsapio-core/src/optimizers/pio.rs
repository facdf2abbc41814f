//! Pigeon-inspired optimisation (Duan & Qiao 2014), repaired as SPEC.md §4 says.
//!
//! A swarm of N_p pigeons x_i (with velocities V_i) minimises a cost f in two phases.
//!
//! **Initialisation.** Pigeon 0 is `P(x0)`, pigeon i ≥ 1 is `P(x0 + σ ξ_i)` with ξ_i
//! standard normal and σ = [`PioParams::init_spread`] (P = the projection and the clip
//! to the bounds, see [`crate::optimizers::search_space`]); V = 0. The paper starts every pigeon at
//! x0, which makes the swarm a single point.
//!
//! **Map and compass**, t = 1 … N_c1 ([`PioParams::map_compass_iters`]):
//!
//! ```text
//! V_i ← V_i e^(−r t) + rand_i · (x_best − x_i)        r = map_compass_factor
//! x_i ← P(x_i + V_i)
//! ```
//!
//! x_best is the best point ever evaluated, updated after each whole iteration
//! (synchronous: every pigeon of iteration t moves toward the same x_best). `rand_i`
//! is **one** uniform [0, 1) scalar per pigeon per iteration, as in Duan & Qiao: the
//! pull keeps its direction x_best − x_i, which matters when x is a direction on the
//! unit sphere (per-component draws would bend it). V_i keeps the unconstrained
//! update; only the position is projected.
//!
//! **Landmark**, N_c2 further iterations ([`PioParams::landmark_iters`] — a count, not
//! the paper's end index). Each iteration sorts the pigeons by their current cost
//! (ties by previous rank), keeps the best `N_p ← max(n_min, ⌈N_p/2⌉)` (the schedule is
//! [`landmark_populations`]), weights them by
//!
//! ```text
//! T_m = 1 / (f_m − min(0, f_min) + ε)        f_min = the smallest surviving cost
//! ```
//!
//! and moves each survivor toward a weighted centre c_k:
//!
//! ```text
//! x_k ← P(x_k + rand_k · (c_k − x_k)),   c_k = Σ_{m∈S_k} T_m x_m / Σ_{m∈S_k} T_m
//! ```
//!
//! * [`PioVariant::Improved`] (SPEC.md): ring topology over the survivors in sorted
//!   order, `S_k = {k−1, k, k+1} mod N_p`, and n_min = 3, so a ring always has three
//!   distinct members (with N_p = 3 every ring is the whole swarm).
//! * [`PioVariant::Canonical`] (the "basic PIO" baseline): one global centre,
//!   `S_k` = all survivors, halving down to n_min = 1. A lone survivor's centre is
//!   itself, so from then on it stays put (and is still evaluated: each landmark
//!   iteration evaluates every survivor once).
//!
//! Departures from the paper: the centre is **not** divided by an extra N_p (a typo
//! of the original that drags the centre toward the origin); the weight `1/(f + ε)`
//! is the paper's for costs ≥ 0 (the controller's safety scores lie in [0, 1]), but
//! for a negative cost it would be negative or infinite, so the costs are then shifted
//! by their minimum — `f_min − min(0, f_min) = 0` — which is continuous in f and
//! leaves non-negative costs untouched. (The best survivor then weighs 1/ε, exactly as
//! a zero cost does in the paper's formula, so it dominates every centre it is in.)
//!
//! What to expect: with r = 0.02 the map-and-compass phase contracts the swarm by
//! about `Π_t e^(−r t/2) ≈ e^(−50)` around x_best; on the standard test functions the
//! swarm is ≈ 1e-10 wide when it ends, and the landmark phase, which only moves
//! pigeons toward convex combinations of survivors, never found a better point, so
//! improved and canonical PIO returned the same result there (`tests/standard_functions.rs`).
//! The two differ when the landmark phase starts from a spread swarm (e.g. few
//! map-and-compass iterations).
//!
//! The best point ever evaluated is returned. A run evaluates the cost exactly
//! [`pio_evaluations`] times: N_p for the initial swarm, N_p per map-and-compass
//! iteration and the survivor count per landmark iteration (20 + 2 000 + 249 = 2 269
//! for the improved defaults, 20 + 2 000 + 96 = 2 116 for the canonical ones).
//!
//! # Example
//! ```
//! use fsapio_core::optimizers::pio::{pio_evaluations, pio_minimize, PioParams};
//! let shifted_sphere = |x: &[f64]| -> Result<f64, std::convert::Infallible> {
//!     Ok(x.iter().map(|v| (v - 1.0).powi(2)).sum())
//! };
//! let params = PioParams::default();
//! let result = pio_minimize(shifted_sphere, &[0.0, 0.0, 0.0], &params, None, 7).unwrap();
//! assert!(result.fun < 1e-8);
//! assert_eq!(result.nfev, pio_evaluations(&params));
//! assert_eq!(result.history.len(), 180);
//! ```

use crate::error::{require_non_negative, require_positive, Result};
use crate::optimizers::search_space::{
    initial_swarm, validate_population, validate_start, Bounds, Incumbent, Objective, OptimizeError,
    OptimizeResult, Projection, SearchSpace,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Which landmark operator a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PioVariant {
    /// SPEC.md's improved PIO: ring-topology local centres, at least 3 survivors.
    #[default]
    Improved,
    /// The basic PIO baseline: one global centre, halving down to 1 survivor.
    Canonical,
}

impl PioVariant {
    /// The smallest landmark population: 3 (improved) or 1 (canonical).
    pub fn min_survivors(self) -> usize {
        match self {
            PioVariant::Improved => 3,
            PioVariant::Canonical => 1,
        }
    }
}

/// PIO parameters; the defaults are the paper's (Table 2) and SPEC.md §4's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PioParams {
    /// N_p, pigeons (≥ 3 for [`PioVariant::Improved`], ≥ 1 for canonical). Default 20.
    pub population: usize,
    /// N_c1, map-and-compass iterations (may be 0). Default 100.
    pub map_compass_iters: usize,
    /// N_c2, landmark iterations (may be 0). Default 80.
    pub landmark_iters: usize,
    /// r, the velocity decay factor of the map-and-compass phase (finite, ≥ 0). Default 0.02.
    pub map_compass_factor: f64,
    /// σ, the spread of the initial swarm around x0, in the units of x (finite, ≥ 0).
    /// Default 0.3 (for unit directions, about 17°).
    pub init_spread: f64,
    /// ε in the landmark weights `1/(f + ε)` (finite, > 0). Default 1e-12: it keeps the
    /// weight finite (≤ 10¹²) at a cost of exactly 0 and changes the weight of any cost
    /// ≥ 1e-9 by less than 0.1 %.
    pub epsilon: f64,
    /// Landmark operator. Default [`PioVariant::Improved`].
    pub variant: PioVariant,
    /// Projection of every candidate. Default [`Projection::None`].
    pub projection: Projection,
}

impl Default for PioParams {
    fn default() -> Self {
        Self {
            population: 20,
            map_compass_iters: 100,
            landmark_iters: 80,
            map_compass_factor: 0.02,
            init_spread: 0.3,
            epsilon: 1e-12,
            variant: PioVariant::Improved,
            projection: Projection::None,
        }
    }
}

impl PioParams {
    /// The canonical ("basic PIO") baseline with otherwise default parameters.
    pub fn canonical() -> Self {
        Self { variant: PioVariant::Canonical, ..Self::default() }
    }

    /// Checks every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        let requirement = match self.variant {
            PioVariant::Improved => ">= 3 for the improved variant (its ring needs three pigeons)",
            PioVariant::Canonical => ">= 1",
        };
        validate_population(self.population, self.variant.min_survivors(), requirement)?;
        require_non_negative("map_compass_factor", self.map_compass_factor)?;
        require_non_negative("init_spread", self.init_spread)?;
        require_positive("epsilon", self.epsilon)
    }
}

/// The number of pigeons in each landmark iteration: `n_t = max(n_min, ⌈n_{t−1}/2⌉)`
/// from n_0 = N_p (never above n_{t−1}), one entry per iteration. The run itself uses
/// this schedule.
pub fn landmark_populations(params: &PioParams) -> Vec<usize> {
    let floor = params.variant.min_survivors();
    let mut n = params.population;
    (0..params.landmark_iters)
        .map(|_| {
            n = n.div_ceil(2).max(floor).min(n);
            n
        })
        .collect()
}

/// The exact number of cost evaluations of a run with `params`:
/// `N_p (1 + N_c1) + Σ_t n_t`.
pub fn pio_evaluations(params: &PioParams) -> usize {
    params.population * (1 + params.map_compass_iters) + landmark_populations(params).iter().sum::<usize>()
}

/// Minimises `cost` from `x0` by PIO (module docs), seeded by `seed`: the same seed
/// and inputs give the same result, bit for bit.
///
/// `bounds` (of x0's length) clip every candidate, x0 included; the first cost error
/// stops the run and is returned as [`OptimizeError::Cost`], a NaN or ±∞ cost as
/// [`OptimizeError::NonFinite`], bad parameters or inputs as [`OptimizeError::Invalid`].
pub fn pio_minimize<F, E>(
    cost: F,
    x0: &[f64],
    params: &PioParams,
    bounds: Option<&Bounds>,
    seed: u64,
) -> std::result::Result<OptimizeResult, OptimizeError<E>>
where
    F: FnMut(&[f64]) -> std::result::Result<f64, E>,
{
    params.validate()?;
    validate_start(x0, bounds)?;
    let space = SearchSpace { projection: params.projection, bounds };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut objective = Objective::new(cost);
    let mut pigeons = initial_swarm(x0, params.population, params.init_spread, &space, &mut rng);
    let mut costs =
        pigeons.iter().map(|x| objective.evaluate(x)).collect::<std::result::Result<Vec<_>, _>>()?;
    let mut best = Incumbent::best_of(&pigeons, &costs);
    let mut history = Vec::with_capacity(params.map_compass_iters + params.landmark_iters);

    // Map and compass.
    let mut velocities = vec![vec![0.0; x0.len()]; params.population];
    for t in 1..=params.map_compass_iters {
        let decay = (-params.map_compass_factor * t as f64).exp();
        for ((x, v), f) in pigeons.iter_mut().zip(&mut velocities).zip(&mut costs) {
            let pull = rng.random::<f64>();
            for ((xk, vk), bk) in x.iter_mut().zip(v.iter_mut()).zip(&best.x) {
                *vk = *vk * decay + pull * (bk - *xk);
                *xk += *vk;
            }
            space.constrain(x);
            *f = objective.evaluate(x)?;
        }
        best.offer_all(&pigeons, &costs);
        history.push(best.fun);
    }

    // Landmark.
    for survivors in landmark_populations(params) {
        keep_best(&mut pigeons, &mut costs, survivors);
        let weights = landmark_weights(&costs, params.epsilon);
        let n = pigeons.len();
        let centres: Vec<Vec<f64>> = match params.variant {
            PioVariant::Improved => (0..n)
                .map(|k| weighted_centre(&pigeons, &weights, &[(k + n - 1) % n, k, (k + 1) % n]))
                .collect(),
            PioVariant::Canonical => {
                let all: Vec<usize> = (0..n).collect();
                vec![weighted_centre(&pigeons, &weights, &all); n]
            }
        };
        for ((x, centre), f) in pigeons.iter_mut().zip(&centres).zip(&mut costs) {
            let pull = rng.random::<f64>();
            x.iter_mut().zip(centre).for_each(|(xk, ck)| *xk += pull * (ck - *xk));
            space.constrain(x);
            *f = objective.evaluate(x)?;
        }
        best.offer_all(&pigeons, &costs);
        history.push(best.fun);
    }

    Ok(OptimizeResult { x: best.x, fun: best.fun, nfev: objective.nfev, iterations: history.len(), history })
}

/// Sorts the pigeons by cost (stable: ties keep their order) and keeps the first `n`.
fn keep_best(pigeons: &mut Vec<Vec<f64>>, costs: &mut Vec<f64>, n: usize) {
    let mut order: Vec<usize> = (0..pigeons.len()).collect();
    order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
    order.truncate(n);
    *pigeons = order.iter().map(|&i| std::mem::take(&mut pigeons[i])).collect();
    *costs = order.iter().map(|&i| costs[i]).collect();
}

/// `T_m = 1/(f_m − min(0, f_min) + ε)` (module docs).
fn landmark_weights(costs: &[f64], epsilon: f64) -> Vec<f64> {
    let shift = costs.iter().copied().fold(0.0_f64, f64::min);
    costs.iter().map(|f| 1.0 / (f - shift + epsilon)).collect()
}

/// `Σ T_m x_m / Σ T_m` over `members`. If every weight underflows to 0 (costs near
/// f64::MAX) the plain mean is used.
fn weighted_centre(points: &[Vec<f64>], weights: &[f64], members: &[usize]) -> Vec<f64> {
    let weighted: f64 = members.iter().map(|&m| weights[m]).sum();
    let uniform = weighted <= 0.0;
    let total = if uniform { members.len() as f64 } else { weighted };
    let mut centre = vec![0.0; points[0].len()];
    for &m in members {
        let w = if uniform { 1.0 } else { weights[m] };
        centre.iter_mut().zip(&points[m]).for_each(|(c, x)| *c += w * x);
    }
    centre.iter_mut().for_each(|c| *c /= total);
    centre
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_schedules() {
        let improved = landmark_populations(&PioParams::default());
        assert_eq!(improved.len(), 80);
        assert_eq!(&improved[..4], &[10, 5, 3, 3]);
        assert!(improved[2..].iter().all(|&n| n == 3));
        assert_eq!(pio_evaluations(&PioParams::default()), 2269);
        let canonical = landmark_populations(&PioParams::canonical());
        assert_eq!(&canonical[..6], &[10, 5, 3, 2, 1, 1]);
        assert_eq!(*canonical.last().unwrap(), 1);
        assert_eq!(pio_evaluations(&PioParams::canonical()), 2116);
    }

    #[test]
    fn schedules_never_grow_or_undershoot() {
        for population in 1..40 {
            for variant in [PioVariant::Improved, PioVariant::Canonical] {
                let params = PioParams { population, landmark_iters: 12, variant, ..PioParams::default() };
                let schedule = landmark_populations(&params);
                let mut previous = population;
                for &n in &schedule {
                    assert!(n <= previous && n >= variant.min_survivors().min(population));
                    previous = n;
                }
            }
        }
    }

    #[test]
    fn weights_match_the_paper_for_non_negative_costs_and_shift_negative_ones() {
        assert_eq!(landmark_weights(&[0.5, 1.0], 0.0), vec![2.0, 1.0]);
        let shifted = landmark_weights(&[-2.0, -1.0, 0.0], 1e-12);
        assert!(shifted[0] > 1e11 && (shifted[1] - 1.0).abs() < 1e-9 && (shifted[2] - 0.5).abs() < 1e-9);
        assert!(shifted.iter().all(|w| w.is_finite() && *w > 0.0));
    }

    #[test]
    fn weighted_centre_without_the_extra_division() {
        let points = vec![vec![0.0, 0.0], vec![3.0, 0.0], vec![0.0, 3.0]];
        assert_eq!(weighted_centre(&points, &[1.0, 1.0, 1.0], &[0, 1, 2]), vec![1.0, 1.0]);
        assert_eq!(weighted_centre(&points, &[2.0, 1.0, 0.0], &[0, 1, 2]), vec![1.0, 0.0]);
        assert_eq!(weighted_centre(&points, &[0.0, 0.0, 0.0], &[1, 2]), vec![1.5, 1.5]);
    }

    #[test]
    fn keep_best_sorts_stably() {
        let mut pigeons = vec![vec![0.0], vec![1.0], vec![2.0], vec![3.0]];
        let mut costs = vec![0.5, 0.1, 0.5, 0.0];
        keep_best(&mut pigeons, &mut costs, 3);
        assert_eq!(pigeons, vec![vec![3.0], vec![1.0], vec![0.0]]);
        assert_eq!(costs, vec![0.0, 0.1, 0.5]);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let bad = |params: PioParams| params.validate().unwrap_err().to_string();
        assert!(bad(PioParams { population: 2, ..PioParams::default() }).contains("population must be >= 3"));
        assert!(PioParams { population: 1, ..PioParams::canonical() }.validate().is_ok());
        assert!(bad(PioParams { population: 0, ..PioParams::canonical() }).contains("population"));
        assert!(bad(PioParams { map_compass_factor: -0.1, ..PioParams::default() })
            .contains("map_compass_factor"));
        assert!(bad(PioParams { init_spread: f64::NAN, ..PioParams::default() }).contains("init_spread"));
        assert!(bad(PioParams { epsilon: 0.0, ..PioParams::default() }).contains("epsilon"));
    }
}
