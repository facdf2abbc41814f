//! The metrics of a run with imperfect information (docs/method.md §7): how the safety
//! assessment each drone computes from what it perceives compares with the one of the
//! true state, and how much the drones did not see. Every other metric of such a run
//! is computed from the true state ([`crate::metrics::run`]).
//!
//! | metric | definition |
//! |--------|-----------|
//! | `perceived_zone_mismatch` | share of drone-steps whose perceived zone differs from the zone of the true state |
//! | `perceived_high_risk_missed` | share of drone-steps in the high-risk zone by the true state but not by the drone's perception |
//! | `perceived_unseen` | share of (drone, neighbour) observations with no message in the history (the neighbour unseen) |
//! | `perceived_min_separation` | the least separation a drone believed it had to a neighbour (own estimate to belief), m (R if none) |

use crate::safety::zones::Zone;
use std::collections::BTreeMap;

/// The names [`PerceptionMetrics::add_to`] reports, sorted.
pub const PERCEPTION_METRIC_NAMES: [&str; 4] =
    ["perceived_high_risk_missed", "perceived_min_separation", "perceived_unseen", "perceived_zone_mismatch"];

/// One step as these metrics see it.
#[derive(Debug, Clone, Copy)]
pub struct PerceivedStep<'a> {
    /// The zones of the true state.
    pub true_zones: &'a [Zone],
    /// The zones each drone computed from its perception.
    pub perceived_zones: &'a [Zone],
    /// Observations of the step (entries of the true lists) and how many were unseen.
    pub observations: usize,
    /// See [`Self::observations`].
    pub unseen: usize,
    /// The least perceived separation of the step, m (∞ if none).
    pub min_separation: f64,
}

/// Accumulates the perception metrics of one run.
#[derive(Debug, Clone)]
pub struct PerceptionMetrics {
    drone_steps: u64,
    mismatched: u64,
    missed: u64,
    observations: u64,
    unseen: u64,
    min_separation: f64,
    perception_radius: f64,
}

impl PerceptionMetrics {
    /// A fresh accumulator; `perception_radius` R is the least separation reported when
    /// no drone ever perceived a neighbour.
    pub fn new(perception_radius: f64) -> Self {
        Self {
            drone_steps: 0,
            mismatched: 0,
            missed: 0,
            observations: 0,
            unseen: 0,
            min_separation: f64::INFINITY,
            perception_radius,
        }
    }

    /// Takes one step into account.
    pub fn observe(&mut self, step: &PerceivedStep<'_>) {
        let pairs = step.true_zones.iter().zip(step.perceived_zones);
        for (truth, seen) in pairs {
            self.mismatched += u64::from(truth != seen);
            self.missed += u64::from(*truth == Zone::HighRisk && *seen != Zone::HighRisk);
        }
        self.drone_steps += step.true_zones.len() as u64;
        self.observations += step.observations as u64;
        self.unseen += step.unseen as u64;
        self.min_separation = self.min_separation.min(step.min_separation);
    }

    /// Adds the metrics of the module docs to `metrics`.
    pub fn add_to(&self, metrics: &mut BTreeMap<String, f64>) {
        let share = |count: u64, total: u64| if total > 0 { count as f64 / total as f64 } else { 0.0 };
        metrics.insert("perceived_zone_mismatch".into(), share(self.mismatched, self.drone_steps));
        metrics.insert("perceived_high_risk_missed".into(), share(self.missed, self.drone_steps));
        metrics.insert("perceived_unseen".into(), share(self.unseen, self.observations));
        metrics.insert("perceived_min_separation".into(), self.min_separation.min(self.perception_radius));
    }
}
