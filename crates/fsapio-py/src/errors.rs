//! From core errors to Python exceptions, and the guard that keeps Rust panics from
//! crossing the boundary.
//!
//! One tree under `fsapio.FsapioError` (an `Exception`; docs/api.md, "Errors"): every
//! [`CoreError`] variant has its own class, a subclass of `FsapioError` and of
//! `ValueError` (so `except ValueError` keeps working); the message names the argument.
//! Bad input files raise `fsapio.ConfigError(file, key, problem)`, also both. A panic
//! (a bug, never a reaction to bad input) becomes `fsapio.InternalError`, a
//! `FsapioError` only, whose message says so and describes the call.

use fsapio_core::FsapioError as CoreError;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyMemoryError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyCFunction, PyDict, PyTuple};
use std::any::Any;

pyo3::create_exception!(
    fsapio,
    FsapioError,
    PyException,
    "The base class of every error fsapio raises (docs/api.md, \"Errors\"): the argument and \
input-file errors (each also a ValueError), InternalError (a bug) and the environments' \
EnvInUseError (also a RuntimeError)."
);
pyo3::create_exception!(
    fsapio,
    ShapeError,
    FsapioError,
    "An array with the wrong shape; the message names the argument, its shape and the expected one."
);
pyo3::create_exception!(
    fsapio,
    NonFiniteError,
    FsapioError,
    "A NaN or infinity where a finite number is required; the message names the argument, row and column."
);
pyo3::create_exception!(
    fsapio,
    TooLargeError,
    FsapioError,
    "A coordinate (m) or velocity component (m/s) beyond fsapio.COORDINATE_LIMIT, or a count (drones, obstacles, optimiser iterations or population) beyond its limit in fsapio.SIZE_LIMITS."
);
pyo3::create_exception!(
    fsapio,
    OutOfRangeError,
    FsapioError,
    "A scalar parameter outside its allowed range; the message names the parameter and the range."
);
pyo3::create_exception!(
    fsapio,
    InvalidArgumentError,
    FsapioError,
    "An argument that is invalid for another reason (unknown name, inconsistent lengths, …)."
);
pyo3::create_exception!(
    fsapio,
    EigenError,
    FsapioError,
    "The eigendecomposition of the indicator covariance failed."
);
pyo3::create_exception!(
    fsapio,
    SafetyModelJsonError,
    FsapioError,
    "A safety model's JSON that does not parse or is inconsistent."
);
pyo3::create_exception!(
    fsapio,
    ConfigError,
    FsapioError,
    "ConfigError(file, key, problem): a problem in an input file (scenario TOML, sweep TOML, \
flight log). str(err) is \"FILE: KEY: PROBLEM\" (KEY a dotted path such as \
drones.positions[2]), or \"FILE: PROBLEM\" when key is None; the parts are the attributes \
file, key and problem."
);

pyo3::create_exception!(
    fsapio,
    InternalError,
    FsapioError,
    "A bug in fsapio (a Rust panic caught at the boundary, or a broken invariant): never a \
reaction to bad input, so neither a ValueError nor a RuntimeError; please report it with \
the message."
);

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add("FsapioError", py.get_type::<FsapioError>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("TooLargeError", py.get_type::<TooLargeError>())?;
    m.add("OutOfRangeError", py.get_type::<OutOfRangeError>())?;
    m.add("InvalidArgumentError", py.get_type::<InvalidArgumentError>())?;
    m.add("EigenError", py.get_type::<EigenError>())?;
    m.add("SafetyModelJsonError", py.get_type::<SafetyModelJsonError>())?;
    // The argument and input-file errors are ValueErrors too (`except ValueError` keeps
    // working): (FsapioError, ValueError), which `create_exception!`'s one base cannot
    // say; their instance layout is BaseException's, so the bases may be reassigned.
    let value_error = py.get_type::<PyValueError>();
    for class in [
        py.get_type::<ShapeError>(),
        py.get_type::<NonFiniteError>(),
        py.get_type::<TooLargeError>(),
        py.get_type::<OutOfRangeError>(),
        py.get_type::<InvalidArgumentError>(),
        py.get_type::<EigenError>(),
        py.get_type::<SafetyModelJsonError>(),
        py.get_type::<ConfigError>(),
    ] {
        let base = class.getattr("__base__")?;
        class.setattr("__bases__", PyTuple::new(py, [base, value_error.clone().into_any()])?)?;
    }
    let config_error = py.get_type::<ConfigError>();
    // A builtin function does not bind to an instance; partialmethod makes it a method.
    let init = PyCFunction::new_closure(py, Some(c"__init__"), None, config_error_init)?;
    let method = py.import("functools")?.getattr("partialmethod")?.call1((init,))?;
    config_error.setattr("__init__", method)?;
    m.add("ConfigError", config_error)
}

/// `ConfigError.__init__(self, file, key, problem)`: the attributes, and the message
/// "FILE: KEY: PROBLEM" (or "FILE: PROBLEM" when `key` is None or empty). Returns
/// `None` explicitly: a closure's `()` becomes an empty tuple, which `__init__` must
/// not return.
fn config_error_init(args: &Bound<'_, PyTuple>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Py<PyAny>> {
    const NAMES: [&str; 3] = ["file", "key", "problem"];
    let this = args.get_item(0)?;
    let mut parts = Vec::with_capacity(3);
    for (k, name) in NAMES.iter().enumerate() {
        let by_keyword = match kwargs {
            Some(kwargs) => kwargs.get_item(name)?,
            None => None,
        };
        match (args.get_item(k + 1).ok(), by_keyword) {
            (Some(value), None) | (None, Some(value)) => parts.push(value),
            (Some(_), Some(_)) => {
                return Err(PyTypeError::new_err(format!(
                    "ConfigError() got multiple values for argument '{name}'"
                )))
            }
            (None, None) => {
                return Err(PyTypeError::new_err(format!("ConfigError() missing required argument '{name}'")))
            }
        }
    }
    if args.len() > 4
        || kwargs.is_some_and(|kw| kw.keys().iter().any(|k| !NAMES.iter().any(|n| k.eq(n).unwrap_or(false))))
    {
        return Err(PyTypeError::new_err("ConfigError() takes exactly the arguments (file, key, problem)"));
    }
    let file = parts[0].str()?;
    let (key, problem) = (&parts[1], &parts[2]);
    let message = if key.is_truthy()? {
        format!("{file}: {}: {}", key.str()?, problem.str()?)
    } else {
        format!("{file}: {}", problem.str()?)
    };
    this.setattr("file", &file)?;
    this.setattr("key", key)?;
    this.setattr("problem", problem)?;
    let py = args.py();
    py.get_type::<PyValueError>().getattr("__init__")?.call1((this, message))?;
    Ok(py.None())
}

/// The exception of a scenario-file error, as the Python side raises it.
pub(crate) fn config_error(source: &str, key: Option<String>, problem: String) -> PyErr {
    ConfigError::new_err((source.to_string(), key, problem))
}

/// Converts a core error into the Python exception a user sees: one class per variant.
pub(crate) fn to_py(error: CoreError) -> PyErr {
    let message = error.to_string();
    match error {
        CoreError::Shape { .. } => ShapeError::new_err(message),
        CoreError::NonFinite { .. } => NonFiniteError::new_err(message),
        CoreError::TooLarge { .. } => TooLargeError::new_err(message),
        CoreError::OutOfRange { .. } => OutOfRangeError::new_err(message),
        CoreError::Invalid { .. } => InvalidArgumentError::new_err(message),
        CoreError::Eigen(_) => EigenError::new_err(message),
        CoreError::ModelJson(_) => SafetyModelJsonError::new_err(message),
        CoreError::TooMany { .. } | CoreError::BeyondLimit { .. } => TooLargeError::new_err(message),
        CoreError::Allocation { .. } => PyMemoryError::new_err(message),
        CoreError::TooManyNeighbors { .. } => TooLargeError::new_err(message),
        CoreError::Interrupted => PyKeyboardInterrupt::new_err(message),
    }
}

pub(crate) fn internal_error(panic: &(dyn Any + Send), call: impl FnOnce() -> String) -> PyErr {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    InternalError::new_err(format!("internal error in fsapio ({what}) during {}", call()))
}
