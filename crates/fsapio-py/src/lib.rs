//! `fsapio._fsapio`: the private native module behind the `fsapio` Python package.
//!
//! This crate is thin on purpose: convert and validate the arguments, release the
//! GIL, call `fsapio-core`, convert back. One folder per core folder it exposes (safety, simulation, control, optimizers,
//! metrics, scenario), the errors, and the runtime (GIL, Ctrl-C, progress) beside them.

use pyo3::prelude::*;

mod arrays;
mod control;
mod errors;
mod metrics;
mod optimizers;
mod runtime;
mod safety;
mod scenario;
mod simulation;

#[pymodule]
fn _fsapio(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("COORDINATE_LIMIT", fsapio_core::math::COORDINATE_LIMIT)?;
    m.add("MAX_SEED", fsapio_core::limits::MAX_SEED)?;
    let sizes = pyo3::types::PyDict::new(m.py());
    for (name, limit) in [
        ("drones", fsapio_core::limits::MAX_DRONES),
        ("obstacles", fsapio_core::limits::MAX_OBSTACLES),
        ("iterations", fsapio_core::limits::MAX_ITERATIONS),
        ("population", fsapio_core::limits::MAX_POPULATION),
        ("swarm_floats", fsapio_core::limits::MAX_SWARM_FLOATS),
        ("neighbor_entries", fsapio_core::limits::MAX_NEIGHBOR_ENTRIES),
    ] {
        sizes.set_item(name, limit)?;
    }
    sizes.set_item("steps", fsapio_core::limits::MAX_STEPS)?;
    sizes.set_item("calibration_drone_steps", fsapio_core::limits::MAX_CALIBRATION_DRONE_STEPS)?;
    m.add("SIZE_LIMITS", sizes)?;
    control::register(m)?;
    errors::register(m)?;
    metrics::register(m)?;
    optimizers::register(m)?;
    runtime::register(m)?;
    safety::register(m)?;
    scenario::register(m)?;
    simulation::register(m)?;
    Ok(())
}
