//! Binding of `fsapio_core::metrics`: separations, close pairs and clearances of
//! recorded positions.

pub(crate) mod proximity;

use pyo3::prelude::*;

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    proximity::register(m)
}
