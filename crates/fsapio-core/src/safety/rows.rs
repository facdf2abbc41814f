//! The indicator rows a safety frame scores: one row per drone, the eight drone–drone
//! indicators ([`INDICATOR_NAMES`]) and, when the world has obstacles, the two obstacle
//! columns ([`OBSTACLE_INDICATOR_NAMES`]) after them.

use crate::math::Vector;
use crate::parallel::Parallelism;
use crate::safety::indicators::{IndicatorParams, Indicators, INDICATOR_NAMES};
use crate::safety::obstacle_indicators::{obstacle_row, OBSTACLE_INDICATOR_NAMES};
use crate::world::obstacles::ObstacleField;
use rayon::prelude::*;

/// The width M of an indicator row: 8, plus the 2 obstacle columns when the world has
/// obstacles.
pub fn row_width(has_obstacles: bool) -> usize {
    INDICATOR_NAMES.len() + if has_obstacles { OBSTACLE_INDICATOR_NAMES.len() } else { 0 }
}

/// The names of the [`row_width`] columns of an indicator row, in order.
pub fn row_names(has_obstacles: bool) -> Vec<String> {
    let obstacle_columns: &[&str] = if has_obstacles { &OBSTACLE_INDICATOR_NAMES } else { &[] };
    INDICATOR_NAMES.iter().chain(obstacle_columns).map(|name| name.to_string()).collect()
}

/// The indicator rows (N × M): the eight drone–drone indicators, then the two
/// obstacle columns when the world has obstacles.
pub fn indicator_rows(
    indicators: &Indicators,
    positions: &[Vector],
    field: &ObstacleField,
    params: &IndicatorParams,
) -> Vec<f64> {
    let mut rows = Vec::new();
    let par = Parallelism::of_swarm(positions.len());
    indicator_rows_into(indicators, positions, field, params, &mut rows, par);
    rows
}

/// [`indicator_rows`] into `rows`, reusing its memory; the rows are filled as `par`
/// says (each row on its own: the same values either way).
pub fn indicator_rows_into(
    indicators: &Indicators,
    positions: &[Vector],
    field: &ObstacleField,
    params: &IndicatorParams,
    rows: &mut Vec<f64>,
    par: Parallelism,
) {
    let base = INDICATOR_NAMES.len();
    let m = row_width(!field.is_empty());
    let n = positions.len();
    rows.resize(n * m, 0.0);
    let fill = |(i, row): (usize, &mut [f64])| {
        for (k, value) in row[..base].iter_mut().enumerate() {
            *value = indicators.column(k)[i];
        }
        if m > base {
            let (energy, force) = obstacle_row(&positions[i], field, params);
            row[base] = energy;
            row[base + 1] = force;
        }
    };
    par.for_each(rows.par_chunks_exact_mut(m).enumerate(), fill);
}
