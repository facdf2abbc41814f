//! From core errors to Python exceptions, and the guard that keeps Rust panics from
//! crossing the boundary.
//!
//! Every [`FsapioError`] is a `ValueError` whose message names the argument. A panic
//! (a bug, never a reaction to bad input) becomes `fsapio.InternalError`, a
//! `RuntimeError` subclass whose message says so and describes the call.

use fsapio_core::FsapioError;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

pyo3::create_exception!(
    _fsapio,
    InternalError,
    PyRuntimeError,
    "A bug in fsapio (a Rust panic caught at the boundary); please report it with the message."
);

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InternalError", m.py().get_type::<InternalError>())
}

/// Converts a core error into the Python exception a user sees.
pub(crate) fn to_py(error: FsapioError) -> PyErr {
    PyValueError::new_err(error.to_string())
}

/// Runs `work` with the GIL released, turning core errors into `ValueError` and a
/// panic into [`InternalError`] that names `call` (a short description of the input).
pub(crate) fn run_released<T, F>(py: Python<'_>, call: impl FnOnce() -> String, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> Result<T, FsapioError> + Send,
{
    match py.detach(|| catch_unwind(AssertUnwindSafe(work))) {
        Ok(result) => result.map_err(to_py),
        Err(panic) => Err(internal_error(panic.as_ref(), call)),
    }
}

/// Runs `work` with the GIL held (it calls back into Python, e.g. a cost function),
/// turning a panic into [`InternalError`] that names `call`; Python errors pass
/// through unchanged.
pub(crate) fn run_attached<T, F>(call: impl FnOnce() -> String, work: F) -> PyResult<T>
where
    F: FnOnce() -> PyResult<T>,
{
    catch_unwind(AssertUnwindSafe(work)).unwrap_or_else(|panic| Err(internal_error(panic.as_ref(), call)))
}

fn internal_error(panic: &(dyn Any + Send), call: impl FnOnce() -> String) -> PyErr {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    InternalError::new_err(format!("internal error in fsapio ({what}) during {}", call()))
}
