//! What a simulation holds beyond the state of §1–§6 when some effect of the world as
//! drones meet it (docs/method.md §7) is on; the steps of the engine it changes are in
//! the engine's own `world` module. A simulation whose scenario is the ideal world
//! ([`Scenario::is_ideal_world`]) has none of it, and steps as before bit for bit.

use crate::control::controller::Beliefs;
use crate::filter::robust::Uncertainty;
use crate::filter::step::FilterWorld;
use crate::math::Vector;
use crate::metrics::perception::PerceptionMetrics;
use crate::scenario::Scenario;
use crate::simulation::perception::PerceivedSwarm;
use crate::world::noise::world_seed;
use crate::world::perception::Perception;
use crate::world::wind::Gusts;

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
    /// The gusts' disturbance accelerations of the step, m/s² (scratch).
    pub(crate) disturbances: Vec<Vector>,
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
