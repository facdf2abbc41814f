//! The simulation engine: assess → control → clip → integrate, step after step.
//!
//! Per step (Δt):
//! 1. the controller's accelerations (or the commands set from outside), through the
//!    safety filter when the step is filtered ([`crate::filter`]);
//! 2. the double integrator ([`crate::world::dynamics`]): `a ← a·min(1, a_max/|a|)`,
//!    `v ← clip(v + a Δt, v_max)`, `p ← p + v Δt`;
//! 3. the targets advance with their leaders;
//! 4. the assessment of the new state: neighbour lists within R (grid: O(N k); one
//!    search shared with the next step's filter and the metrics,
//!    `simulation/lists.rs`), the indicators (plus the obstacle columns when the
//!    world has obstacles), the safety score in the frozen frame and the zones; the
//!    metrics observe it.
//!
//! Every per-drone pass runs serially or in parallel by the one rule of
//! [`crate::parallel`], with the same results.
//!
//! # The world as drones meet it
//! With any effect of docs/method.md §7 on (`engine/world.rs`): the controller sees the
//! swarm as its drones perceive it ([`crate::simulation::perception`]) and acts on the
//! zones they compute from it; a drone that does not cooperate flies its route; planar
//! flight keeps every command horizontal; the filter works on the beliefs with its
//! robust margins ([`crate::filter::step::FilterWorld`]); the integrator adds the lag
//! and the wind ([`crate::world::dynamics::step_in_world`]); the broadcasts enter the
//! history. Without any, the step is the one above, bit for bit.
//!
//! # The frozen frame
//! A simulation scores in the [`SafetyModel`] it is given, usually the scenario's
//! calibrated frame ([`crate::simulation::frame::calibrate::calibrate`]). Recorded scores,
//! zones and metrics always use that frame. With `safety.per_snapshot` the *controller* instead sees
//! the paper's per-snapshot scores ([`pca_score`] over the current N drones, which
//! always puts one drone at 0 and one at 1); docs/method.md §2 asks for both to be measured.

use crate::control::controller::{Controller, StepContext};
use crate::error::{FsapioError, Result};
use crate::filter::step::{partner_range, partner_range_in};
use crate::math::Vector;
use crate::matrix::RowMajorView;
use crate::metrics::run::{MetricsAccumulator, StepObservation};
use crate::parallel::Parallelism;
use crate::safety::assessment::Assessment;
use crate::safety::indicators::require_bounded_vectors;
use crate::safety::model::{pca_score, SafetyModel};
use crate::safety::zones::{Zone, ZoneThresholds};
use crate::scenario::Scenario;
use crate::simulation::imperfect;
use crate::simulation::lists::{Setup, StepLists};
use crate::world::dynamics::integrate;
use crate::world::guidance::Guidance;
use crate::world::obstacles::ObstacleField;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::sync::Arc;

mod saved;
mod world;

/// The controller a simulation runs: borrowed, or shared (for a simulation that must
/// own everything it uses, like the Python `Simulation`).
#[derive(Clone)]
enum ControllerHandle<'c> {
    Borrowed(&'c dyn Controller),
    Shared(Arc<dyn Controller>),
}

impl ControllerHandle<'_> {
    fn get(&self) -> &dyn Controller {
        match self {
            Self::Borrowed(controller) => *controller,
            Self::Shared(controller) => controller.as_ref(),
        }
    }
}

/// A running simulation.
#[derive(Clone)]
pub struct Simulation<'c> {
    scenario: Scenario,
    controller: ControllerHandle<'c>,
    model: SafetyModel,
    field: ObstacleField,
    guidance: Guidance,
    thresholds: ZoneThresholds,
    rng: ChaCha8Rng,
    pub(crate) step_index: usize,
    time: f64,
    positions: Vec<Vector>,
    velocities: Vec<Vector>,
    targets: Vec<Vector>,
    target_velocities: Vec<Vector>,
    accelerations: Vec<Vector>,
    /// Accelerations given with [`Simulation::set_accelerations`] for the next step.
    external_accelerations: Option<Vec<Vector>>,
    /// The safety assessment of the current state (neighbours … zones, frozen frame).
    pub(crate) assessment: Assessment,
    /// The complete neighbour lists of the current state shared by the filter and the
    /// metrics, when the assessment's are not enough ([`crate::simulation::lists`]).
    lists: StepLists,
    /// Whether the last step went through the safety filter (the next one is expected
    /// to as well: the lists are searched for it).
    last_filtered: bool,
    /// Scores and zones the controller acts on: the frozen-frame ones, or the
    /// per-snapshot ones when `safety.per_snapshot` is set (then empty = same).
    control_scores: Vec<f64>,
    control_zones: Vec<Zone>,
    metrics: MetricsAccumulator,
    /// The safety filter stage and whether the next external commands go through it.
    filter: crate::filter::StepFilter,
    filter_external: bool,
    /// Body radius per drone, m: the scenario's ([`Scenario::radii`]) unless
    /// [`Self::set_radii`] replaced them.
    radii: Vec<f64>,
    /// The world beyond perfect information (docs/method.md §7); `None` in the ideal one.
    world: Option<Box<imperfect::World>>,
}

impl<'c> Simulation<'c> {
    /// Starts a simulation of a validated copy of `scenario` under `controller`;
    /// `model` is the frozen frame the scores are computed in (see
    /// [`crate::simulation::frame::calibrate::calibrate`]); `seed` seeds the controller's
    /// random stream.
    pub fn new(
        scenario: &Scenario,
        controller: &'c dyn Controller,
        model: SafetyModel,
        seed: u64,
    ) -> Result<Self> {
        Self::start(scenario, ControllerHandle::Borrowed(controller), model, seed)
    }

    /// [`Self::new`] with a shared controller: the simulation borrows nothing.
    pub fn new_shared(
        scenario: &Scenario,
        controller: Arc<dyn Controller>,
        model: SafetyModel,
        seed: u64,
    ) -> Result<Simulation<'static>> {
        Simulation::start(scenario, ControllerHandle::Shared(controller), model, seed)
    }

    fn start(
        scenario: &Scenario,
        controller: ControllerHandle<'c>,
        model: SafetyModel,
        seed: u64,
    ) -> Result<Self> {
        scenario.validate()?;
        let n = scenario.positions.len();
        let field = ObstacleField::new(scenario.obstacle_list()?);
        crate::simulation::frame::check::require_frame_fits(&model, scenario)?;
        let guidance = Guidance::new(scenario.groups.clone());
        let mut targets = vec![Vector::zeros(); n];
        let mut target_velocities = vec![Vector::zeros(); n];
        guidance.targets_at(0.0, &mut targets, &mut target_velocities);
        let radii = scenario.radii();
        let metrics = MetricsAccumulator::new(
            scenario.metrics,
            scenario.safety.indicators.perception_radius,
            guidance.final_targets(n),
            radii.clone(),
        );
        let mut sim = Self {
            thresholds: ZoneThresholds::new(scenario.safety.theta1, scenario.safety.theta2)?,
            scenario: scenario.clone(),
            controller,
            model,
            field,
            guidance,
            rng: ChaCha8Rng::seed_from_u64(seed),
            step_index: 0,
            time: 0.0,
            positions: scenario.positions.clone(),
            velocities: scenario.velocities.clone(),
            targets,
            target_velocities,
            accelerations: vec![Vector::zeros(); n],
            external_accelerations: None,
            assessment: Assessment::default(),
            lists: StepLists::default(),
            last_filtered: false,
            control_scores: Vec::new(),
            control_zones: Vec::new(),
            metrics,
            filter: Default::default(),
            filter_external: false,
            radii,
            world: imperfect::World::new(scenario, seed),
        };
        sim.assess(true)?;
        sim.observe();
        Ok(sim)
    }

    /// Neighbour lists, indicators, scores and zones of the current state; `checked`:
    /// refused when the neighbour lists would pass their limit (see [`Self::try_step`]).
    fn assess(&mut self, checked: bool) -> Result<()> {
        let s = &self.scenario;
        // The complete range the filter (of a step expected to be filtered) and the
        // metrics will read at this state (crate::simulation::lists).
        let filter = (self.last_filtered || self.controller_filtered()).then(|| match &self.world {
            None => partner_range(&self.velocities, &self.radii, &s.filter, &s.sim),
            Some(world) => {
                let world = world.filter_world(s.safety.indicators.perception_radius);
                partner_range_in(&self.velocities, &self.radii, &s.filter, &s.sim, &world)
            }
        });
        let wanted = match (filter, self.metrics.pair_reach_next()) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        let setup = Setup {
            field: &self.field,
            params: &s.safety.indicators,
            model: &self.model,
            thresholds: &self.thresholds,
        };
        let state = (&self.positions[..], &self.velocities[..]);
        self.lists.assess(&mut self.assessment, state, setup, wanted, checked)?;
        self.perceive();
        let m = self.model.n_features;
        if self.scenario.safety.per_snapshot {
            let rows = match self.world.as_deref().and_then(imperfect::World::perceived) {
                Some(perceived) => &perceived.rows,
                None => &self.assessment.rows,
            };
            let view = RowMajorView::new(rows, self.positions.len(), m).expect("N rows of M");
            self.control_scores = pca_score(view, self.scenario.safety.variance_threshold)
                .unwrap_or_else(|_| vec![0.0; self.positions.len()]);
            self.control_zones = self.control_scores.iter().map(|&s| self.thresholds.classify(s)).collect();
        }
        Ok(())
    }

    fn observe(&mut self) {
        self.observe_perception();
        self.metrics.observe(&StepObservation {
            time: self.time,
            positions: &self.positions,
            velocities: &self.velocities,
            targets: &self.targets,
            neighbors: &self.assessment.neighbors,
            obstacles: &self.field,
            indicators: &self.assessment.indicators,
            scores: &self.assessment.scores,
            zones: &self.assessment.zones,
            complete_lists: self.lists.complete(&self.assessment),
        });
    }

    /// What the controller sees at the current state: the true state, or, when the
    /// drones' information is imperfect, the swarm as they perceive it and the zones
    /// they compute from it ([`crate::simulation::perception`]).
    pub fn context(&self) -> StepContext<'_> {
        let per_snapshot = self.scenario.safety.per_snapshot;
        let perceived = self.world.as_deref().and_then(imperfect::World::perceived);
        let (scores, zones) = match perceived {
            _ if per_snapshot => (&self.control_scores[..], &self.control_zones[..]),
            Some(perceived) => (&perceived.scores[..], &perceived.zones[..]),
            None => (&self.assessment.scores[..], &self.assessment.zones[..]),
        };
        let mut ctx = StepContext {
            time: self.time,
            dt: self.scenario.sim.dt,
            positions: &self.positions,
            velocities: &self.velocities,
            targets: &self.targets,
            target_velocities: &self.target_velocities,
            neighbors: &self.assessment.neighbors,
            obstacles: &self.field,
            scores,
            zones,
            model: &self.model,
            indicator_params: &self.scenario.safety.indicators,
            limits: self.scenario.sim.limits(),
            separation: &self.scenario.metrics,
            radii: &self.radii,
            filter: (self.scenario.filter.cbf || self.controller.get().always_filtered())
                .then_some(self.scenario.filter),
            beliefs: None,
        };
        if let Some(p) = perceived {
            ctx.positions = &p.positions;
            ctx.velocities = &p.velocities;
            ctx.targets = &p.targets;
            ctx.target_velocities = &p.target_velocities;
            ctx.neighbors = &p.lists;
            ctx.beliefs = self.world.as_deref().and_then(imperfect::World::beliefs);
        }
        ctx
    }

    /// Replaces the controller's output for the next [`Self::step`] only: that step
    /// integrates `accelerations` (m/s², one per drone, finite) after the same a_max
    /// clip, and the controller is not called (its random stream does not advance).
    /// A second call before the step replaces the first.
    pub fn set_accelerations(&mut self, accelerations: &[Vector]) -> Result<()> {
        self.set_accelerations_filtered(accelerations, false)
    }

    /// [`Self::set_accelerations`], through the safety filter when `filter` is true (a
    /// shield for the user's own controller; `filter.*` parameters as for the
    /// controllers, whatever `filter.cbf` says).
    pub fn set_accelerations_filtered(&mut self, accelerations: &[Vector], filter: bool) -> Result<()> {
        if accelerations.len() != self.positions.len() {
            return Err(FsapioError::Shape {
                name: "accelerations",
                found: format!("({}, 3)", accelerations.len()),
                expected: format!("({}, 3), one row per drone", self.positions.len()),
            });
        }
        require_bounded_vectors("accelerations", accelerations)?;
        self.external_accelerations = Some(accelerations.to_vec());
        self.filter_external = filter;
        Ok(())
    }

    /// Replaces the body radius of each drone (m, finite, > 0; one per drone), used by
    /// the safety filter's separations D_s = rᵢ + rⱼ + `filter.margin` and
    /// D_o = rᵢ + `filter.obstacle_margin`, and by the collision metrics from the next
    /// step on. Default: the scenario's ([`Scenario::radii`]), which a scenario gives
    /// with its own per-drone radii; this is the override.
    pub fn set_radii(&mut self, radii: &[f64]) -> Result<()> {
        if radii.len() != self.positions.len() {
            return Err(FsapioError::Shape {
                name: "radii",
                found: format!("({},)", radii.len()),
                expected: format!("({},), one per drone", self.positions.len()),
            });
        }
        for &r in radii {
            crate::error::require_positive("radii", r)?;
            crate::error::require_within_limit("radii", r)?;
        }
        self.radii = radii.to_vec();
        self.metrics.set_radii(radii);
        Ok(())
    }

    /// Advances one time step Δt. The neighbour lists are built without the limit of
    /// [`Self::try_step`] (a swarm that packs itself denser than
    /// [`crate::limits::MAX_NEIGHBOR_ENTRIES`] allows is built anyway); every entry
    /// point a user's swarm reaches calls [`Self::try_step`].
    pub fn step(&mut self) {
        // Unchecked: never refuses.
        let _ = self.advance(false);
    }

    /// [`Self::step`], refused with [`FsapioError::TooManyNeighbors`] when the new
    /// state's neighbour lists would hold more than
    /// [`crate::limits::MAX_NEIGHBOR_ENTRIES`] entries — checked before they are built,
    /// so a swarm that packs itself that densely during a run fails cleanly instead of
    /// aborting on an allocation. The refused step has moved the drones but not
    /// assessed them: the simulation cannot go on. Otherwise exactly [`Self::step`].
    pub fn try_step(&mut self) -> Result<()> {
        self.advance(true)
    }

    fn advance(&mut self, checked: bool) -> Result<()> {
        let sim = self.scenario.sim;
        let filtered = if let Some(external) = self.external_accelerations.take() {
            self.accelerations.copy_from_slice(&external);
            let mut accelerations = std::mem::take(&mut self.accelerations);
            self.project_commands(&mut accelerations);
            self.accelerations = accelerations;
            self.filter_external
        } else {
            let mut accelerations = std::mem::take(&mut self.accelerations);
            let mut rng = self.rng.clone();
            self.controller.get().accelerations(&self.context(), &mut rng, &mut accelerations);
            self.rng = rng;
            self.world_commands(&mut accelerations);
            self.accelerations = accelerations;
            self.scenario.filter.cbf || self.controller.get().always_filtered()
        };
        if filtered {
            let (s, field) = (&self.scenario, &self.field);
            let shared = self.lists.complete(&self.assessment);
            match &self.world {
                None => self.filter.apply(
                    &self.positions,
                    &self.velocities,
                    &self.radii,
                    field,
                    &s.filter,
                    &sim,
                    &mut self.accelerations,
                    shared,
                ),
                Some(world) => self.filter.apply_in_world(
                    &self.positions,
                    &self.velocities,
                    &self.radii,
                    field,
                    &s.filter,
                    &sim,
                    &mut self.accelerations,
                    shared,
                    &world.filter_world(s.safety.indicators.perception_radius),
                ),
            }
        }
        self.last_filtered = filtered;
        let par = Parallelism::of_swarm(self.positions.len());
        if self.world.is_some() {
            self.integrate_world(par);
        } else {
            integrate(&mut self.positions, &mut self.velocities, &self.accelerations, &sim, par);
        }
        self.step_index += 1;
        self.time = self.step_index as f64 * sim.dt;
        self.guidance.targets_at(self.time, &mut self.targets, &mut self.target_velocities);
        self.assess(checked)?;
        self.observe();
        Ok(())
    }

    /// Number of steps of the scenario's duration (the scenario was validated: at most
    /// [`crate::limits::MAX_STEPS`]).
    pub fn total_steps(&self) -> usize {
        self.scenario.flight_steps().unwrap_or(crate::limits::MAX_STEPS as usize)
    }

    /// The body radius of each drone, m (the scenario's, or those of [`Self::set_radii`]).
    pub fn radii(&self) -> &[f64] {
        &self.radii
    }

    /// Positions, m.
    pub fn positions(&self) -> &[Vector] {
        &self.positions
    }

    /// Velocities, m/s.
    pub fn velocities(&self) -> &[Vector] {
        &self.velocities
    }

    /// Current scores (frozen frame).
    pub fn scores(&self) -> &[f64] {
        &self.assessment.scores
    }

    /// Current zones (frozen frame).
    pub fn zones(&self) -> &[Zone] {
        &self.assessment.zones
    }

    /// The accelerations integrated by the last step (before the a_max clip; zeros
    /// before the first step).
    pub fn accelerations(&self) -> &[Vector] {
        &self.accelerations
    }

    /// Steps taken.
    pub fn step_index(&self) -> usize {
        self.step_index
    }

    /// The frozen frame the scores are computed in.
    pub fn safety_model(&self) -> &SafetyModel {
        &self.model
    }

    /// The scenario (validated copy).
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The metrics of the steps observed so far (the initial state included).
    pub fn metrics(&self) -> BTreeMap<String, f64> {
        let mut metrics = self.metrics.finish();
        self.filter.add_metrics(&mut metrics);
        if self.filter.used() {
            // Final targets closer than the filter's D_s: drones that cannot all arrive.
            let targets = self.guidance.final_targets(self.positions.len());
            let close = crate::filter::unreachable_goals(&targets, &self.radii, self.scenario.filter.margin);
            metrics.insert("filter_unreachable_goals".into(), close.len() as f64);
        }
        self.add_world_metrics(&mut metrics);
        metrics
    }

    /// Per drone: whether the safety filter changed its command in the last filtered
    /// step (empty before the first one).
    pub fn filter_active(&self) -> Vec<bool> {
        self.filter.active()
    }

    /// Current indicator rows (N × M, row-major).
    pub fn indicator_rows(&self) -> &[f64] {
        &self.assessment.rows
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    // --- The learning environments (crate::simulation::worlds).

    /// The controller's command for the current state (m/s², before the a_max clip),
    /// as [`Self::step`] would compute it, advancing the random stream as that step
    /// would: after `set_accelerations(command)` the next step flies what the
    /// controller would have flown (unfiltered) with the same stream afterwards. For
    /// residual actions (command + correction) and drones flown by the controller
    /// while others are driven from outside.
    pub fn controller_command(&mut self) -> Vec<Vector> {
        let mut command = self.accelerations.clone();
        let mut rng = self.rng.clone();
        self.controller.get().accelerations(&self.context(), &mut rng, &mut command);
        self.rng = rng;
        self.world_commands(&mut command);
        command
    }

    /// Whether the steps this simulation's controller flies go through the safety
    /// filter (`filter.cbf`, or a controller that always is).
    pub fn controller_filtered(&self) -> bool {
        self.scenario.filter.cbf || self.controller.get().always_filtered()
    }

    /// The current targets (m), moving with their leaders.
    pub fn targets(&self) -> &[Vector] {
        &self.targets
    }

    /// The final targets (m): where the leaders stop.
    pub fn final_targets(&self) -> Vec<Vector> {
        self.guidance.final_targets(self.positions.len())
    }

    /// The obstacles.
    pub fn obstacle_field(&self) -> &ObstacleField {
        &self.field
    }

    /// The neighbour lists of the current state (within the perception radius R).
    pub fn neighbor_lists(&self) -> &crate::world::neighbors::NeighborLists {
        &self.assessment.neighbors
    }

    /// Neighbour lists of the current state that hold every pair within their radius
    /// ([`crate::world::neighbors::NeighborLists::complete_within`]), if the step has
    /// any: what a consumer of drone pairs beyond the assessment (the safety filter, a
    /// conflict search) may read instead of searching its own.
    pub fn complete_neighbor_lists(&self) -> Option<&crate::world::neighbors::NeighborLists> {
        self.lists.complete(&self.assessment)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::registry::controller_by_name;
    use crate::metrics::run::METRIC_NAMES;
    use crate::simulation::frame::calibrate::snapshot_frame;

    #[test]
    fn a_run_reports_exactly_the_metric_names() {
        let mut scenario = Scenario::antipodal(2, 10.0, 0, 0.0);
        scenario.sim.duration = 0.2;
        let controller = controller_by_name("apf", scenario.apf, &scenario.optimiser).unwrap();
        let mut sim =
            Simulation::new(&scenario, controller.as_ref(), snapshot_frame(&scenario).unwrap(), 0).unwrap();
        for _ in 0..sim.total_steps() {
            sim.step();
        }
        let names: Vec<String> = sim.metrics().into_keys().collect();
        assert_eq!(names, METRIC_NAMES);
    }
}
