//! Binding of `fsapio_core::indicators`.

use crate::arrays::vectors;
use crate::errors::run_released;
use fsapio_core::{compute_indicators, IndicatorParams, INDICATOR_NAMES};
use numpy::{PyArray1, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The indicators of one snapshot as `(columns: dict[str, ndarray], max_potential_energy,
/// mean_clustering)`. The Python wrapper `fsapio.indicators` converts the inputs and
/// builds the `Indicators` object.
#[pyfunction]
#[pyo3(signature = (positions, velocities, *, perception_radius, tau, k_r, d0, max_neighbors))]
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
) -> PyResult<(Bound<'py, PyDict>, f64, f64)> {
    let p = vectors("positions", &positions)?;
    let v = vectors("velocities", &velocities)?;
    let params = IndicatorParams { perception_radius, tau, k_r, d0, max_neighbors };
    let n = p.len();
    let result = run_released(
        py,
        || format!("indicators(N = {n}, {params:?})"),
        || compute_indicators(&p, &v, &params),
    )?;
    let columns = PyDict::new(py);
    for (k, name) in INDICATOR_NAMES.iter().enumerate() {
        columns.set_item(name, PyArray1::from_slice(py, result.column(k)))?;
    }
    Ok((columns, result.max_potential_energy, result.mean_clustering))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("INDICATOR_NAMES", INDICATOR_NAMES.to_vec())?;
    m.add_function(wrap_pyfunction!(indicators, m)?)
}
