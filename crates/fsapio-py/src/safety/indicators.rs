//! Binding of `fsapio_core::safety::indicators`.

use crate::arrays::vectors;
use crate::runtime::run_released;
use fsapio_core::{
    compute_indicators, obstacle_indicators, IndicatorParams, Obstacle, ObstacleField, INDICATOR_NAMES,
    OBSTACLE_INDICATOR_NAMES,
};
use numpy::{PyArray1, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The indicators of one snapshot as `(columns: dict[str, ndarray], max_potential_energy,
/// mean_clustering)`. The Python wrapper `fsapio.indicators` converts the inputs and
/// builds the `Indicators` object.
#[pyfunction]
#[pyo3(signature = (positions, velocities, *, perception_radius, tau, k_r, d0, max_neighbors, obstacles))]
#[allow(clippy::too_many_arguments)]
fn indicators<'py>(
    py: Python<'py>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    velocities: PyReadonlyArrayDyn<'py, f64>,
    perception_radius: f64,
    tau: f64,
    k_r: f64,
    d0: f64,
    max_neighbors: Option<usize>,
    obstacles: Vec<(f64, f64, f64, f64)>,
) -> PyResult<(Bound<'py, PyDict>, f64, f64)> {
    let p = vectors("positions", &positions)?;
    let v = vectors("velocities", &velocities)?;
    let params =
        IndicatorParams { perception_radius, tau, k_r, d0, max_neighbors, ..IndicatorParams::default() };
    let n = p.len();
    let (result, extra) = run_released(
        py,
        || format!("indicators(N = {n}, {params:?})"),
        || {
            let result = compute_indicators(&p, &v, &params)?;
            if obstacles.is_empty() {
                return Ok((result, None));
            }
            let field = ObstacleField::new(
                obstacles
                    .iter()
                    .map(|&(x, y, r, h)| Obstacle::cylinder(x, y, r, h))
                    .collect::<Result<Vec<_>, _>>()?,
            );
            Ok((result, Some(obstacle_indicators(&p, &field, &params))))
        },
    )?;
    let columns = PyDict::new(py);
    for (k, name) in INDICATOR_NAMES.iter().enumerate() {
        columns.set_item(name, PyArray1::from_slice(py, result.column(k)))?;
    }
    if let Some((energy, force)) = extra {
        columns.set_item(OBSTACLE_INDICATOR_NAMES[0], PyArray1::from_vec(py, energy))?;
        columns.set_item(OBSTACLE_INDICATOR_NAMES[1], PyArray1::from_vec(py, force))?;
    }
    Ok((columns, result.max_potential_energy, result.mean_clustering))
}

/// The names of an indicator row's columns for `columns` (a `safety.columns` name) in a
/// world with or without obstacles (the core's `safety::rows::row_names`).
#[pyfunction]
fn indicator_row_names(columns: &str, obstacles: bool) -> PyResult<Vec<String>> {
    let columns = columns.parse().map_err(crate::errors::to_py)?;
    let params = IndicatorParams { columns, ..IndicatorParams::default() };
    Ok(fsapio_core::safety::rows::row_names(&params, obstacles))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("INDICATOR_NAMES", INDICATOR_NAMES.to_vec())?;
    m.add("OBSTACLE_INDICATOR_NAMES", OBSTACLE_INDICATOR_NAMES.to_vec())?;
    m.add("CLOSEST_APPROACH_NAMES", fsapio_core::safety::closest_approach::CLOSEST_APPROACH_NAMES.to_vec())?;
    m.add_function(wrap_pyfunction!(indicator_row_names, m)?)?;
    m.add_function(wrap_pyfunction!(indicators, m)?)
}
