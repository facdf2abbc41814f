//! Binding of `fsapio_core::control`: the look-ahead cost the optimisers rank
//! directions by.

pub(crate) mod lookahead;

use pyo3::prelude::*;

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    lookahead::register(m)
}
