//! One neighbour search per state, shared by everything the step does with drone pairs.
//!
//! Three consumers read drone pairs at a state: the safety assessment (the drones
//! within the perception radius R, the `safety.max_neighbors` nearest when capped), the
//! safety filter of the next step (every drone within its partner range F,
//! [`crate::filter::step::partner_range`]) and the swarm metric `safety` (every pair
//! within 2 max r, every tenth observation). Each used to search its own; now the
//! simulator searches once for the largest range a consumer needs and the others read
//! those lists, keeping the pairs within their own range (the membership test of a
//! search of their own, on the same squared distances, so they see the same pairs in
//! the same order). Which lists are searched, with U the largest range the uncapped
//! consumers will need at this state (F when the next step is expected to be filtered,
//! 2 max r when the metrics sample):
//!
//! - U ≥ R: one search of complete (uncapped) lists within U; the assessment's lists
//!   are restricted from them ([`NeighborLists::restrict_into`]: within R, capped as the
//!   indicators ask). Should those lists pass the limit on their entries
//!   ([`crate::limits::MAX_NEIGHBOR_ENTRIES`]), the assessment searches its own lists
//!   instead, with the refusal it always had, and the filter its own;
//! - U < R: the assessment's search; when the cap cut none of its lists they are
//!   complete within R ≥ U and serve the others; when it did, one more search, of
//!   complete lists within U, for the filter and the metric together;
//! - nothing needed: the assessment's search alone.
//!
//! The cap still applies to the indicators (and to what reads the assessment's lists:
//! the controllers, the run metrics, the observations) and never to the filter. A
//! consumer whose range is not covered — the filter of a step that was not expected to
//! be filtered, or after [`crate::simulation::engine::Simulation::set_radii`] — searches
//! its own lists, as before: expecting wrongly costs time, never a result.

use crate::error::Result;
use crate::limits::MAX_NEIGHBOR_ENTRIES;
use crate::math::Vector;
use crate::safety::assessment::Assessment;
use crate::safety::indicators::IndicatorParams;
use crate::safety::model::SafetyModel;
use crate::safety::zones::ZoneThresholds;
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;

/// The complete lists of the current state, when the assessment's were not enough.
#[derive(Debug, Clone, Default)]
pub(crate) struct StepLists {
    wide: NeighborLists,
    /// `wide` holds the lists of the current state.
    current: bool,
}

/// What an assessment scores in.
#[derive(Clone, Copy)]
pub(crate) struct Setup<'a> {
    pub(crate) field: &'a ObstacleField,
    pub(crate) params: &'a IndicatorParams,
    pub(crate) model: &'a SafetyModel,
    pub(crate) thresholds: &'a ZoneThresholds,
}

impl StepLists {
    /// Assesses the state (`positions`, `velocities`) into `assessment`, searching the
    /// neighbour lists once for the assessment and for the complete range `wanted` (m)
    /// the other consumers will need (module docs). `checked`: the assessment is refused
    /// beyond the limit on entries, as [`Assessment::try_assess`].
    pub(crate) fn assess(
        &mut self,
        assessment: &mut Assessment,
        (positions, velocities): (&[Vector], &[Vector]),
        setup: Setup<'_>,
        wanted: Option<f64>,
        checked: bool,
    ) -> Result<()> {
        let Setup { field, params, model, thresholds } = setup;
        let (p, v) = (positions, velocities);
        self.current = false;
        let mut wanted = wanted;
        if let Some(range) = wanted.filter(|&range| range >= params.perception_radius) {
            let limit = checked.then_some(MAX_NEIGHBOR_ENTRIES);
            if self.wide.rebuild_within(p, range, None, limit).is_ok() {
                self.current = true;
                assessment.assess_from(&self.wide, p, v, field, params, model, thresholds);
                return Ok(());
            }
            // Refused: the consumers search their own lists, as they did before sharing.
            wanted = None;
        }
        if checked {
            assessment.try_assess(p, v, field, params, model, thresholds)?;
        } else {
            assessment.assess(p, v, field, params, model, thresholds);
        }
        if let Some(range) = wanted {
            if !assessment.neighbors.complete_within(range) {
                self.wide.rebuild(p, range, None);
                self.current = true;
            }
        }
        Ok(())
    }

    /// Lists of the current state that hold every pair within their radius, if there
    /// are any: the complete lists searched for the other consumers, else the
    /// assessment's when no cap cut them. A consumer checks that they reach its range
    /// ([`NeighborLists::complete_within`]).
    pub(crate) fn complete<'a>(&'a self, assessment: &'a Assessment) -> Option<&'a NeighborLists> {
        if self.current {
            Some(&self.wide)
        } else {
            let own = &assessment.neighbors;
            own.complete_within(0.0).then_some(own)
        }
    }
}
