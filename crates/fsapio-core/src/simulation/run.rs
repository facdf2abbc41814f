//! One way to run a scenario: the controller by name, the frame (given, or the default
//! frame), the simulation, its steps to the scenario's duration and its recording.
//! [`run`] is what `fsapio.simulate` calls, [`start`] what `fsapio.Simulation` calls,
//! and a batch ([`crate::simulation::batch`]) runs its jobs through [`run`];
//! [`Simulation::run`] steps a simulation already started.

use crate::control::controller::Controller;
use crate::control::registry::controller_by_name;
use crate::error::Result;
use crate::safety::model::SafetyModel;
use crate::safety::rows::row_width;
use crate::scenario::Scenario;
use crate::simulation::engine::Simulation;
use crate::simulation::frame::check::require_frame_fits;
use crate::simulation::frame::general::default_frame;
use crate::simulation::options::RunOptions;
use crate::simulation::recording::Recording;
use std::collections::BTreeMap;
use std::sync::Arc;

/// A run's recording and metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOutput {
    /// The recorded arrays.
    pub recording: Recording,
    /// The metrics by name.
    pub metrics: BTreeMap<String, f64>,
    /// The frame the scores were computed in.
    pub safety_model: SafetyModel,
}

/// The registered controller `name` ([`controller_by_name`]) with `scenario`'s `apf`
/// and `optimiser` parameters, shareable by simulations that own what they use.
pub fn controller(name: &str, scenario: &Scenario) -> Result<Arc<dyn Controller>> {
    Ok(controller_by_name(name, scenario.apf, &scenario.optimiser)?.into())
}

/// A simulation of `scenario` flown by the controller named `controller` (see
/// [`self::controller`]), seeded with `seed`, scoring in `frame` — checked against the
/// scenario — or, when `None`, in the scenario's default frame ([`default_frame`]: the
/// general frame, or a calibration, which calls `options.before_step()` before each of
/// its steps).
pub fn start(
    scenario: &Scenario,
    controller: &str,
    frame: Option<SafetyModel>,
    seed: u64,
    options: &RunOptions<'_>,
) -> Result<Simulation<'static>> {
    let controller = self::controller(controller, scenario)?;
    let frame = match frame {
        Some(frame) => frame,
        None => default_frame(scenario, options)?,
    };
    Simulation::new_shared(scenario, controller, frame, seed)
}

/// [`start`], then [`Simulation::run`]: the run of `scenario` to its duration, recorded
/// as `options.record` says. What can be refused is refused before anything is flown
/// (the calibration included): an invalid scenario, a recording beyond
/// `options.record.max_bytes`, a frame that does not fit the scenario.
pub fn run(
    scenario: &Scenario,
    controller: &str,
    frame: Option<SafetyModel>,
    seed: u64,
    options: &RunOptions<'_>,
) -> Result<SimOutput> {
    scenario.validate()?;
    let steps = scenario.flight_steps()?;
    let m = row_width(&scenario.safety.indicators, !scenario.obstacles.is_empty());
    options.record.check_budget(steps, scenario.positions.len(), m)?;
    if let Some(frame) = &frame {
        require_frame_fits(frame, scenario)?;
    }
    start(scenario, controller, frame, seed, options)?.run(options)
}

impl Simulation<'_> {
    /// Runs to the scenario's duration (from the current step on), recording as
    /// `options.record` says (see [`crate::simulation::recording`]) and calling
    /// `options.before_step()` before every step (an interrupted run returns
    /// [`crate::error::FsapioError::Interrupted`] and nothing of its recording). Fails
    /// before the first step when the recording would exceed `options.record.max_bytes`;
    /// the buffers are reserved once.
    pub fn run(mut self, options: &RunOptions<'_>) -> Result<SimOutput> {
        let record = options.record;
        let every = record.every.max(1);
        let steps = self.total_steps();
        let (n, m) = (self.positions().len(), self.safety_model().n_features);
        record.check_budget(steps, n, m)?;
        let mut recording = Recording::try_with_capacity(record.arrays, record.snapshots(steps), n, m)?;
        let snapshot = |sim: &Simulation<'_>, recording: &mut Recording| {
            recording.push(sim.time(), sim.positions(), sim.velocities(), &sim.assessment);
        };
        if self.step_index() % every == 0 {
            snapshot(&self, &mut recording);
        }
        while self.step_index() < steps {
            options.before_step()?;
            self.try_step()?;
            if self.step_index() % every == 0 {
                snapshot(&self, &mut recording);
            }
        }
        let metrics = self.metrics();
        Ok(SimOutput { recording, metrics, safety_model: self.safety_model().clone() })
    }
}
