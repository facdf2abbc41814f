//! The engine's part of the world as drones meet it (docs/method.md §7): what a
//! simulation holds beyond the state of §1–§6 when some effect is on, and the steps
//! of [`super::Simulation::advance`] it changes. A simulation whose scenario is the
//! ideal world ([`Scenario::is_ideal_world`]) has none of it, and steps as before bit
//! for bit.

use super::Simulation;
use crate::control::apf::attraction;
use crate::control::controller::Beliefs;
use crate::filter::robust::Uncertainty;
use crate::filter::step::FilterWorld;
use crate::math::Vector;
use crate::metrics::perception::{PerceivedStep, PerceptionMetrics};
use crate::parallel::Parallelism;
use crate::scenario::Scenario;
use crate::simulation::perception::{Frame, PerceivedSwarm};
use crate::world::dynamics::integrate_in_world;
use crate::world::noise::world_seed;
use crate::world::perception::Perception;
use crate::world::wind::Gusts;
use std::collections::BTreeMap;

/// What a simulation in a world beyond §1–§6 holds.
#[derive(Debug, Clone)]
pub(crate) struct World {
    /// The world seed ([`world_seed`] of the run's seed).
    pub(crate) seed: u64,
    /// The drones' information, when it is imperfect.
    pub(crate) perception: Option<Perception>,
    /// The perceived swarm of the current state (with `perception`).
    pub(crate) perceived: PerceivedSwarm,
    /// The metrics of the perception (with `perception`).
    pub(crate) perception_metrics: Option<PerceptionMetrics>,
    /// Whether each drone cooperates (one per drone).
    pub(crate) cooperative: Vec<bool>,
    /// The delivered acceleration of every drone, m/s² (the actuator lag's state).
    pub(crate) delivered: Vec<Vector>,
    /// The gusts, when there is wind.
    pub(crate) gusts: Option<Gusts>,
    disturbances: Vec<Vector>,
    /// The filter's bounds.
    pub(crate) uncertainty: Uncertainty,
}

impl World {
    /// The world of `scenario`, starting at its initial state, for a run seeded `seed`;
    /// `None` for the ideal world.
    pub(crate) fn new(scenario: &Scenario, seed: u64) -> Option<Box<Self>> {
        Self::seeded(scenario, world_seed(seed))
    }

    /// [`Self::new`] with the world seed itself.
    pub(crate) fn seeded(scenario: &Scenario, seed: u64) -> Option<Box<Self>> {
        if scenario.is_ideal_world() {
            return None;
        }
        let n = scenario.positions.len();
        let (sim, sense, comms) = (&scenario.sim, scenario.sense, scenario.comms);
        let perception = Perception::is_imperfect(&sense, &comms).then(|| {
            Perception::new(
                seed,
                sense,
                comms,
                sim.planar,
                sim.dt,
                0,
                &scenario.positions,
                &scenario.velocities,
            )
        });
        let perception_metrics = perception
            .is_some()
            .then(|| PerceptionMetrics::new(scenario.safety.indicators.perception_radius));
        Some(Box::new(Self {
            seed,
            perception,
            perceived: PerceivedSwarm::default(),
            perception_metrics,
            cooperative: (0..n).map(|i| scenario.is_cooperative(i)).collect(),
            delivered: vec![Vector::zeros(); n],
            gusts: (!scenario.wind.is_calm()).then(|| Gusts::new(n, &scenario.wind, seed)),
            disturbances: Vec::new(),
            uncertainty: Uncertainty::new(
                sense.position_noise,
                sense.velocity_noise,
                sim.actuator_lag,
                sim.a_max,
                &scenario.wind,
            ),
        }))
    }

    /// What the safety filter knows in this world.
    pub(crate) fn filter_world(&self, perception_radius: f64) -> FilterWorld<'_> {
        FilterWorld {
            perception: self.perception.as_ref(),
            cooperative: &self.cooperative,
            delivered: &self.delivered,
            perception_radius,
            uncertainty: self.uncertainty,
            known: self.perceived().and_then(PerceivedSwarm::known),
        }
    }

    /// The perceived swarm, when the drones perceive.
    pub(crate) fn perceived(&self) -> Option<&PerceivedSwarm> {
        self.perception.as_ref().map(|_| &self.perceived)
    }

    /// The rows' ages and drones of the perceived swarm, when the drones perceive.
    pub(crate) fn beliefs(&self) -> Option<Beliefs<'_>> {
        self.perceived().map(|p| Beliefs { ages: &p.ages, drone_of: &p.drone_of })
    }
}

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
