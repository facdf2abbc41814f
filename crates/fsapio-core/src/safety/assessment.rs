//! The safety assessment of one state of the swarm, the pipeline of docs/method.md §1–§2 in
//! one place: neighbour lists within R → the indicators → the indicator rows (plus
//! the obstacle and closest-approach columns) → each row's score in a frozen [`SafetyModel`] → its zone.
//! The simulator, trajectory evaluation and snapshots all assess through it; an
//! [`Assessment`] keeps its buffers from one state to the next, so a simulation
//! allocates nothing here after its first step.

use crate::error::Result;
use crate::limits::{too_many_neighbors, MAX_NEIGHBOR_ENTRIES};
use crate::math::Vector;
use crate::parallel::Parallelism;
use crate::safety::indicators::{indicators_into, IndicatorBuffers, IndicatorParams, Indicators};
use crate::safety::model::SafetyModel;
use crate::safety::rows::indicator_rows_from_buffers;
use crate::safety::zones::{Zone, ZoneThresholds};
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use rayon::prelude::*;

/// Where an assessment's neighbour lists come from.
#[derive(Clone, Copy)]
enum Lists<'a> {
    /// Built, refused beyond the limit (if any) of entries.
    Build(Option<usize>),
    /// Restricted from complete lists of the same positions.
    RestrictedFrom(&'a NeighborLists),
}

/// The assessed state: neighbour lists, indicators, rows (N × M, row-major), scores in
/// [0, 1] and zones, with the buffers reused by the next [`Assessment::assess`].
#[derive(Debug, Clone, Default)]
pub struct Assessment {
    /// Neighbours within the perception radius.
    pub neighbors: NeighborLists,
    /// The eight drone–drone indicators.
    pub indicators: Indicators,
    buffers: IndicatorBuffers,
    /// The indicator rows (N × M, row-major).
    pub rows: Vec<f64>,
    /// Every drone's score in the frame.
    pub scores: Vec<f64>,
    /// The zones of the scores.
    pub zones: Vec<Zone>,
}

impl Assessment {
    /// Assesses the drones at `positions` (m) with `velocities` (m/s), inputs already
    /// validated, in the frame `model` (whose width must be the rows', see
    /// [`crate::safety::rows::row_width`]). Each row is scored on its own, serially or
    /// in parallel by [`Parallelism::of_swarm`]: the same result either way.
    pub fn assess(
        &mut self,
        positions: &[Vector],
        velocities: &[Vector],
        field: &ObstacleField,
        params: &IndicatorParams,
        model: &SafetyModel,
        thresholds: &ZoneThresholds,
    ) {
        // Without a limit the assessment never refuses.
        let _ =
            self.assess_within(positions, velocities, field, params, model, thresholds, Lists::Build(None));
    }

    /// [`Self::assess`], refused with [`crate::error::FsapioError::TooManyNeighbors`] (before the
    /// neighbour lists are built) when they would pass [`MAX_NEIGHBOR_ENTRIES`]: the
    /// form every entry point that a user's swarm reaches calls. Under the limit the
    /// result is exactly [`Self::assess`]'s.
    pub fn try_assess(
        &mut self,
        positions: &[Vector],
        velocities: &[Vector],
        field: &ObstacleField,
        params: &IndicatorParams,
        model: &SafetyModel,
        thresholds: &ZoneThresholds,
    ) -> Result<()> {
        self.assess_within(
            positions,
            velocities,
            field,
            params,
            model,
            thresholds,
            Lists::Build(Some(MAX_NEIGHBOR_ENTRIES)),
        )
    }

    /// [`Self::assess`] with the neighbour lists restricted from `complete`: lists of
    /// the same positions that hold every pair within at least the perception radius
    /// ([`NeighborLists::complete_within`]), built for a consumer that needs more than
    /// the assessment (the simulator's safety filter). The lists, and so the whole
    /// assessment, are those [`Self::assess`] builds ([`NeighborLists::restrict_into`]).
    #[allow(clippy::too_many_arguments)]
    pub fn assess_from(
        &mut self,
        complete: &NeighborLists,
        positions: &[Vector],
        velocities: &[Vector],
        field: &ObstacleField,
        params: &IndicatorParams,
        model: &SafetyModel,
        thresholds: &ZoneThresholds,
    ) {
        let lists = Lists::RestrictedFrom(complete);
        // Restricted lists are never refused.
        let _ = self.assess_within(positions, velocities, field, params, model, thresholds, lists);
    }

    #[allow(clippy::too_many_arguments)]
    fn assess_within(
        &mut self,
        positions: &[Vector],
        velocities: &[Vector],
        field: &ObstacleField,
        params: &IndicatorParams,
        model: &SafetyModel,
        thresholds: &ZoneThresholds,
        lists: Lists<'_>,
    ) -> Result<()> {
        let (radius, cap) = (params.perception_radius, params.max_neighbors);
        match lists {
            Lists::Build(limit) => {
                self.neighbors.rebuild_within(positions, radius, cap, limit).map_err(|entries| {
                    too_many_neighbors(
                        "safety.perception_radius",
                        positions.len(),
                        radius,
                        entries,
                        "set safety.max_neighbors to keep only the k nearest (at most N·k entries), \
                         or a smaller safety.perception_radius",
                    )
                })?
            }
            Lists::RestrictedFrom(complete) => complete.restrict_into(radius, cap, &mut self.neighbors),
        }
        let par = Parallelism::of_swarm(positions.len());
        indicators_into(
            positions,
            velocities,
            &self.neighbors,
            params,
            &mut self.buffers,
            &mut self.indicators,
            par,
        );
        let state = (positions, velocities);
        indicator_rows_from_buffers(
            &self.buffers,
            state,
            &self.neighbors,
            field,
            params,
            &mut self.rows,
            par,
        );
        let m = model.n_features;
        let n = positions.len();
        self.scores.resize(n, 0.0);
        self.zones.resize(n, Zone::Safe);
        let score = |scratch: &mut Vec<f64>, (row, (s, z)): (&[f64], (&mut f64, &mut Zone))| {
            *s = model.score_row_with(row, scratch);
            *z = thresholds.classify(*s);
        };
        par.for_each_init(
            self.rows.par_chunks_exact(m).zip(self.scores.par_iter_mut().zip(self.zones.par_iter_mut())),
            || vec![0.0; m],
            score,
        );
        Ok(())
    }
}
