//! Binding of `fsapio_core::safety`: the eight indicators, the PCA score, the zones
//! and the safety frame (`SafetyModel`).

pub(crate) mod indicators;
pub(crate) mod model;
pub(crate) mod pca;
pub(crate) mod zones;

use pyo3::prelude::*;

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    indicators::register(m)?;
    model::register(m)?;
    pca::register(m)?;
    zones::register(m)
}
