//! The controller interface every method plugs into, and the APF controllers.
//!
//! A [`Controller`] maps the state of one step to an acceleration command for every
//! drone; the simulator clips it to a_max and integrates. Controllers see the
//! neighbour lists, obstacles, targets and the safety scores and zones the simulator
//! computed with the scenario's frozen [`crate::safety::model::SafetyModel`], and get a seeded random
//! stream, so optimiser-based controllers (PSO, PIO, FSA-PIO) and user-written ones
//! need no change to the simulator.

use crate::control::apf::{ApfParams, DroneState, FieldLimits, Gains};
use crate::control::field::apf_acceleration_at;
use crate::filter::FilterParams;
use crate::math::Vector;
use crate::parallel::for_each_drone;
use crate::safety::indicators::IndicatorParams;
use crate::safety::model::SafetyModel;
use crate::safety::zones::Zone;
pub use crate::world::dynamics::Limits;
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use crate::world::separation::Separation;
use rand_chacha::ChaCha8Rng;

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
    /// The dynamic limits the commands are clipped to.
    pub limits: Limits,
    /// The separations asked for (the passing field's margins, the optimisers'
    /// trigger and look-ahead).
    pub separation: &'a Separation,
    /// Body radius r_i of every drone, m (the scenario's; empty: every drone
    /// `metrics.body_radius`), indexed by drone (rows map through [`Self::drone_of`]).
    pub radii: &'a [f64],
    /// The safety filter's parameters when this step's commands go through the filter
    /// (`filter.cbf`, or a controller that is always filtered), else `None`: what the
    /// optimiser plans against (docs/method.md §4b).
    pub filter: Option<FilterParams>,
    /// Under imperfect information (docs/method.md §7), what the rows of the per-drone
    /// slices are: then `positions`, `velocities`, `targets` and `target_velocities`
    /// hold N + E rows — each drone's estimate of itself, then every drone's beliefs
    /// about its neighbours — and drone i's list in `neighbors` points at i's beliefs
    /// (docs/method.md §7), so reading `positions[nb.index]` reads what
    /// i believes. `None` with perfect information: row i is drone i, now.
    pub beliefs: Option<Beliefs<'a>>,
}

/// What the rows of a [`StepContext`]'s per-drone slices describe under imperfect
/// information.
#[derive(Debug, Clone, Copy)]
pub struct Beliefs<'a> {
    /// The age of each row's information, s (0 for the drones' own estimates).
    pub ages: &'a [f64],
    /// The drone each row describes.
    pub drone_of: &'a [usize],
}

impl StepContext<'_> {
    /// The number of drones N (the per-drone slices may hold more rows, see
    /// [`Self::beliefs`]).
    pub fn swarm_size(&self) -> usize {
        self.neighbors.len()
    }

    /// The drone that row `row` of the per-drone slices describes.
    pub fn drone_of(&self, row: usize) -> usize {
        self.beliefs.map_or(row, |b| b.drone_of[row])
    }

    /// The age of the information in row `row`, s (0 with perfect information).
    pub fn age(&self, row: usize) -> f64 {
        self.beliefs.map_or(0.0, |b| b.ages[row])
    }

    /// The body radius r, m, of the drone that row `row` of the per-drone slices
    /// describes.
    pub fn radius(&self, row: usize) -> f64 {
        self.radii.get(self.drone_of(row)).copied().unwrap_or(self.separation.body_radius)
    }

    /// Drone i's state for the potential field.
    pub fn drone(&self, index: usize) -> DroneState<'_> {
        DroneState {
            index,
            positions: self.positions,
            velocities: self.velocities,
            targets: self.targets,
            target_velocities: self.target_velocities,
            limits: FieldLimits::new(self.limits, self.separation),
            // The field indexes its radii by row; under imperfect information the rows
            // are beliefs, not drones, and the field takes `metrics.body_radius` for
            // every drone (the filter and the safe set still take each drone's own).
            radii: if self.beliefs.is_some() { &[] } else { self.radii },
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
            let (neighbours, distances) = (ctx.neighbors.of(i), ctx.neighbors.distances_of(i));
            apf_acceleration_at(&ctx.drone(i), neighbours, distances, ctx.obstacles, &self.params, gains)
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
            let (neighbours, distances) = (ctx.neighbors.of(i), ctx.neighbors.distances_of(i));
            apf_acceleration_at(&ctx.drone(i), neighbours, distances, ctx.obstacles, &self.params, gains)
        });
    }
}

/// `cbf`: plain APF with fixed gains, every command through the safety filter of
/// docs/method.md §4b ([`crate::filter`]), the filter's own baseline.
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
