//! numpy ↔ core conversions with shape checks that name the argument.

use crate::errors::ShapeError;
use fsapio_core::{RowMajorView, Vector};
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// "(5, 2)" for a shape.
pub(crate) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// An (N, 3) float64 array as N vectors.
pub(crate) fn vectors(name: &str, array: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<Vec<Vector>> {
    let shape = array.shape();
    if shape.len() != 2 || shape[1] != 3 {
        return Err(ShapeError::new_err(format!("{name} has shape {}; expected (N, 3)", shape_text(shape))));
    }
    let view = array.as_array();
    Ok(view.outer_iter().map(|row| Vector::new(row[0], row[1], row[2])).collect())
}

/// A (K, M) float64 array as row-major data.
pub(crate) fn matrix(name: &str, array: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<(Vec<f64>, usize, usize)> {
    let shape = array.shape();
    if shape.len() != 2 {
        return Err(ShapeError::new_err(format!("{name} has shape {}; expected (K, M)", shape_text(shape))));
    }
    let data: Vec<f64> = array.as_array().iter().copied().collect();
    Ok((data, shape[0], shape[1]))
}

/// A 1-D float64 array.
pub(crate) fn vector(name: &str, array: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<Vec<f64>> {
    let shape = array.shape();
    if shape.len() != 1 {
        return Err(ShapeError::new_err(format!("{name} has shape {}; expected (K,)", shape_text(shape))));
    }
    Ok(array.as_array().iter().copied().collect())
}

/// Borrows row-major data as a core matrix view (the shape is consistent by construction).
pub(crate) fn view(data: &[f64], rows: usize, cols: usize) -> RowMajorView<'_> {
    RowMajorView::new(data, rows, cols).expect("rows * cols values")
}

/// A (T, N, 3) float64 array as step-major positions: `(positions, T, N)`.
pub(crate) fn frames(
    name: &str,
    array: &PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<(Vec<Vector>, usize, usize)> {
    let shape = array.shape();
    if shape.len() != 3 || shape[2] != 3 {
        return Err(ShapeError::new_err(format!(
            "{name} has shape {}; expected (T, N, 3)",
            shape_text(shape)
        )));
    }
    let view = array.as_array();
    let points = view
        .outer_iter()
        .flat_map(|step| step.outer_iter().map(|r| Vector::new(r[0], r[1], r[2])).collect::<Vec<_>>());
    Ok((points.collect(), shape[0], shape[1]))
}
