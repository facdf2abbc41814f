//! The engine's part of the world as drones meet it (docs/method.md §7): the steps of
//! [`super::Simulation::advance`] that change when some effect is on (what the
//! simulation then holds: [`crate::simulation::imperfect`]). A simulation whose
//! scenario is the ideal world has none of it, and steps as before bit for bit.

use super::Simulation;
use crate::control::apf::attraction;
use crate::math::Vector;
use crate::metrics::perception::PerceivedStep;
use crate::parallel::Parallelism;
use crate::simulation::perception::Frame;
use crate::world::dynamics::integrate_in_world;
use std::collections::BTreeMap;

impl Simulation<'_> {
    /// The perceived swarm and assessment of the current state (after the true one).
    pub(super) fn perceive(&mut self) {
        let Some(world) = self.world.as_deref_mut() else { return };
        let Some(perception) = &world.perception else { return };
        let frame = Frame {
            field: &self.field,
            params: &self.scenario.safety.indicators,
            model: &self.model,
            thresholds: &self.thresholds,
        };
        world.perceived.update(
            perception,
            &self.assessment.neighbors,
            self.lists.complete(&self.assessment),
            (&self.positions, &self.velocities),
            (&self.targets, &self.target_velocities),
            frame,
        );
    }

    /// The perception metrics of the current state.
    pub(super) fn observe_perception(&mut self) {
        let Some(world) = self.world.as_deref_mut() else { return };
        let Some(metrics) = &mut world.perception_metrics else { return };
        let perceived = &world.perceived;
        metrics.observe(&PerceivedStep {
            true_zones: &self.assessment.zones,
            perceived_zones: &perceived.zones,
            observations: self.assessment.neighbors.entries().len(),
            unseen: perceived.unseen,
            min_separation: perceived.min_separation,
        });
    }

    /// The world's part of the commands of a step the controller flew: a drone that does
    /// not cooperate flies its route (attraction and damping toward its target, fixed
    /// gains, from its own estimate), and in planar flight every command is horizontal.
    pub(super) fn world_commands(&self, commands: &mut [Vector]) {
        let Some(world) = self.world.as_deref() else { return };
        let params = &self.scenario.apf;
        let (positions, velocities) = match world.perceived() {
            Some(perceived) => (&perceived.positions[..], &perceived.velocities[..]),
            None => (&self.positions[..], &self.velocities[..]),
        };
        for (i, a) in commands.iter_mut().enumerate() {
            if !world.cooperative[i] {
                let offset = positions[i] - self.targets[i];
                *a = attraction(&offset, params.k_a, params.attraction_length)
                    - (velocities[i] - self.target_velocities[i]) * params.k_v;
            }
        }
        self.project_commands(commands);
    }

    /// In planar flight, every command made horizontal.
    pub(super) fn project_commands(&self, commands: &mut [Vector]) {
        let limits = self.scenario.sim.limits();
        if limits.planar {
            commands.iter_mut().for_each(|a| *a = limits.in_plane(*a));
        }
    }

    /// Integrates one step in the world (lag, wind, planar flight), then advances the
    /// gusts and records the drones' broadcast of the new step.
    pub(super) fn integrate_world(&mut self, par: Parallelism) {
        let world = self.world.as_deref_mut().expect("a world");
        let sim = self.scenario.sim;
        let wind = self.scenario.wind;
        let disturbances = match &world.gusts {
            Some(gusts) => {
                gusts.disturbances(&wind, &mut world.disturbances);
                Some(&world.disturbances[..])
            }
            None => None,
        };
        integrate_in_world(
            &mut self.positions,
            &mut self.velocities,
            &mut world.delivered,
            &self.accelerations,
            disturbances,
            &sim,
            par,
        );
        if let Some(gusts) = &mut world.gusts {
            gusts.advance(&wind, world.seed, self.step_index as u64, sim.dt, par);
        }
        if let Some(perception) = &mut world.perception {
            perception.advance(self.step_index as i64 + 1, &self.positions, &self.velocities);
        }
    }

    /// Adds the perception metrics, if any, to `metrics`.
    pub(super) fn add_world_metrics(&self, metrics: &mut BTreeMap<String, f64>) {
        if let Some(m) = self.world.as_deref().and_then(|w| w.perception_metrics.as_ref()) {
            m.add_to(metrics);
        }
    }
}
