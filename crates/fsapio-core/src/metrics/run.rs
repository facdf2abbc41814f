//! Per-run metrics (docs/method.md §6), accumulated step by step.
//!
//! | metric | definition |
//! |--------|-----------|
//! | `collisions` | entries (rising edges) of a pair into collision: drone–drone separation < r_i + r_j, or drone–obstacle clearance < r_i (r_i the body radius of drone i, given to the accumulator: the scenario's `Scenario::radii`) |
//! | `conflicts` | entries of a pair into conflict: separation < `conflict_distance`, or clearance < `obstacle_conflict_distance` (scalar separations, whatever the drones' sizes) |
//! | `drone_conflicts`, `obstacle_conflicts` | the two parts of `conflicts` |
//! | `min_separation` | smallest drone–drone distance over the run, m (pairs beyond R are not seen: R if none ever came within R) |
//! | `min_obstacle_clearance` | smallest drone–obstacle clearance, m (R if none came within R, or no obstacles) |
//! | `arrival_time` | first time every drone is within `arrival_tolerance` of its final target, s (the run's duration if never; see `arrived_fraction`) |
//! | `arrived_fraction` | fraction of drones within `arrival_tolerance` of their final targets at the end |
//! | `path_length` | mean over drones of the flown distance, m |
//! | `formation_error` | mean over steps and drones of the distance to the slot, m |
//! | `approach_rate` … `clustering`, `safety_score` | time averages (over steps and drones) of the Table 3 columns |
//! | `zone_safe`, `zone_alert`, `zone_high_risk` | fraction of drone-steps in each zone |
//! | `order`, `safety`, `union`, `algebraic_connectivity` | SwarmLab's swarm metrics ([`crate::metrics::swarm`]; `safety` counts the pairs closer than r_i + r_j), time averages over sampled steps |
//! | `stalled` | drones stalled at the end of the run: slower than 0.5 m/s while more than 4 × `arrival_tolerance` from their target for the last 5 s or more (stuck in an APF local minimum — reported, not hidden; a drone that stalls and escapes is not counted) |
//! | `horizontal_collisions` | entries of a pair into horizontal overlap: horizontal distance < r_i + r_j, whatever the altitudes (docs/method.md §7) |
//! | `min_horizontal_separation` | smallest horizontal distance of a pair, m (pairs within R; R if none) |
//! | `min_vertical_separation` | smallest vertical distance of a pair in horizontal overlap, m (R if none overlapped) |
//! | `altitude_excursion` | largest \|z − z_start\| of a drone over the run, m |
//!
//! Every metric is computed from the true state, whatever the drones perceive (their
//! perception has its own metrics, [`crate::metrics::perception`]).
//!
//! The first step observed is the initial state. The swarm metrics are sampled every
//! `swarm_metrics_every` steps; `algebraic_connectivity` (dense O(N³)) only for
//! N ≤ 500, and is absent from the result for larger swarms.
//!
//! Drone pairs are read from the neighbour lists within R: a pair whose r_i + r_j
//! exceeds R (or one dropped by a `safety.max_neighbors` cap) is not seen. With every
//! radius equal to `metrics.body_radius` the collision test `d < r + r` is the former
//! `d < 2 r_body` bit for bit (doubling is exact).

use crate::math::Vector;
use crate::metrics::contacts::{Contact, ContactRule, PairSet, StepContacts, StepGeometry};
use crate::metrics::swarm as swarm_metrics;
use crate::parallel::Parallelism;
use crate::safety::indicators::Indicators;
use crate::safety::zones::Zone;
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use crate::world::separation::Separation;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// Every metric [`MetricsAccumulator::finish`] can report (the table of the module
/// docs), sorted by name as its map is: the names a sweep or a user may ask for, known
/// without running anything. `algebraic_connectivity` is absent for swarms above 500
/// drones; a run with the safety filter adds the filter's own shares (`filter_active`,
/// `filter_infeasible`, `filter_inside`), which are not run metrics.
pub const METRIC_NAMES: [&str; 29] = [
    "algebraic_connectivity",
    "altitude_excursion",
    "approach_rate",
    "arrival_time",
    "arrived_fraction",
    "clustering",
    "collisions",
    "conflicts",
    "drone_conflicts",
    "formation_error",
    "horizontal_collisions",
    "max_repulsive_force",
    "min_horizontal_separation",
    "min_obstacle_clearance",
    "min_separation",
    "min_vertical_separation",
    "obstacle_conflicts",
    "order",
    "path_length",
    "potential_energy",
    "safety",
    "safety_score",
    "stalled",
    "strength",
    "union",
    "weighted_degree",
    "zone_alert",
    "zone_high_risk",
    "zone_safe",
];

/// Sample the swarm metrics every this many steps.
const SWARM_METRICS_EVERY: usize = 10;
/// Largest N for which the algebraic connectivity is computed.
const CONNECTIVITY_MAX_N: usize = 500;
/// Stall detection: speed below this (m/s) ...
const STALL_SPEED: f64 = 0.5;
/// ... for this long (s).
const STALL_TIME: f64 = 5.0;

/// One step as the metrics see it.
#[derive(Debug, Clone, Copy)]
pub struct StepObservation<'a> {
    /// Time, s.
    pub time: f64,
    /// Positions, m.
    pub positions: &'a [Vector],
    /// Velocities, m/s.
    pub velocities: &'a [Vector],
    /// Current targets, m.
    pub targets: &'a [Vector],
    /// Neighbours within R.
    pub neighbors: &'a NeighborLists,
    /// Obstacles.
    pub obstacles: &'a ObstacleField,
    /// Indicators of the step.
    pub indicators: &'a Indicators,
    /// Scores of the step.
    pub scores: &'a [f64],
    /// Zones of the step.
    pub zones: &'a [Zone],
    /// Lists of the step that hold every pair within their radius
    /// ([`NeighborLists::complete_within`]), if the caller has them: the swarm metric
    /// `safety` reads its pairs there when they reach the largest contact distance
    /// 2 max r instead of searching them itself (the same pairs).
    pub complete_lists: Option<&'a NeighborLists>,
}

/// Accumulates the metrics of one run.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    thresholds: Separation,
    /// Body radius of each drone, m.
    radii: Vec<f64>,
    /// The largest of `radii` (the reach of the collision-pair search of `safety`).
    max_radius: f64,
    perception_radius: f64,
    final_targets: Vec<Vector>,
    steps: usize,
    previous_positions: Vec<Vector>,
    path_length: Vec<f64>,
    collision_pairs: PairSet,
    conflict_pairs: PairSet,
    overlapping_pairs: PairSet,
    collisions: usize,
    horizontal_collisions: usize,
    min_horizontal: f64,
    min_vertical: f64,
    /// Each drone's altitude at the first observed step, and the largest excursion since.
    start_altitudes: Vec<f64>,
    altitude_excursion: f64,
    drone_conflicts: usize,
    obstacle_conflicts: usize,
    min_separation: f64,
    min_clearance: f64,
    arrival_time: Option<f64>,
    last_time: f64,
    sums: BTreeMap<&'static str, f64>,
    swarm_samples: usize,
    stall_started: Vec<Option<f64>>,
    /// Working memory, reused every step: the distances to the targets (summed in
    /// index order), the step's contacts and their entries.
    distances: Vec<f64>,
    contacts: StepContacts,
    entries: Vec<Contact>,
    /// The same for the sampled swarm metrics: the collision-distance lists and the
    /// union-find arrays.
    safety_lists: NeighborLists,
    union_parent: Vec<usize>,
    union_size: Vec<usize>,
}

impl MetricsAccumulator {
    /// A fresh accumulator for `final_targets.len()` drones of body radii `radii` (m, one
    /// per drone; a scenario's `Scenario::radii`).
    pub fn new(
        thresholds: Separation,
        perception_radius: f64,
        final_targets: Vec<Vector>,
        radii: Vec<f64>,
    ) -> Self {
        let n = final_targets.len();
        assert_eq!(radii.len(), n, "one radius per drone");
        Self {
            thresholds,
            max_radius: radii.iter().copied().fold(0.0, f64::max),
            radii,
            perception_radius,
            final_targets,
            steps: 0,
            previous_positions: Vec::new(),
            path_length: vec![0.0; n],
            collision_pairs: PairSet::default(),
            conflict_pairs: PairSet::default(),
            overlapping_pairs: PairSet::default(),
            collisions: 0,
            horizontal_collisions: 0,
            min_horizontal: perception_radius,
            min_vertical: perception_radius,
            start_altitudes: Vec::new(),
            altitude_excursion: 0.0,
            drone_conflicts: 0,
            obstacle_conflicts: 0,
            min_separation: perception_radius,
            min_clearance: perception_radius,
            arrival_time: None,
            last_time: 0.0,
            sums: BTreeMap::new(),
            swarm_samples: 0,
            stall_started: vec![None; n],
            distances: Vec::new(),
            contacts: StepContacts::default(),
            entries: Vec::new(),
            safety_lists: NeighborLists::default(),
            union_parent: Vec::new(),
            union_size: Vec::new(),
        }
    }

    /// Replaces the body radii (m, one per drone) from the next observed step on (a
    /// simulation's `Simulation::set_radii`).
    pub fn set_radii(&mut self, radii: &[f64]) {
        assert_eq!(radii.len(), self.radii.len(), "one radius per drone");
        self.radii.clear();
        self.radii.extend_from_slice(radii);
        self.max_radius = radii.iter().copied().fold(0.0, f64::max);
    }

    fn add(&mut self, key: &'static str, value: f64) {
        *self.sums.entry(key).or_insert(0.0) += value;
    }

    /// Takes one step into account.
    ///
    /// Big swarms ([`Parallelism::of_swarm`]) scan the pairs and the per-drone terms in
    /// parallel; every result is the same as the serial pass: the pair sets are
    /// sorted and deduplicated, minima do not depend on the order, and every sum runs
    /// serially in index order over the same terms.
    pub fn observe(&mut self, step: &StepObservation<'_>) {
        let n = step.positions.len();
        let t = self.thresholds;
        let rule = ContactRule {
            radii: &self.radii,
            conflict_distance: t.conflict_distance,
            obstacle_conflict_distance: t.obstacle_conflict_distance,
        };
        let geometry = StepGeometry {
            positions: step.positions,
            neighbors: step.neighbors,
            obstacles: step.obstacles,
            obstacle_range: self.perception_radius.max(rule.obstacle_reach()),
        };
        let contacts = &mut self.contacts;
        contacts.scan(&geometry, &rule);
        self.min_separation = self.min_separation.min(contacts.min_separation);
        self.min_clearance = self.min_clearance.min(contacts.min_clearance);
        self.collision_pairs.advance(&mut contacts.collisions, &mut self.entries);
        self.collisions += self.entries.len();
        self.conflict_pairs.advance(&mut contacts.conflicts, &mut self.entries);
        let drone_pairs = self.entries.iter().filter(|c| c.pair.1 < n).count();
        self.drone_conflicts += drone_pairs;
        self.obstacle_conflicts += self.entries.len() - drone_pairs;
        let geometry = &mut contacts.geometry;
        self.min_horizontal = self.min_horizontal.min(geometry.min_horizontal);
        self.min_vertical = self.min_vertical.min(geometry.min_vertical);
        self.overlapping_pairs.advance(&mut geometry.overlapping, &mut self.entries);
        self.horizontal_collisions += self.entries.len();
        if self.start_altitudes.is_empty() {
            self.start_altitudes.extend(step.positions.iter().map(|p| p.z));
        }
        let excursion = step
            .positions
            .iter()
            .zip(&self.start_altitudes)
            .map(|(p, z)| (p.z - z).abs())
            .fold(0.0, f64::max);
        self.altitude_excursion = self.altitude_excursion.max(excursion);

        let par = Parallelism::of_swarm(n);
        if !self.previous_positions.is_empty() {
            let add = |(length, (p, q)): (&mut f64, (&Vector, &Vector))| *length += (p - q).norm();
            let moves = step.positions.par_iter().zip(&self.previous_positions);
            par.for_each(self.path_length.par_iter_mut().zip(moves), add);
        }
        self.previous_positions.clear();
        self.previous_positions.extend_from_slice(step.positions);

        self.last_time = step.time;
        let stall = |(i, started): (usize, &mut Option<f64>)| {
            let far = (step.positions[i] - step.targets[i]).norm() > 4.0 * t.arrival_tolerance;
            if step.velocities[i].norm() < STALL_SPEED && far {
                started.get_or_insert(step.time);
            } else {
                *started = None;
            }
        };
        par.for_each(self.stall_started.par_iter_mut().enumerate(), stall);
        if self.arrival_time.is_none() && self.all_arrived(step.positions) {
            self.arrival_time = Some(step.time);
        }

        let per_drone = 1.0 / n.max(1) as f64;
        let distances = &mut self.distances;
        par.map_collect(step.positions.par_iter().zip(step.targets), |(p, g)| (p - g).norm(), distances);
        let formation_error = distances.iter().sum::<f64>() * per_drone;
        self.add("formation_error", formation_error);
        let ind = step.indicators;
        for (name, column) in [
            ("approach_rate", &ind.approach_rate),
            ("potential_energy", &ind.potential_energy),
            ("max_repulsive_force", &ind.max_repulsive_force),
            ("weighted_degree", &ind.weighted_degree),
            ("strength", &ind.strength),
            ("clustering", &ind.clustering),
        ] {
            self.add(name, column.iter().sum::<f64>() * per_drone);
        }
        self.add("safety_score", step.scores.iter().sum::<f64>() * per_drone);
        for (name, zone) in
            [("zone_safe", Zone::Safe), ("zone_alert", Zone::Alert), ("zone_high_risk", Zone::HighRisk)]
        {
            self.add(name, step.zones.iter().filter(|z| **z == zone).count() as f64 * per_drone);
        }
        if self.steps % SWARM_METRICS_EVERY == 0 {
            self.swarm_samples += 1;
            self.add("order", swarm_metrics::order(step.velocities));
            let safety = match step.complete_lists {
                Some(lists) if lists.complete_within(2.0 * self.max_radius) && self.max_radius > 0.0 => {
                    swarm_metrics::safety_of_bodies_among(lists, &self.radii)
                }
                _ => swarm_metrics::safety_of_bodies_in(
                    step.positions,
                    &self.radii,
                    self.max_radius,
                    &mut self.safety_lists,
                ),
            };
            self.add("safety", safety);
            let union = swarm_metrics::union_in(step.neighbors, &mut self.union_parent, &mut self.union_size);
            self.add("union", union);
            if n <= CONNECTIVITY_MAX_N {
                self.add("algebraic_connectivity", swarm_metrics::algebraic_connectivity(step.neighbors));
            }
        }
        self.steps += 1;
    }

    /// The pair distance (m) the next [`Self::observe`] needs complete lists for, if it
    /// samples the swarm metrics: 2 max r, the reach of `safety` (see
    /// [`StepObservation::complete_lists`]).
    pub fn pair_reach_next(&self) -> Option<f64> {
        (self.steps % SWARM_METRICS_EVERY == 0).then_some(2.0 * self.max_radius)
    }

    fn all_arrived(&self, positions: &[Vector]) -> bool {
        positions
            .iter()
            .zip(&self.final_targets)
            .all(|(p, g)| (p - g).norm() <= self.thresholds.arrival_tolerance)
    }

    /// The metrics, by name (see the module docs). Every value is finite.
    pub fn finish(&self) -> BTreeMap<String, f64> {
        let n = self.final_targets.len();
        let mut out = BTreeMap::new();
        let steps = self.steps.max(1) as f64;
        let swarm = self.swarm_samples.max(1) as f64;
        for (name, sum) in &self.sums {
            let per = if ["order", "safety", "union", "algebraic_connectivity"].contains(name) {
                swarm
            } else {
                steps
            };
            out.insert(name.to_string(), sum / per);
        }
        let arrived = if self.previous_positions.is_empty() {
            0
        } else {
            self.previous_positions
                .iter()
                .zip(&self.final_targets)
                .filter(|(p, g)| (*p - *g).norm() <= self.thresholds.arrival_tolerance)
                .count()
        };
        let count = |x: usize| x as f64;
        out.insert("collisions".into(), count(self.collisions));
        out.insert("conflicts".into(), count(self.drone_conflicts + self.obstacle_conflicts));
        out.insert("drone_conflicts".into(), count(self.drone_conflicts));
        out.insert("obstacle_conflicts".into(), count(self.obstacle_conflicts));
        out.insert("min_separation".into(), self.min_separation);
        out.insert("min_obstacle_clearance".into(), self.min_clearance);
        out.insert("arrival_time".into(), self.arrival_time.unwrap_or(self.last_time));
        out.insert("arrived_fraction".into(), count(arrived) / count(n.max(1)));
        out.insert("path_length".into(), self.path_length.iter().sum::<f64>() / count(n.max(1)));
        let stalled = self
            .stall_started
            .iter()
            .flatten()
            .filter(|since| self.last_time - **since >= STALL_TIME)
            .count();
        out.insert("stalled".into(), count(stalled));
        out.insert("horizontal_collisions".into(), count(self.horizontal_collisions));
        out.insert("min_horizontal_separation".into(), self.min_horizontal);
        out.insert("min_vertical_separation".into(), self.min_vertical);
        out.insert("altitude_excursion".into(), self.altitude_excursion);
        out
    }
}
