//! Pigeon-inspired optimisation (Duan & Qiao 2014), repaired as docs/method.md §4 says.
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
//! * [`PioVariant::Improved`] (docs/method.md §4): ring topology over the survivors in sorted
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
//! **Repaired operators** ([`PioOperators::Repaired`], the default; docs/method.md §4
//! "Repairs"). With the literal operators above the pull toward x_best alone, with
//! mean coefficient ½ and a decaying memory, contracts the flock geometrically whatever
//! the landscape, so the landmark phase starts from a point and improved PIO equals
//! canonical PIO bit for bit (measured: `benchmarks/DESIGN_CHOICES.md`). The repair:
//!
//! * a bounded run starts uniformly in the box (pigeon 0 at x0);
//! * map and compass pulls each pigeon, per component, toward its own remembered best
//!   m_i (its "map") and toward x_best (the "compass"), with c = 1.49618 on each pull:
//!   `V_ik ← V_ik e^(−rt) + c r1 (m_ik − x_ik) + c r2 (x_best,k − x_ik)`; the flock then
//!   contracts only as fast as the remembered places converge;
//! * the landmark phase starts from the remembered places m_i; each survivor proposes
//!   `x' = P(x + 2 rand (c_k − x))` (uniform on the segment from x to its mirror image
//!   through c_k, so E[x'] = c_k) and keeps it only if it is better; a survivor that
//!   does not move is not re-evaluated (a lone canonical survivor costs nothing);
//! * [`PioParams::tolerance`] stops a collapsed flock, and with
//!   [`PioParams::stall_iterations`] = W a run whose x_best has not moved by more than
//!   the tolerance in W iterations (the controllers: W = 10, tolerance 1e-3).
//!
//! Improved and canonical PIO differ with the repair (the landmark phase runs on a
//! spread flock). How the variants compare with each other and with PSO on the
//! standard test set: `benchmarks/RESULTS_pio_testset.md`.
//!
//! The best point ever evaluated is returned. A literal run evaluates the cost exactly
//! [`pio_evaluations`] times (a repaired one at most that): N_p for the initial swarm, N_p per map-and-compass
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
//! assert!(result.nfev <= pio_evaluations(&params));
//! assert_eq!(result.history.len(), 180);
//! ```

use crate::error::{require_non_negative, require_positive, Result};
use crate::optimizers::search_space::{
    initial_swarm, uniform_swarm, validate_population, validate_start, Bounds, Incumbent, Objective,
    OptimizeError, OptimizeResult, Projection, SearchSpace,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Which landmark operator a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PioVariant {
    /// The improved PIO of docs/method.md §4: ring-topology local centres, at least 3 survivors.
    #[default]
    Improved,
    /// The basic PIO baseline: one global centre, halving down to 1 survivor.
    Canonical,
}

crate::error::named_choice!(PioVariant, "variant", { Improved => "improved", Canonical => "canonical" });

impl PioVariant {
    /// The smallest landmark population: 3 (improved) or 1 (canonical).
    pub fn min_survivors(self) -> usize {
        match self {
            PioVariant::Improved => 3,
            PioVariant::Canonical => 1,
        }
    }
}

/// Which initialisation and map-and-compass operator a run uses (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PioOperators {
    /// The repaired operators: a bounds-uniform start for bounded calls, each pigeon's
    /// remembered best in the map-and-compass pull (so the flock contracts only as fast
    /// as the pigeons find better places), the landmark phase starting from those
    /// remembered places, and no re-evaluation of a pigeon that did not move.
    #[default]
    Repaired,
    /// The paper's operators as docs/method.md §4's two bullets state them (the first build):
    /// spread around x0 even with bounds, the pull toward x_best alone, one scalar draw
    /// per pigeon, every landmark survivor evaluated every iteration.
    Literal,
}

crate::error::named_choice!(PioOperators, "optimiser.pio", { Repaired => "repaired", Literal => "literal" });

/// PIO parameters; the defaults are the paper's (Table 2) and docs/method.md §4's.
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
    /// Default 0.3 (for unit directions, about 17°). Unused by a repaired run with
    /// bounds, which starts uniformly in the box.
    pub init_spread: f64,
    /// ε in the landmark weights `1/(f + ε)` (finite, > 0). Default 1e-12: it keeps the
    /// weight finite (≤ 10¹²) at a cost of exactly 0 and changes the weight of any cost
    /// ≥ 1e-9 by less than 0.1 %.
    pub epsilon: f64,
    /// Landmark operator. Default [`PioVariant::Improved`].
    pub variant: PioVariant,
    /// Initialisation and map-and-compass operator. Default [`PioOperators::Repaired`].
    pub operators: PioOperators,
    /// Convergence tolerance, in the units of x (finite, ≥ 0; repaired operators only).
    /// Before each iteration, a run whose pigeons all lie within `tolerance` of x_best
    /// (max-norm; in the map-and-compass phase also every pigeon's remembered best, and
    /// every |V_ik| ≤ tolerance) stops: a collapsed flock only re-evaluates x_best. Default 0
    /// (never stops early: the result does not depend on it).
    pub tolerance: f64,
    /// W, the stall window, in iterations (repaired operators with `tolerance` > 0 only):
    /// a run whose best point x_best has stayed within `tolerance` (max-norm) of where it
    /// was W iterations ago — counted over both phases — stops, since the flock's
    /// remaining iterations only polish x_best below the tolerance the caller said does
    /// not matter. Default 0 (no stall stop).
    pub stall_iterations: usize,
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
            operators: PioOperators::Repaired,
            tolerance: 0.0,
            stall_iterations: 0,
            projection: Projection::None,
        }
    }
}

impl PioParams {
    /// The canonical ("basic PIO") baseline with otherwise default parameters.
    pub fn canonical() -> Self {
        Self { variant: PioVariant::Canonical, ..Self::default() }
    }

    /// The paper-literal operators ([`PioOperators::Literal`]) of `variant`.
    pub fn literal(variant: PioVariant) -> Self {
        Self { variant, operators: PioOperators::Literal, ..Self::default() }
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
        require_non_negative("tolerance", self.tolerance)?;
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

/// The number of cost evaluations of a full run with `params`:
/// `N_p (1 + N_c1) + Σ_t n_t` — exact for the literal operators, an upper bound for the
/// repaired ones (which skip pigeons that did not move and may stop at `tolerance`).
pub fn pio_evaluations(params: &PioParams) -> usize {
    params.population * (1 + params.map_compass_iters) + landmark_populations(params).iter().sum::<usize>()
}

/// The largest max-norm distance of any of `points` from `centre`.
fn spread(points: &[Vec<f64>], centre: &[f64]) -> f64 {
    points.iter().flat_map(|x| x.iter().zip(centre).map(|(a, b)| (a - b).abs())).fold(0.0_f64, f64::max)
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
    let repaired = params.operators == PioOperators::Repaired;
    let space = SearchSpace { projection: params.projection, bounds };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut objective = Objective::new(cost);
    let mut pigeons = match bounds {
        Some(bounds) if repaired => uniform_swarm(x0, params.population, bounds, &space, &mut rng),
        _ => initial_swarm(x0, params.population, params.init_spread, &space, &mut rng),
    };
    let mut costs =
        pigeons.iter().map(|x| objective.evaluate(x)).collect::<std::result::Result<Vec<_>, _>>()?;
    let mut best = Incumbent::best_of(&pigeons, &costs);
    let mut history = Vec::with_capacity(params.map_compass_iters + params.landmark_iters);
    // Each pigeon's remembered best place (the repaired operators' "map").
    let mut memory = pigeons.clone();
    let mut memory_costs = costs.clone();
    let stop = |points: &[Vec<f64>], best: &Incumbent| {
        repaired && params.tolerance > 0.0 && spread(points, &best.x) <= params.tolerance
    };
    // The stall window: x_best where it last moved by more than the tolerance, and when.
    let stalls = repaired && params.tolerance > 0.0 && params.stall_iterations > 0;
    let mut anchor = (best.x.clone(), 0usize);
    let mut stalled = |best: &Incumbent, t: usize| {
        if !stalls {
            return false;
        }
        if spread(std::slice::from_ref(&anchor.0), &best.x) > params.tolerance {
            anchor = (best.x.clone(), t);
        }
        t - anchor.1 >= params.stall_iterations
    };

    // Map and compass.
    let mut velocities = vec![vec![0.0; x0.len()]; params.population];
    for t in 1..=params.map_compass_iters {
        if stop(&pigeons, &best)
            && stop(&memory, &best)
            && velocities.iter().flatten().all(|v: &f64| v.abs() <= params.tolerance)
        {
            break;
        }
        let decay = (-params.map_compass_factor * t as f64).exp();
        for (i, (x, v)) in pigeons.iter_mut().zip(&mut velocities).enumerate() {
            if repaired {
                // V ← V e^(−rt) + r1 ∘ (m_i − x) + r2 ∘ (x_best − x), per component.
                for k in 0..x.len() {
                    let (r1, r2) = (rng.random::<f64>(), rng.random::<f64>());
                    v[k] = v[k] * decay + PULL * (r1 * (memory[i][k] - x[k]) + r2 * (best.x[k] - x[k]));
                    x[k] += v[k];
                }
            } else {
                let pull = rng.random::<f64>();
                for ((xk, vk), bk) in x.iter_mut().zip(v.iter_mut()).zip(&best.x) {
                    *vk = *vk * decay + pull * (bk - *xk);
                    *xk += *vk;
                }
            }
            space.constrain(x);
            costs[i] = objective.evaluate(x)?;
            if costs[i] < memory_costs[i] {
                memory_costs[i] = costs[i];
                memory[i].clone_from(x);
            }
        }
        best.offer_all(&pigeons, &costs);
        history.push(best.fun);
        if stalled(&best, history.len()) {
            return Ok(finish(best, objective.nfev, history));
        }
    }

    // Landmark: the repaired flock lands at the places it remembers.
    if repaired {
        pigeons = memory;
        costs = memory_costs;
    }
    for survivors in landmark_populations(params) {
        if stop(&pigeons, &best) {
            break;
        }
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
            // Repaired: x' uniform on the segment from x to its mirror image through c,
            // so E[x'] = c and the survivors sample around their centre instead of
            // halving their distance to it every iteration.
            let pull = if repaired { 2.0 * rng.random::<f64>() } else { rng.random::<f64>() };
            let before = repaired.then(|| x.clone());
            x.iter_mut().zip(centre).for_each(|(xk, ck)| *xk += pull * (ck - *xk));
            space.constrain(x);
            match before {
                // Literal: every survivor is evaluated where it lands.
                None => *f = objective.evaluate(x)?,
                // Repaired: a pigeon that did not move (a lone survivor, a collapsed
                // ring) keeps its cost; one that moved keeps the new place only if it
                // is better (a landmark is a place remembered for being good).
                Some(previous) if previous != *x => {
                    let proposed = objective.evaluate(x)?;
                    best.offer(x, proposed);
                    if proposed < *f {
                        *f = proposed;
                    } else {
                        *x = previous;
                    }
                }
                Some(_) => {}
            }
        }
        best.offer_all(&pigeons, &costs);
        history.push(best.fun);
        if stalled(&best, history.len()) {
            break;
        }
    }

    Ok(finish(best, objective.nfev, history))
}

fn finish(best: Incumbent, nfev: usize, history: Vec<f64>) -> OptimizeResult {
    OptimizeResult { x: best.x, fun: best.fun, nfev, iterations: history.len(), history }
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

/// The repaired pull coefficient, c = 1.49618 on each of the two pulls (Clerc–Kennedy's
/// constriction value, [`crate::optimizers::pso::COGNITIVE`]): with the paper's unit coefficients the
/// mean total pull is 1 and the flock contracts geometrically whatever the landscape;
/// at c ≈ 1.5 each pigeon oscillates about its attractors, and the flock contracts only
/// as its remembered places converge.
const PULL: f64 = crate::optimizers::pso::COGNITIVE;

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
    fn a_stalled_best_stops_the_run_without_losing_the_optimum() {
        let sphere =
            |x: &[f64]| Ok::<f64, std::convert::Infallible>(x.iter().map(|v| (v - 0.5).powi(2)).sum());
        let base = PioParams { tolerance: 1e-3, ..PioParams::default() };
        let full = pio_minimize(sphere, &[0.0; 3], &base, None, 3).unwrap();
        let stalling = PioParams { stall_iterations: 10, ..base };
        let stopped = pio_minimize(sphere, &[0.0; 3], &stalling, None, 3).unwrap();
        assert!(stopped.nfev < full.nfev, "{} vs {}", stopped.nfev, full.nfev);
        // The stop only ends a run whose x_best moved less than the tolerance in the
        // last W iterations, and the run is the full one's prefix.
        assert_eq!(stopped.history[..], full.history[..stopped.history.len()]);
        let last = stopped.history.len() - 1;
        assert!(stopped.history[last - 10] - stopped.history[last] < 1e-5);
        assert!(stopped.fun < 1e-5 && full.fun < 1e-5, "{:?} {:?}", stopped.x, full.x);
        // Without a tolerance the window is ignored.
        let off = PioParams { tolerance: 0.0, ..stalling };
        assert_eq!(
            pio_minimize(sphere, &[0.0; 3], &off, None, 3).unwrap().nfev,
            pio_minimize(sphere, &[0.0; 3], &PioParams::default(), None, 3).unwrap().nfev
        );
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
