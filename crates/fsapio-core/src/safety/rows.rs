//! The indicator rows a safety frame scores: one row per drone, the eight drone–drone
//! indicators ([`INDICATOR_NAMES`]); when the world has obstacles, the two obstacle
//! columns ([`OBSTACLE_INDICATOR_NAMES`]) after them; then, with `safety.columns =
//! "closest-approach"` (the default), `closest_approach` and, with obstacles,
//! `obstacle_closest_approach` ([`CLOSEST_APPROACH_NAMES`]). So a row has 8 or 10
//! columns ("paper") or 9 or 12 ("closest-approach"): four widths, one per layout.

use crate::math::Vector;
use crate::parallel::Parallelism;
use crate::safety::closest_approach::{
    closest_approach, obstacle_closest_approach, ColumnSet, CLOSEST_APPROACH_NAMES,
};
use crate::safety::indicators::{IndicatorBuffers, IndicatorParams, Indicators, INDICATOR_NAMES};
use crate::safety::obstacle_indicators::{obstacle_row, OBSTACLE_INDICATOR_NAMES};
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use rayon::prelude::*;

/// The names of the columns of an indicator row, in order, for the column set of
/// `params` in a world with or without obstacles (module docs).
pub fn row_names(params: &IndicatorParams, has_obstacles: bool) -> Vec<String> {
    let obstacle_columns: &[&str] = if has_obstacles { &OBSTACLE_INDICATOR_NAMES } else { &[] };
    let approach_columns: &[&str] = match (params.columns, has_obstacles) {
        (ColumnSet::Paper, _) => &[],
        (ColumnSet::ClosestApproach, false) => &CLOSEST_APPROACH_NAMES[..1],
        (ColumnSet::ClosestApproach, true) => &CLOSEST_APPROACH_NAMES,
    };
    INDICATOR_NAMES
        .iter()
        .chain(obstacle_columns)
        .chain(approach_columns)
        .map(|name| name.to_string())
        .collect()
}

/// The width M of an indicator row ([`row_names`]): 8 or 10 for the paper's columns,
/// 9 or 12 with the closest-approach columns.
pub fn row_width(params: &IndicatorParams, has_obstacles: bool) -> usize {
    let obstacles = if has_obstacles { OBSTACLE_INDICATOR_NAMES.len() } else { 0 };
    let approach = match params.columns {
        ColumnSet::Paper => 0,
        ColumnSet::ClosestApproach => 1 + usize::from(has_obstacles),
    };
    INDICATOR_NAMES.len() + obstacles + approach
}

/// The indicator rows (N × M, row-major) of drones at `positions` (m) with
/// `velocities` (m/s), their `indicators` computed from `lists`.
pub fn indicator_rows(
    indicators: &Indicators,
    (positions, velocities): (&[Vector], &[Vector]),
    lists: &NeighborLists,
    field: &ObstacleField,
    params: &IndicatorParams,
) -> Vec<f64> {
    let mut rows = Vec::new();
    let par = Parallelism::of_swarm(positions.len());
    indicator_rows_into(indicators, (positions, velocities), lists, field, params, &mut rows, par);
    rows
}

/// [`indicator_rows`] into `rows`, reusing its memory; the rows are filled as `par`
/// says (each row on its own: the same values either way).
pub fn indicator_rows_into(
    indicators: &Indicators,
    (positions, velocities): (&[Vector], &[Vector]),
    lists: &NeighborLists,
    field: &ObstacleField,
    params: &IndicatorParams,
    rows: &mut Vec<f64>,
    par: Parallelism,
) {
    let base = INDICATOR_NAMES.len();
    let m = row_width(params, !field.is_empty());
    let n = positions.len();
    rows.resize(n * m, 0.0);
    let fill = |(i, row): (usize, &mut [f64])| {
        for (k, value) in row[..base].iter_mut().enumerate() {
            *value = indicators.column(k)[i];
        }
        if m > base {
            let neighbours = lists.of(i).iter().map(|nb| (positions[nb.index], velocities[nb.index]));
            fill_row_tail(&mut row[base..], (&positions[i], &velocities[i]), neighbours, field, params);
        }
    };
    par.for_each(rows.par_chunks_exact_mut(m).enumerate(), fill);
}

/// [`indicator_rows_into`] from the buffers of the [`crate::safety::indicators::indicators_into`]
/// that computed `indicators` from `lists`: the eight columns and, without obstacles,
/// the `closest_approach` column are copied from its rows (computed there, to the same
/// bits), the others filled as there.
pub(crate) fn indicator_rows_from_buffers(
    buffers: &IndicatorBuffers,
    (positions, velocities): (&[Vector], &[Vector]),
    lists: &NeighborLists,
    field: &ObstacleField,
    params: &IndicatorParams,
    rows: &mut Vec<f64>,
    par: Parallelism,
) {
    let base = INDICATOR_NAMES.len();
    let m = row_width(params, !field.is_empty());
    let n = positions.len();
    rows.resize(n * m, 0.0);
    let copied = field.is_empty();
    let fill = |(i, row): (usize, &mut [f64])| {
        let (indicators, approach) = buffers.ordered_row(lists.slot(i));
        row[..base].copy_from_slice(indicators);
        if m > base {
            if copied {
                // Only closest_approach follows the eight without obstacles.
                row[base] = *approach;
            } else {
                let neighbours = lists.of(i).iter().map(|nb| (positions[nb.index], velocities[nb.index]));
                fill_row_tail(&mut row[base..], (&positions[i], &velocities[i]), neighbours, field, params);
            }
        }
    };
    par.for_each(rows.par_chunks_exact_mut(m).enumerate(), fill);
}

/// The columns after the eight of one drone at `p` (m) with velocity `v` (m/s), into
/// `tail` (the row's last M − 8 entries): the obstacle columns when `field` has
/// obstacles, then the closest-approach columns when `params` asks for them, over
/// `neighbours` (the drone's neighbours' positions and velocities, its list within R).
/// The simulator's rows and the look-ahead's predicted rows are both filled here.
pub fn fill_row_tail(
    tail: &mut [f64],
    (p, v): (&Vector, &Vector),
    neighbours: impl IntoIterator<Item = (Vector, Vector)>,
    field: &ObstacleField,
    params: &IndicatorParams,
) {
    let mut k = 0;
    if !field.is_empty() {
        let (energy, force) = obstacle_row(p, field, params);
        tail[0] = energy;
        tail[1] = force;
        k = 2;
    }
    if params.columns == ColumnSet::ClosestApproach {
        let (horizon, radius) = (params.approach_horizon, params.perception_radius);
        tail[k] = closest_approach(p, v, neighbours, horizon, radius);
        if !field.is_empty() {
            tail[k + 1] = obstacle_closest_approach(p, v, field, horizon, radius);
        }
    }
}
