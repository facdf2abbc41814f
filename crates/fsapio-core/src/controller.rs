//! The controller interface every method plugs into, and the APF controllers.
//!
//! A [`Controller`] maps the state of one step to an acceleration command for every
//! drone; the simulator clips it to a_max and integrates. Controllers see the
//! neighbour lists, obstacles, targets and the safety scores and zones the simulator
//! computed with the scenario's frozen [`crate::SafetyModel`], and get a seeded random
//! stream, so optimiser-based controllers (PSO, PIO, FSA-PIO) and user-written ones
//! need no change to the simulator.

use crate::apf::{apf_acceleration, ApfParams, DroneState, Gains};
use crate::error::{FsapioError, Result};
use crate::indicators::IndicatorParams;
use crate::math::Vector;
use crate::metrics::MetricThresholds;
use crate::neighbors::NeighborLists;
use crate::obstacles::ObstacleField;
use crate::optimised::OptimisedApf;
use crate::safety_model::SafetyModel;
use crate::scenario::{Scenario, SimParams};
use crate::zones::Zone;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::cell::Cell;

/// Above this many drones a controller's per-drone work runs in parallel; the
/// simulator's per-step passes and the metrics use the same threshold. Measured
/// (`examples/swarm_step.rs`, fsa-apf, 2 threads, every stage switched together, best of
/// 3): parallel is 12% slower than serial at 1 000 drones (crossing 1.04 vs 0.93 ms,
/// circle 0.80 vs 0.70 ms), as fast at 2 000 and 17–27% faster at 4 000.
pub const PARALLEL_MIN: usize = 2048;

/// What a controller sees at one step.
#[derive(Debug, Clone, Copy)]
pub struct StepContext<'a> {
    /// Simulation time, s.
    pub time: f64,
    /// Time step Δt, s.
    pub dt: f64,
    /// Positions, m.
    pub positions: &'a [Vector],
    /// Velocities, m/s.
    pub velocities: &'a [Vector],
    /// Target (slot) positions, m.
    pub targets: &'a [Vector],
    /// Target velocities, m/s.
    pub target_velocities: &'a [Vector],
    /// Neighbours within the perception radius.
    pub neighbors: &'a NeighborLists,
    /// The obstacles.
    pub obstacles: &'a ObstacleField,
    /// Safety scores in [0, 1] (frozen frame).
    pub scores: &'a [f64],
    /// Zones of the scores.
    pub zones: &'a [Zone],
    /// The frozen frame the scores come from (for look-ahead costs).
    pub model: &'a SafetyModel,
    /// The indicator parameters of the scenario.
    pub indicator_params: &'a IndicatorParams,
    /// Time step and dynamic limits.
    pub limits: &'a SimParams,
    /// Metric thresholds (conflict distances, for the optimisers' trigger).
    pub metric_thresholds: &'a MetricThresholds,
}

impl StepContext<'_> {
    /// Drone i's state for the potential field.
    pub fn drone(&self, index: usize) -> DroneState<'_> {
        DroneState {
            index,
            positions: self.positions,
            velocity: self.velocities[index],
            target: self.targets[index],
            target_velocity: self.target_velocities[index],
        }
    }
}

/// A collision-avoidance method.
pub trait Controller: Send + Sync {
    /// The registered name ("apf", "fsa-apf", …).
    fn name(&self) -> &str;
    /// Writes the commanded acceleration (m/s², before the a_max clip) of every drone
    /// into `out` (length N). `rng` is this run's controller stream.
    fn accelerations(&self, ctx: &StepContext<'_>, rng: &mut ChaCha8Rng, out: &mut [Vector]);
    /// Whether the simulator must pass this controller's commands through the safety
    /// filter whatever `filter.cbf` says (the `cbf` controller).
    fn always_filtered(&self) -> bool {
        false
    }
}

/// Runs `per_drone` for every drone and writes its result to `out[i]`. Above
/// [`PARALLEL_MIN`] drones the calls run in parallel and visit the drones in `order`
/// (the neighbour lists' [`NeighborLists::locality_order`], where every drone's list and
/// its neighbours' data are close in memory: in index order the list reads missed the
/// cache and were half of the APF's time at 100 000 drones). `per_drone` must depend on
/// its drone only, so the results are the same in any order and on any number of
/// threads.
///
/// The results are gathered in a per-thread buffer, taken for the call and put back
/// after it (so a nested call — a thread that steals another simulation's step while it
/// waits — finds it empty and uses its own), then scattered into `out`: a simulation
/// allocates nothing here after its first step.
pub fn for_each_drone(
    out: &mut [Vector],
    order: &[usize],
    per_drone: impl Fn(usize) -> Vector + Sync + Send,
) {
    if out.len() >= PARALLEL_MIN {
        debug_assert_eq!(order.len(), out.len());
        let mut in_order = IN_ORDER.with(Cell::take);
        order.par_iter().map(|&i| per_drone(i)).collect_into_vec(&mut in_order);
        for (&i, a) in order.iter().zip(&in_order) {
            out[i] = *a;
        }
        IN_ORDER.with(|buffer| buffer.set(in_order));
    } else {
        out.iter_mut().enumerate().for_each(|(i, a)| *a = per_drone(i));
    }
}

thread_local! {
    /// The buffer of [`for_each_drone`].
    static IN_ORDER: Cell<Vec<Vector>> = const { Cell::new(Vec::new()) };
}

/// Plain APF with fixed gains: the score is computed (for the metrics) but not used.
#[derive(Debug, Clone, Default)]
pub struct Apf {
    /// Field parameters.
    pub params: ApfParams,
}

impl Controller for Apf {
    fn name(&self) -> &str {
        "apf"
    }

    fn accelerations(&self, ctx: &StepContext<'_>, _rng: &mut ChaCha8Rng, out: &mut [Vector]) {
        let gains = self.params.fixed_gains();
        for_each_drone(out, ctx.neighbors.locality_order(), |i| {
            apf_acceleration(&ctx.drone(i), ctx.neighbors.of(i), ctx.obstacles, &self.params, gains)
        });
    }
}

/// FSA-APF: safety score → zone → adaptive gains (no optimiser).
///
/// `k_r^i = k_r (1 + α s)`, `k_a^i = k_a (1 − β s)` with s the drone's score, except in
/// the high-risk zone where s = 1 is used: repulsion maximised, attraction
/// suppressed (the paper's Table 1). Safe and alert drones use their own score.
#[derive(Debug, Clone, Default)]
pub struct FsaApf {
    /// Field parameters.
    pub params: ApfParams,
}

impl FsaApf {
    /// The gains for a drone with score `s` in zone `zone`.
    pub fn gains(&self, s: f64, zone: Zone) -> Gains {
        match zone {
            Zone::HighRisk => self.params.adaptive_gains(1.0),
            Zone::Safe | Zone::Alert => self.params.adaptive_gains(s),
        }
    }
}

impl Controller for FsaApf {
    fn name(&self) -> &str {
        "fsa-apf"
    }

    fn accelerations(&self, ctx: &StepContext<'_>, _rng: &mut ChaCha8Rng, out: &mut [Vector]) {
        for_each_drone(out, ctx.neighbors.locality_order(), |i| {
            let gains = self.gains(ctx.scores[i], ctx.zones[i]);
            apf_acceleration(&ctx.drone(i), ctx.neighbors.of(i), ctx.obstacles, &self.params, gains)
        });
    }
}

/// The names [`controller_by_name`] knows.
pub const CONTROLLER_NAMES: [&str; 7] = ["apf", "fsa-apf", "pso", "pio", "fsa-pso", "fsa-pio", "cbf"];

/// `cbf`: plain APF with fixed gains, every command through the safety filter of
/// SPEC.md §4b ([`crate::filter`]), the filter's own baseline.
#[derive(Debug, Clone, Default)]
pub struct Cbf {
    /// The APF that proposes the commands.
    pub apf: Apf,
}

impl Controller for Cbf {
    fn name(&self) -> &str {
        "cbf"
    }

    fn accelerations(&self, ctx: &StepContext<'_>, rng: &mut ChaCha8Rng, out: &mut [Vector]) {
        self.apf.accelerations(ctx, rng, out);
    }

    fn always_filtered(&self) -> bool {
        true
    }
}

/// A registered controller with the APF and optimiser parameters of `scenario`.
pub fn controller_by_name(name: &str, scenario: &Scenario) -> Result<Box<dyn Controller>> {
    let params = scenario.apf;
    if let Some(optimised) = OptimisedApf::named(name, params, &scenario.optimiser) {
        return Ok(Box::new(optimised));
    }
    match name {
        "apf" => Ok(Box::new(Apf { params })),
        "fsa-apf" => Ok(Box::new(FsaApf { params })),
        "cbf" => Ok(Box::new(Cbf { apf: Apf { params } })),
        _ => Err(FsapioError::Invalid {
            name: "controller",
            problem: format!(
                "unknown controller {name:?}; the controllers are {}",
                CONTROLLER_NAMES.join(", ")
            ),
        }),
    }
}
