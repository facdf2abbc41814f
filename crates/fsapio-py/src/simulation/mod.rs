//! Binding of `fsapio_core::simulation`: the stepping `Simulation` and `simulate`, the
//! batch of runs, the frame's life cycle (calibrate, assess) and the vectorised worlds
//! behind `fsapio.envs`.

pub(crate) mod batch;
pub(crate) mod engine;
pub(crate) mod frame;
pub(crate) mod worlds;

use pyo3::prelude::*;

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    batch::register(m)?;
    frame::register(m)?;
    engine::register(m)?;
    worlds::register(m)
}
