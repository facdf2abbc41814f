//! Binding of `fsapio_core::safety::pca`.

use crate::arrays::{matrix, view};
use crate::runtime::run_released;
use numpy::{PyArray1, PyReadonlyArrayDyn};
use pyo3::prelude::*;

/// Per-snapshot PCA safety score of a (K, M) matrix.
#[pyfunction]
#[pyo3(signature = (matrix, variance_threshold))]
fn pca_score<'py>(
    py: Python<'py>,
    matrix: PyReadonlyArrayDyn<'py, f64>,
    variance_threshold: f64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (data, rows, cols) = self::matrix("matrix", &matrix)?;
    let scores = run_released(
        py,
        || format!("pca_score(matrix of shape ({rows}, {cols}))"),
        || fsapio_core::pca_score(view(&data, rows, cols), variance_threshold),
    )?;
    Ok(PyArray1::from_vec(py, scores))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(pca_score, m)?)
}
