//! Binding of `fsapio_core::safety::model`: the native `SafetyModel` class, wrapped by
//! `fsapio.SafetyModel` in Python.

use crate::arrays::{matrix, view};
use crate::runtime::run_released;
use fsapio_core::safety::model::SafetyModel;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArrayDyn};
use pyo3::prelude::*;

/// A frozen PCA frame (see `fsapio.SafetyModel`).
#[pyclass(name = "SafetyModel", module = "fsapio._fsapio", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct PySafetyModel {
    pub(crate) inner: fsapio_core::safety::model::SafetyModel,
}

#[pymethods]
impl PySafetyModel {
    /// `feature_names`: the matrix's column names (one per column), stored in the frame.
    #[staticmethod]
    #[pyo3(signature = (matrix, variance_threshold, feature_names=None))]
    fn fit(
        py: Python<'_>,
        matrix: PyReadonlyArrayDyn<'_, f64>,
        variance_threshold: f64,
        feature_names: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let (data, rows, cols) = self::matrix("matrix", &matrix)?;
        let inner = run_released(
            py,
            || format!("SafetyModel.fit(matrix of shape ({rows}, {cols}))"),
            || match feature_names {
                Some(names) => SafetyModel::fit_named(view(&data, rows, cols), variance_threshold, names),
                None => SafetyModel::fit(view(&data, rows, cols), variance_threshold),
            },
        )?;
        Ok(Self { inner })
    }

    fn score<'py>(
        &self,
        py: Python<'py>,
        matrix: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (data, rows, cols) = self::matrix("matrix", &matrix)?;
        let scores = run_released(
            py,
            || format!("SafetyModel.score(matrix of shape ({rows}, {cols}))"),
            || self.inner.score(view(&data, rows, cols)),
        )?;
        Ok(PyArray1::from_vec(py, scores))
    }

    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    #[staticmethod]
    fn from_json(json: &str) -> PyResult<Self> {
        fsapio_core::safety::model::SafetyModel::from_json(json)
            .map(|inner| Self { inner })
            .map_err(crate::errors::to_py)
    }

    #[getter]
    fn n_features(&self) -> usize {
        self.inner.n_features
    }

    #[getter]
    fn n_components(&self) -> usize {
        self.inner.n_components()
    }

    #[getter]
    fn variance_threshold(&self) -> f64 {
        self.inner.variance_threshold
    }

    #[getter]
    fn means<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.means)
    }

    #[getter]
    fn stds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.stds)
    }

    #[getter]
    fn explained_variance_ratio<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.explained_variance_ratio)
    }

    /// (M, n_components): eigenvectors as columns.
    #[getter]
    fn loadings<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let (m, c) = (self.inner.n_features, self.inner.n_components());
        Array2::from_shape_fn((m, c), |(r, k)| self.inner.loadings[k][r]).into_pyarray(py)
    }

    #[getter]
    fn score_min(&self) -> f64 {
        self.inner.score_min
    }

    #[getter]
    fn score_max(&self) -> f64 {
        self.inner.score_max
    }

    #[getter]
    fn calibration(&self) -> String {
        self.inner.calibration_name().to_string()
    }

    /// The names of the columns the frame was fitted on (empty when unknown).
    /// Which frame this is (`"general-1"`, `"scenario:paper"`, or `"fitted"`).
    #[getter]
    fn name(&self) -> String {
        self.inner.display_name().to_string()
    }

    /// This frame under another name (the name changes no score).
    fn with_name(&self, name: &str) -> Self {
        Self { inner: self.inner.clone().with_name(name) }
    }

    #[getter]
    fn feature_names(&self) -> Vec<String> {
        self.inner.feature_names.clone()
    }

    /// (K, 2): the knots [raw, score] of the score map (empty for min–max).
    #[getter]
    fn score_map<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let map = &self.inner.score_map;
        Array2::from_shape_fn((map.len(), 2), |(k, c)| map[k][c]).into_pyarray(py)
    }

    /// (M,) danger weights of the standardised row (empty: the PCA projection).
    #[getter]
    fn danger_weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.danger_weights)
    }

    /// Raw (un-normalised) scores of the rows of a (K, M) matrix.
    fn raw_score<'py>(
        &self,
        py: Python<'py>,
        matrix: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (data, rows, cols) = self::matrix("matrix", &matrix)?;
        if cols != self.inner.n_features {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "matrix has {cols} columns; the frame has {}",
                self.inner.n_features
            )));
        }
        let y = view(&data, rows, cols);
        y.require_finite("matrix").map_err(crate::errors::to_py)?;
        let mut scratch = vec![0.0; cols];
        Ok(PyArray1::from_vec(
            py,
            (0..rows).map(|i| self.inner.raw_score_with(y.row(i), &mut scratch)).collect(),
        ))
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySafetyModel>()
}
