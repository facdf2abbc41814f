//! Saving and restoring a simulation's state ([`crate::simulation::state`]): a child of
//! the engine, so that it reads the fields the state is made of.

use super::Simulation;
use crate::error::Result;
use crate::metrics::run::MetricsAccumulator;
use crate::simulation::state::{row, vector, RngState, SimulationState, STATE_FORMAT};

impl Simulation<'_> {
    /// The state every future step depends on (see [`crate::simulation::state`]).
    pub fn state(&self) -> SimulationState {
        SimulationState {
            format: STATE_FORMAT,
            step_index: self.step_index,
            positions: self.positions.iter().map(row).collect(),
            velocities: self.velocities.iter().map(row).collect(),
            accelerations: self.accelerations.iter().map(row).collect(),
            external_accelerations: self.external_accelerations.as_ref().map(|a| a.iter().map(row).collect()),
            filter_external: self.filter_external,
            radii: self.radii.clone(),
            rng: RngState::of(&self.rng),
            filter: self.filter.carried(),
        }
    }

    /// Puts this simulation (same scenario, controller and frame) in `state`: from
    /// here on it steps bit for bit as the simulation the state was taken from. The
    /// state is checked first (an error names the bad field and changes nothing). The
    /// run metrics restart at the restored state (see [`crate::simulation::state`]).
    pub fn restore_state(&mut self, state: &SimulationState) -> Result<()> {
        state.validate(self.positions.len())?;
        self.step_index = state.step_index;
        self.time = state.step_index as f64 * self.scenario.sim.dt;
        self.positions = state.positions.iter().map(vector).collect();
        self.velocities = state.velocities.iter().map(vector).collect();
        self.accelerations = state.accelerations.iter().map(vector).collect();
        self.external_accelerations =
            state.external_accelerations.as_ref().map(|a| a.iter().map(vector).collect());
        self.filter_external = state.filter_external;
        self.radii.clone_from(&state.radii);
        self.rng = state.rng.to_rng();
        self.filter.restore_carried(&state.filter);
        self.guidance.targets_at(self.time, &mut self.targets, &mut self.target_velocities);
        let n = self.positions.len();
        self.metrics = MetricsAccumulator::new(
            self.scenario.metrics,
            self.scenario.safety.indicators.perception_radius,
            self.guidance.final_targets(n),
            self.radii.clone(),
        );
        self.assess(true)?;
        self.observe();
        Ok(())
    }
}
