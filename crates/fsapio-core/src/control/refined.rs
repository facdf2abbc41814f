//! The optimiser-based controllers (docs/method.md §4–5): APF plus a pigeon-inspired or
//! particle-swarm refinement of the acceleration direction.
//!
//! For a drone that is *triggered*, the controller takes the APF command a^APF, lets
//! the optimiser search the unit direction u (on the unit sphere, pigeon 0 =
//! a^APF/|a^APF|) minimising the look-ahead cost
//! `f(u) = f_i(|a^APF| u)` ([`crate::control::lookahead`]: the drone's frozen-frame score after
//! H = 1 s; with the ranked cost, predicted conflicts over T_c = 3 s), and fuses: `a = |a^APF| u_best` if `f(u_best) < f(a^APF)`, else a^APF
//! (the simulator then clips to a_max). Untriggered drones fly the APF command.
//!
//! | name | gains | trigger | optimiser |
//! |------|-------|---------|-----------|
//! | `fsa-pio` | adaptive (score → zone) | zone = high-risk | improved PIO |
//! | `fsa-pso` | adaptive | zone = high-risk | PSO (ablation) |
//! | `pio` | fixed | conflict near | canonical PIO |
//! | `pso` | fixed | conflict near | PSO |
//!
//! **Conflict near** (the baselines' trigger, which has no safety score): with
//! constant velocities over the next `trigger_horizon` T_c (3 s), some neighbour's
//! closest approach falls below the conflict distance, or some obstacle clearance,
//! reduced by the drone's closing speed toward it times T_c, falls below the obstacle
//! conflict distance.
//!
//! **With the safety filter** (`filter.cbf`, docs/method.md §4b) the controller plans
//! inside the filter's set instead of against it ([`crate::control::safe_set`]):
//! 1. a drone the filter holds in a deadlock gets its APF command turned by the
//!    right-hand rule ([`crate::control::deadlock`]) before anything else;
//! 2. with the ranked cost, a drone is also triggered when the filter would change its
//!    command (in any zone), its look-ahead charges every command the filter would
//!    change ([`LookAhead::with_safe_set`]), its flock starts from the direction of the
//!    filter's correction of a^APF, and that correction itself is a candidate of the
//!    fusion ([`optimise_direction`]). Without the filter none of this runs, and with
//!    the paper's cost (`optimiser.cost = "score"`) only the deadlock rule does.
//!
//! **Budget.** PSO gets the evaluation budget of the improved PIO run it replaces
//! (population 20; iterations chosen so that its evaluations do not exceed
//! improved PIO's 2 269), so no method wins by evaluating more.
//!
//! **Random streams.** Each step draws one 64-bit seed from the run's controller
//! stream; drone i's optimiser seed is a SplitMix64 hash of (step seed, i), so results
//! do not depend on which thread handles which drone.

use crate::control::apf::{ApfParams, Gains};
use crate::control::controller::{Controller, FsaApf, StepContext};
use crate::control::deadlock::{blocking_normal, right_hand_detour};
use crate::control::field::apf_acceleration;
use crate::control::lookahead::{CostKind, LookAhead};
pub use crate::control::optimiser_params::{OptimiserParams, MAX_OPTIMISER_COUNT, STALL_ITERATIONS};
use crate::control::safe_set::{SafeSet, INSIDE_TOLERANCE};
use crate::math::Vector;
use crate::optimizers::pio::{pio_minimize, PioParams, PioVariant};
use crate::optimizers::pso::{pso_minimize, PsoParams};
use crate::optimizers::search_space::OptimizeError;
use crate::parallel::{for_each_drone, Parallelism};
use crate::safety::zones::Zone;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::convert::Infallible;

/// Which drones get the optimiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trigger {
    /// Drones in the high-risk zone (FSA hierarchy).
    HighRisk,
    /// Drones with a conflict near (baselines without a score).
    ConflictNear,
}

/// The optimiser used on triggered drones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Optimiser {
    /// Pigeon-inspired optimisation.
    Pio(PioParams),
    /// Particle swarm optimisation.
    Pso(PsoParams),
}

/// APF (fixed or adaptive gains) + an optimiser on triggered drones + fusion.
#[derive(Debug, Clone)]
pub struct OptimisedApf {
    name: &'static str,
    apf: ApfParams,
    adaptive: bool,
    trigger: Trigger,
    optimiser: Optimiser,
    horizon: f64,
    trigger_horizon: f64,
    cost: (CostKind, f64),
}

impl OptimisedApf {
    /// The registered controller `name` ("fsa-pio", "fsa-pso", "pio", "pso").
    pub fn named(name: &str, apf: ApfParams, params: &OptimiserParams) -> Option<Self> {
        let (name, adaptive, trigger, optimiser) = match name {
            "fsa-pio" => {
                ("fsa-pio", true, Trigger::HighRisk, Optimiser::Pio(params.pio(PioVariant::Improved)))
            }
            "fsa-pso" => ("fsa-pso", true, Trigger::HighRisk, Optimiser::Pso(params.pso())),
            "pio" => ("pio", false, Trigger::ConflictNear, Optimiser::Pio(params.pio(PioVariant::Canonical))),
            "pso" => ("pso", false, Trigger::ConflictNear, Optimiser::Pso(params.pso())),
            _ => return None,
        };
        Some(Self {
            name,
            apf,
            adaptive,
            trigger,
            optimiser,
            horizon: params.horizon,
            trigger_horizon: params.trigger_horizon,
            cost: (params.cost, params.progress_weight),
        })
    }

    fn gains(&self, ctx: &StepContext<'_>, i: usize) -> Gains {
        if self.adaptive {
            FsaApf { params: self.apf }.gains(ctx.scores[i], ctx.zones[i])
        } else {
            self.apf.fixed_gains()
        }
    }

    /// Whether drone `i`, whose APF command is `a_apf`, gets the optimiser: its trigger,
    /// or — when the step's commands go through the safety filter and the cost is the
    /// ranked one — the filter would change `a_apf` (the optimiser then looks for a
    /// direction inside the filter's safe set, [`crate::control::safe_set`]).
    fn triggered(&self, ctx: &StepContext<'_>, i: usize, a_apf: &Vector, safe: Option<&SafeSet>) -> bool {
        let own = match self.trigger {
            Trigger::HighRisk => ctx.zones[i] == Zone::HighRisk,
            Trigger::ConflictNear => conflict_near(ctx, i, self.trigger_horizon),
        };
        own || (self.cost.0 == CostKind::Ranked
            && safe.is_some_and(|set| set.violation(a_apf, ctx.limits.a_max) > INSIDE_TOLERANCE))
    }

    /// The APF command of drone `i`, turned by the right-hand rule when the filter holds
    /// the drone in a deadlock ([`crate::control::deadlock`]), and whether the drone is
    /// triggered.
    fn nominal(&self, ctx: &StepContext<'_>, i: usize) -> (Vector, bool) {
        let a = apf_acceleration(
            &ctx.drone(i),
            ctx.neighbors.of(i),
            ctx.obstacles,
            &self.apf,
            self.gains(ctx, i),
        );
        let Some(filter) = &ctx.filter else { return (a, self.triggered(ctx, i, &a, None)) };
        let set = SafeSet::of(ctx, i, filter);
        let a = match blocking_normal(ctx, i, &a, &set.constraints, &set.partners) {
            Some(normal) => right_hand_detour(&a, &normal),
            None => a,
        };
        (a, self.triggered(ctx, i, &a, Some(&set)))
    }

    /// The fused command of one triggered drone: [`optimise_direction`]'s acceleration,
    /// or a^APF itself if the optimiser fails (see there).
    pub fn refine(&self, ctx: &StepContext<'_>, i: usize, a_apf: Vector, seed: u64) -> Vector {
        optimise_direction(
            ctx,
            i,
            a_apf,
            &self.optimiser,
            (self.horizon, self.trigger_horizon),
            self.cost,
            seed,
        )
        .map_or(a_apf, |refinement| refinement.acceleration)
    }
}

/// What one optimiser run on a drone's direction found ([`optimise_direction`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refinement {
    /// The fused command: `|a^APF| u_best` if `best_cost < apf_cost`, else a^APF, or
    /// the filter's correction of a^APF when that is cheaper still (`projected`; not
    /// clipped to a_max: the simulator clips every command).
    pub acceleration: Vector,
    /// u_best, the best unit direction the optimiser evaluated (the zero vector when
    /// a^APF = 0: there is no direction to search and the optimiser does not run).
    pub direction: Vector,
    /// `f_i(|a^APF| u_best)` (= `apf_cost` when a^APF = 0).
    pub best_cost: f64,
    /// `f_i(a^APF)`, the look-ahead cost of the APF command.
    pub apf_cost: f64,
    /// Cost evaluations made by the optimiser (at most 2 269 for improved PIO with the
    /// defaults, fewer when its flock converges or its best stalls; 0 when a^APF = 0).
    /// The evaluation of `apf_cost` is not counted.
    pub nfev: usize,
    /// With the safety filter's set ([`LookAhead::with_safe_set`]): the cost of the
    /// filter's correction of a^APF when that was cheaper than both `|a^APF| u_best`
    /// and a^APF, and so became the fused command; `None` otherwise.
    pub projected: Option<f64>,
}

impl Refinement {
    /// True when the optimiser's direction replaced the APF command.
    pub fn improved(&self) -> bool {
        self.best_cost < self.apf_cost
    }
}

/// One refinement of drone `i`'s direction, as every optimiser-based controller does it
/// for a triggered drone (module docs): the look-ahead cost `f(u) = f_i(|a^APF| u)` over
/// `horizons` = (H, T_c) seconds ([`LookAhead`] over H whose collision term looks T_c
/// ahead, of `cost` = (kind, progress weight)), minimised over the unit sphere by `optimiser` from
/// `u_0 = a^APF/|a^APF|` with `seed` (in planar flight over the horizontal unit circle
/// from the horizontal part of a^APF, at its magnitude), then the fusion. [`OptimisedApf::refine`] is this
/// function; `fsapio.optimise_direction` calls it on one snapshot.
///
/// The error is the optimiser's: bad parameters, or a NaN cost (the score is clipped
/// to [0, 1], so only when an indicator overflows, e.g. from velocities near f64::MAX).
pub fn optimise_direction(
    ctx: &StepContext<'_>,
    i: usize,
    a_apf: Vector,
    optimiser: &Optimiser,
    horizons: (f64, f64),
    cost: (CostKind, f64),
    seed: u64,
) -> Result<Refinement, OptimizeError<Infallible>> {
    let mut look = refinement_lookahead(ctx, i, &a_apf, horizons, cost);
    let apf_cost = look.cost(&a_apf);
    // In planar flight (docs/method.md §7) the directions are those of the horizontal
    // unit circle, searched from the field command's horizontal part.
    let planar = ctx.limits.planar;
    let searched = ctx.limits.in_plane(a_apf);
    let magnitude = searched.norm();
    if magnitude == 0.0 {
        return Ok(Refinement {
            acceleration: a_apf,
            direction: Vector::zeros(),
            best_cost: apf_cost,
            apf_cost,
            nfev: 0,
            projected: None,
        });
    }
    // With the filter's set: a^APF outside it starts the flock from the direction of the
    // filter's correction of a^APF (the nearest safe command), where the safe directions
    // of the sphere |a| = |a^APF| lie; the fusion still compares with a^APF itself.
    let u0 = match look.safe_projection(&a_apf).map(|safe| ctx.limits.in_plane(safe)) {
        Some(safe) if safe.norm() > 1e-9 * magnitude.max(1.0) => safe.normalize(),
        _ => searched / magnitude,
    };
    let dimensions = if planar { 2 } else { 3 };
    let unit = |u: &[f64]| Vector::new(u[0], u[1], if planar { 0.0 } else { u[2] });
    let cost = |u: &[f64]| Ok::<f64, Infallible>(look.cost(&(unit(u) * magnitude)));
    let start = &u0.as_slice()[..dimensions];
    let best = match optimiser {
        Optimiser::Pio(params) => pio_minimize(cost, start, params, None, seed),
        Optimiser::Pso(params) => pso_minimize(cost, start, params, None, seed),
    }?;
    let direction = unit(&best.x);
    let (fused, fused_cost) =
        if best.fun < apf_cost { (direction * magnitude, best.fun) } else { (a_apf, apf_cost) };
    // With the filter's set, the filter's own correction of a^APF is a candidate too
    // (the "project" of planning inside the set): it is inside whenever the filter's QP
    // is feasible, so the fused command is inside whenever the flock found no cheaper
    // command inside (docs/method.md §4b). In planar flight, its horizontal part.
    let (acceleration, projected) = match look.safe_projection(&a_apf).map(|safe| ctx.limits.in_plane(safe)) {
        Some(safe) => match look.cost(&safe) {
            cost if cost < fused_cost => (safe, Some(cost)),
            _ => (fused, None),
        },
        None => (fused, None),
    };
    Ok(Refinement { acceleration, direction, best_cost: best.fun, apf_cost, nfev: best.nfev, projected })
}

/// The look-ahead [`optimise_direction`] minimises for drone `i` with APF command
/// `a_apf`: over `horizons` = (H, T_c), of `cost` = (kind, progress weight), and for the
/// ranked cost with the risk ceiling q(a^APF) ([`LookAhead::with_risk_ceiling`]: progress
/// may not buy risk; a^APF itself sits at the ceiling, so its cost is unchanged) and,
/// when the step's commands go through the safety filter, with the filter's half-spaces
/// ([`LookAhead::with_safe_set`]: the optimiser plans inside the filter's safe set).
pub fn refinement_lookahead<'a>(
    ctx: &'a StepContext<'a>,
    i: usize,
    a_apf: &Vector,
    horizons: (f64, f64),
    cost: (CostKind, f64),
) -> LookAhead<'a> {
    let (horizon, conflict_horizon) = horizons;
    let mut look =
        LookAhead::new(ctx, i, horizon).with_cost(cost.0, cost.1).with_conflict_horizon(conflict_horizon);
    if cost.0 == CostKind::Ranked {
        let ceiling = look.squashed_score(a_apf);
        look = look.with_risk_ceiling(ceiling);
        if let Some(filter) = &ctx.filter {
            look = look.with_safe_set(SafeSet::of(ctx, i, filter).constraints);
        }
    }
    look
}

/// SplitMix64 of (step seed, drone index): drone i's optimiser seed.
pub fn drone_seed(step_seed: u64, i: usize) -> u64 {
    let mut z = step_seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The baselines' trigger (see the module docs).
pub fn conflict_near(ctx: &StepContext<'_>, i: usize, horizon: f64) -> bool {
    let p = ctx.positions[i];
    let v = ctx.velocities[i];
    let limit = ctx.separation.conflict_distance;
    let drone = ctx.neighbors.of(i).iter().any(|nb| {
        let dp = ctx.positions[nb.index] - p;
        let dv = ctx.velocities[nb.index] - v;
        let speed2 = dv.norm_squared();
        let t = if speed2 > 0.0 { (-dp.dot(&dv) / speed2).clamp(0.0, horizon) } else { 0.0 };
        (dp + dv * t).norm() < limit
    });
    if drone {
        return true;
    }
    let obstacle_limit = ctx.separation.obstacle_conflict_distance;
    let mut near = false;
    ctx.obstacles.for_each_within(&p, obstacle_limit + ctx.limits.v_max * horizon, |_, proximity| {
        let closing = (-v.dot(&proximity.outward)).max(0.0);
        near |= proximity.clearance - closing * horizon < obstacle_limit;
    });
    near
}

impl Controller for OptimisedApf {
    fn name(&self) -> &str {
        self.name
    }

    fn accelerations(&self, ctx: &StepContext<'_>, rng: &mut ChaCha8Rng, out: &mut [Vector]) {
        let step_seed: u64 = rng.random();
        // The nominal commands and the triggers, each of its own drone only; then the
        // triggered drones are refined in parallel whatever the swarm size: one
        // refinement costs hundreds of look-ahead evaluations (≈ 1 ms at 20
        // neighbours), so even two are worth a thread each; each depends on its drone
        // only (its seed is drone_seed(step seed, i)), so the result does not depend on
        // the threads.
        let n = out.len();
        let parallelism = Parallelism::of_swarm(n);
        let triggered: Vec<usize> = if ctx.filter.is_none() {
            for_each_drone(out, ctx.neighbors.locality_order(), |i| {
                apf_acceleration(
                    &ctx.drone(i),
                    ctx.neighbors.of(i),
                    ctx.obstacles,
                    &self.apf,
                    self.gains(ctx, i),
                )
            });
            let out = &*out;
            let mut flags = Vec::with_capacity(n);
            parallelism.map_collect(
                (0..n).into_par_iter(),
                |i| self.triggered(ctx, i, &out[i], None),
                &mut flags,
            );
            (0..n).filter(|&i| flags[i]).collect()
        } else {
            let mut commands = Vec::with_capacity(n);
            parallelism.map_collect((0..n).into_par_iter(), |i| self.nominal(ctx, i), &mut commands);
            let mut triggered = Vec::new();
            for (i, (a, flag)) in commands.into_iter().enumerate() {
                out[i] = a;
                if flag {
                    triggered.push(i);
                }
            }
            triggered
        };
        let refine = |&i: &usize| self.refine(ctx, i, out[i], drone_seed(step_seed, i));
        let each_on_a_thread = if triggered.len() > 1 { Parallelism::Rayon } else { Parallelism::Serial };
        let mut refined = Vec::with_capacity(triggered.len());
        each_on_a_thread.map_collect(triggered.par_iter(), refine, &mut refined);
        for (&i, a) in triggered.iter().zip(refined) {
            out[i] = a;
        }
    }
}
