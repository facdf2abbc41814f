//! Binding of `fsapio_core::safety::zones`.

use crate::arrays::vector;
use crate::runtime::run_released;
use fsapio_core::ZoneThresholds;
use numpy::{PyArray1, PyReadonlyArrayDyn};
use pyo3::prelude::*;

/// Zone codes (int8: 0 safe, 1 alert, 2 high-risk) of 1-D scores.
#[pyfunction]
#[pyo3(signature = (scores, theta1, theta2))]
fn zones<'py>(
    py: Python<'py>,
    scores: PyReadonlyArrayDyn<'py, f64>,
    theta1: f64,
    theta2: f64,
) -> PyResult<Bound<'py, PyArray1<i8>>> {
    let scores = vector("scores", &scores)?;
    let codes = run_released(
        py,
        || format!("zones({} scores)", scores.len()),
        || {
            let thresholds = ZoneThresholds::new(theta1, theta2)?;
            Ok(thresholds.classify_all(&scores)?.into_iter().map(|z| z.code()).collect::<Vec<i8>>())
        },
    )?;
    Ok(PyArray1::from_vec(py, codes))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(zones, m)?)
}
