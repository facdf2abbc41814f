//! Saving and restoring a simulation's state ([`crate::simulation::state`]): a child of
//! the engine, so that it reads the fields the state is made of.

use super::Simulation;
use crate::error::Result;
use crate::metrics::run::MetricsAccumulator;
use crate::simulation::state::{row, vector, RngState, SimulationState, WorldState, STATE_FORMAT};
use crate::world::perception::History;
use crate::world::wind::Gusts;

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
            world: self.world.as_deref().map(|world| WorldState {
                delivered: world.delivered.iter().map(row).collect(),
                gusts: world
                    .gusts
                    .as_ref()
                    .map_or_else(Vec::new, |g| g.velocities().iter().map(row).collect()),
                history: world.perception.as_ref().and_then(|p| p.history()).map_or_else(Vec::new, |h| {
                    h.rows()
                        .map(|(p, v)| (p.iter().map(row).collect(), v.iter().map(row).collect()))
                        .collect()
                }),
                history_newest: world
                    .perception
                    .as_ref()
                    .and_then(|p| p.history())
                    .map_or(0, History::newest),
            }),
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
        self.restore_world(state);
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

    /// The world's part of a restore (see [`crate::simulation::state`]): from the state's
    /// `world`, or as at the start of a run at the restored state.
    fn restore_world(&mut self, state: &SimulationState) {
        let Some(seed) = self.world.as_deref().map(|w| w.seed) else { return };
        let Some(mut world) = crate::simulation::imperfect::World::seeded(&self.scenario, seed) else {
            return;
        };
        let step = self.step_index as i64;
        if let Some(perception) = &mut world.perception {
            let steps = self.scenario.comms.history_steps(self.scenario.sim.dt);
            let history = match &state.world {
                Some(saved) if saved.history.len() == steps => {
                    let rows: Vec<_> = saved
                        .history
                        .iter()
                        .map(|(p, v)| (p.iter().map(vector).collect(), v.iter().map(vector).collect()))
                        .collect();
                    History::restored(saved.history_newest, &rows)
                }
                _ => History::new(steps, step, &self.positions, &self.velocities, self.scenario.sim.dt),
            };
            if perception.history().is_some() {
                perception.set_history(history);
            } else {
                perception.advance(step, &self.positions, &self.velocities);
            }
        }
        if let Some(saved) = &state.world {
            world.delivered = saved.delivered.iter().map(vector).collect();
            if world.gusts.is_some() && saved.gusts.len() == self.positions.len() {
                world.gusts = Some(Gusts::from_velocities(saved.gusts.iter().map(vector).collect()));
            }
        }
        self.world = Some(world);
    }
}
