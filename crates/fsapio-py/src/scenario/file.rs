//! Binding of `fsapio_core::scenario::file`: scenario files (TOML) read and written in
//! Rust; a bad file raises `fsapio.ConfigError(source, key, problem)`.

use crate::scenario::PyScenario;
use fsapio_core::scenario::Scenario;
use pyo3::prelude::*;

/// Parses a scenario file's text; `source` (the file name) goes into the error.
#[pyfunction]
fn scenario_from_toml(py: Python<'_>, text: &str, source: &str) -> PyResult<PyScenario> {
    match py.detach(|| Scenario::from_toml(text)) {
        Ok(inner) => Ok(PyScenario { inner }),
        Err(error) => Err(crate::errors::config_error(source, error.key, error.problem)),
    }
}

/// The scenario as a scenario file (TOML).
#[pyfunction]
fn scenario_to_toml(scenario: &PyScenario) -> String {
    scenario.inner.to_toml()
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(scenario_from_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_to_toml, m)?)
}
