//! The danger label: what the zones must flag (docs/method.md §2a).
//!
//! Drone i is *in conflict* at step s when some other drone is closer than
//! `metrics.conflict_distance` (strictly) or some obstacle's clearance is below
//! `metrics.obstacle_conflict_distance`. All drone pairs within the conflict distance
//! are seen (no perception radius and no neighbour cap: the label is ground truth, not
//! what a drone perceives). The drone-step (i, t) is **danger** when i is in conflict at
//! some step s with `t_t < t_s ≤ t_t + T_c` (T_c = [`DANGER_HORIZON`] = 3 s): the drone
//! will be in a conflict within the next T_c — it enters one, or is in one that lasts.
//! A drone-step in the last T_c of a recording looks only as far as the recording goes.
//!
//! Why "in conflict within T_c" and not only the rising edge: a drone that stays in a
//! conflict is exactly where the optimiser must act; counting only entries would call a
//! drone 5 m from another "safe" for as long as it stays there. Both variants are
//! computed by [`DangerTracker`]; [`DangerEvent`] names them.

use crate::error::{FsapioError, Result};
use crate::math::Vector;
use crate::metrics::contacts::{Contact, ContactRule, PairSet, StepContacts, StepGeometry};
use crate::scenario::Scenario;
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use crate::world::separation::Separation;

/// T_c, s: a drone-step is danger when the drone is in conflict within this time.
pub const DANGER_HORIZON: f64 = 3.0;

/// Which event makes a drone-step danger (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DangerEvent {
    /// The drone is in a conflict at some step within (t, t + T_c] (the default).
    #[default]
    InConflict,
    /// A pair with the drone enters a conflict (a rising edge, as the `conflicts`
    /// metric counts) within (t, t + T_c].
    Entry,
}

/// The pairs in conflict at one step (pair (i, j) of drones with i < j, or (i, N + k)
/// for obstacle k), sorted: the contact rule of the run metrics
/// ([`crate::metrics::contacts`]) over every drone pair within the conflict distance.
pub fn conflict_pairs(
    positions: &[Vector],
    field: &ObstacleField,
    thresholds: &Separation,
) -> Vec<(usize, usize)> {
    let mut scan = ConflictScan::default();
    let mut set = PairSet::default();
    let mut entries = Vec::new();
    scan.conflicts(positions, field, thresholds, None, &mut set, &mut entries);
    set.pairs().iter().map(|c| c.pair).collect()
}

/// The working memory of one step's conflict search.
#[derive(Debug, Clone, Default)]
struct ConflictScan {
    lists: NeighborLists,
    contacts: StepContacts,
    radii: Vec<f64>,
}

impl ConflictScan {
    /// Moves `set` to this step's conflict pairs and `entries` to those that entered
    /// ([`PairSet::advance`]). Every drone pair within the conflict distance is seen
    /// (no perception radius, no cap: read from `shared` when those lists of the same
    /// positions are complete within the conflict distance, else searched here), and
    /// obstacles within the obstacle conflict clearance.
    fn conflicts(
        &mut self,
        positions: &[Vector],
        field: &ObstacleField,
        thresholds: &Separation,
        shared: Option<&NeighborLists>,
        set: &mut PairSet,
        entries: &mut Vec<Contact>,
    ) {
        let lists = match shared {
            Some(lists) if lists.complete_within(thresholds.conflict_distance) => lists,
            _ => {
                self.lists.rebuild(positions, thresholds.conflict_distance, None);
                &self.lists
            }
        };
        self.radii.clear();
        self.radii.resize(positions.len(), thresholds.body_radius);
        let rule = ContactRule {
            radii: &self.radii,
            conflict_distance: thresholds.conflict_distance,
            obstacle_conflict_distance: thresholds.obstacle_conflict_distance,
        };
        let geometry = StepGeometry {
            positions,
            neighbors: lists,
            obstacles: field,
            obstacle_range: thresholds.obstacle_conflict_distance,
        };
        self.contacts.scan(&geometry, &rule);
        set.advance(&mut self.contacts.conflicts, entries);
    }
}

/// Labels drone-steps step by step as a trajectory is observed, without keeping the
/// trajectory: call [`Self::observe`] once per step (time increasing), then
/// [`Self::labels`].
#[derive(Debug, Clone)]
pub struct DangerTracker {
    n: usize,
    thresholds: Separation,
    scan: ConflictScan,
    in_conflict: PairSet,
    entries: Vec<Contact>,
    times: Vec<f64>,
    /// Per step, per drone: in conflict (bit 0), entered a conflict (bit 1).
    events: Vec<u8>,
}

impl DangerTracker {
    /// A tracker for `n` drones with the scenario's conflict thresholds.
    pub fn new(n: usize, thresholds: Separation) -> Self {
        Self {
            n,
            thresholds,
            scan: ConflictScan::default(),
            in_conflict: PairSet::default(),
            entries: Vec::new(),
            times: Vec::new(),
            events: Vec::new(),
        }
    }

    /// Records the conflicts of the step at `time` (s). `lists`: neighbour lists of
    /// these positions that the pairs may be read from when they are complete within the
    /// conflict distance (a simulation's [`complete_neighbor_lists`]), else none.
    ///
    /// [`complete_neighbor_lists`]: crate::simulation::engine::Simulation::complete_neighbor_lists
    pub fn observe(
        &mut self,
        time: f64,
        positions: &[Vector],
        field: &ObstacleField,
        lists: Option<&NeighborLists>,
    ) {
        debug_assert_eq!(positions.len(), self.n);
        let (set, entries) = (&mut self.in_conflict, &mut self.entries);
        self.scan.conflicts(positions, field, &self.thresholds, lists, set, entries);
        let start = self.events.len();
        self.events.resize(start + self.n, 0);
        let row = &mut self.events[start..];
        let mut mark = |(i, x): (usize, usize), flags: u8| {
            row[i] |= flags;
            if x < self.n {
                row[x] |= flags;
            }
        };
        self.in_conflict.pairs().iter().for_each(|c| mark(c.pair, 1));
        self.entries.iter().for_each(|c| mark(c.pair, 2));
        self.times.push(time);
    }

    /// Number of steps observed.
    pub fn steps(&self) -> usize {
        self.times.len()
    }

    /// The labels, T × N row-major (step-major): true when the drone-step is danger.
    pub fn labels(&self, event: DangerEvent, horizon: f64) -> Vec<bool> {
        let bit = match event {
            DangerEvent::InConflict => 1,
            DangerEvent::Entry => 2,
        };
        let n = self.n;
        let mut next_event = vec![f64::INFINITY; n];
        let mut labels = vec![false; self.events.len()];
        for t in (0..self.times.len()).rev() {
            let now = self.times[t];
            for i in 0..n {
                labels[t * n + i] = next_event[i] - now <= horizon;
                if self.events[t * n + i] & bit != 0 {
                    next_event[i] = now;
                }
            }
        }
        labels
    }
}

/// Danger labels of a recorded trajectory: `times` (T, strictly increasing, s) and
/// `positions` (T snapshots of N drones); T × N, step-major. See the module docs.
pub fn danger_labels(
    scenario: &Scenario,
    times: &[f64],
    positions: &[Vec<Vector>],
    event: DangerEvent,
    horizon: f64,
) -> Result<Vec<bool>> {
    scenario.validate()?;
    crate::error::require_positive("horizon", horizon)?;
    let n = scenario.positions.len();
    if positions.len() != times.len() {
        return Err(FsapioError::Invalid {
            name: "positions",
            problem: format!("{} snapshots for {} times", positions.len(), times.len()),
        });
    }
    crate::error::require_snapshot_times("times", times)?;
    let field = ObstacleField::new(scenario.obstacle_list()?);
    let mut tracker = DangerTracker::new(n, scenario.metrics);
    for (t, (&time, p)) in times.iter().zip(positions).enumerate() {
        if p.len() != n {
            return Err(FsapioError::Invalid {
                name: "positions",
                problem: format!("step {t} has {} drones; the scenario has {n}", p.len()),
            });
        }
        crate::safety::indicators::require_bounded_vectors("positions", p)?;
        tracker.observe(time, p, &field, None);
    }
    Ok(tracker.labels(event, horizon))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_look_ahead_the_horizon_only() {
        let t = Separation::default();
        let field = ObstacleField::new(Vec::new());
        let mut tracker = DangerTracker::new(3, t);
        // Drones 0 and 1 approach; they are in conflict (< 15 m) from t = 4 s to 5 s.
        for step in 0..8 {
            let time = step as f64;
            let gap = if (4..=5).contains(&step) { 10.0 } else { 100.0 };
            let p = [Vector::zeros(), Vector::new(gap, 0.0, 0.0), Vector::new(0.0, 500.0, 0.0)];
            tracker.observe(time, &p, &field, None);
        }
        let labels = tracker.labels(DangerEvent::InConflict, 3.0);
        let drone = |i: usize| (0..8).map(|s| labels[s * 3 + i]).collect::<Vec<_>>();
        assert_eq!(drone(0), [false, true, true, true, true, false, false, false]);
        assert_eq!(drone(1), drone(0));
        assert_eq!(drone(2), [false; 8]);
        let entries = tracker.labels(DangerEvent::Entry, 3.0);
        let entry0: Vec<bool> = (0..8).map(|s| entries[s * 3]).collect();
        assert_eq!(entry0, [false, true, true, true, false, false, false, false]);
    }
}
