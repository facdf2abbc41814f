//! Binding of `fsapio_core::{optimizer, pio, pso}`: `pio_minimize` and `pso_minimize`
//! on a Python cost function, wrapped by `fsapio.pio_minimize` / `fsapio.pso_minimize`.
//!
//! The cost is Python, so the GIL stays held for the whole run. Each evaluation calls
//! `fun` with a fresh 1-D float64 array and converts its return value with
//! `float()`-like rules (anything with `__float__` or `__index__`); a value that is not
//! a real number is a `TypeError` naming `fun`. An exception raised by `fun` stops the
//! run and propagates unchanged (the very exception object); a NaN or ±inf return is
//! `ValueError("fun returned nan at x = [...]")`.

use crate::arrays::vector;
use crate::errors::to_py;
use crate::runtime::run_attached;
use fsapio_core::{Bounds, OptimizeError, OptimizeResult, PioParams, PioVariant, Projection, PsoParams};
use numpy::{PyArray1, PyReadonlyArrayDyn};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;

/// (x, fun, nfev, history, nit), assembled into `fsapio.OptimizeResult` in Python.
type NativeResult<'py> = (Bound<'py, PyArray1<f64>>, f64, usize, Bound<'py, PyArray1<f64>>, usize);

/// Improved or canonical PIO on `fun` (see `fsapio.pio_minimize`).
#[pyfunction]
#[pyo3(signature = (
    fun, x0, *, population, map_compass_iters, landmark_iters, map_compass_factor, variant,
    bounds, seed, init_spread, unit_sphere,
    operators=PioParams::default().operators.as_str(), tolerance=PioParams::default().tolerance
))]
#[allow(clippy::too_many_arguments)]
fn pio_minimize<'py>(
    py: Python<'py>,
    fun: Bound<'py, PyAny>,
    x0: PyReadonlyArrayDyn<'py, f64>,
    population: usize,
    map_compass_iters: usize,
    landmark_iters: usize,
    map_compass_factor: f64,
    variant: &str,
    bounds: Option<(PyReadonlyArrayDyn<'py, f64>, PyReadonlyArrayDyn<'py, f64>)>,
    seed: u64,
    init_spread: f64,
    unit_sphere: bool,
    operators: &str,
    tolerance: f64,
) -> PyResult<NativeResult<'py>> {
    let operators: fsapio_core::PioOperators = operators.parse().map_err(to_py)?;
    let variant: PioVariant = variant.parse().map_err(to_py)?;
    let params = PioParams {
        population,
        map_compass_iters,
        landmark_iters,
        map_compass_factor,
        init_spread,
        variant,
        operators,
        tolerance,
        projection: projection(unit_sphere),
        ..PioParams::default()
    };
    let (x0, bounds) = (vector("x0", &x0)?, bounds_of(bounds)?);
    fsapio_core::limits::require_optimiser_size(
        population,
        x0.len(),
        &[("map_compass_iters", map_compass_iters), ("landmark_iters", landmark_iters)],
    )
    .map_err(to_py)?;
    require_callable(&fun)?;
    let result = run_attached(
        || format!("pio_minimize(x0 of length {}, seed={seed})", x0.len()),
        || {
            fsapio_core::pio_minimize(|x: &[f64]| evaluate(&fun, x), &x0, &params, bounds.as_ref(), seed)
                .map_err(|e| to_py_error(py, e))
        },
    )?;
    Ok(into_python(py, result))
}

/// Global-best PSO on `fun` (see `fsapio.pso_minimize`).
#[pyfunction]
#[pyo3(signature = (fun, x0, *, population, iters, bounds, seed, init_spread, unit_sphere))]
#[allow(clippy::too_many_arguments)]
fn pso_minimize<'py>(
    py: Python<'py>,
    fun: Bound<'py, PyAny>,
    x0: PyReadonlyArrayDyn<'py, f64>,
    population: usize,
    iters: usize,
    bounds: Option<(PyReadonlyArrayDyn<'py, f64>, PyReadonlyArrayDyn<'py, f64>)>,
    seed: u64,
    init_spread: f64,
    unit_sphere: bool,
) -> PyResult<NativeResult<'py>> {
    let params = PsoParams { population, iters, init_spread, projection: projection(unit_sphere) };
    let (x0, bounds) = (vector("x0", &x0)?, bounds_of(bounds)?);
    fsapio_core::limits::require_optimiser_size(population, x0.len(), &[("iters", iters)]).map_err(to_py)?;
    require_callable(&fun)?;
    let result = run_attached(
        || format!("pso_minimize(x0 of length {}, seed={seed})", x0.len()),
        || {
            fsapio_core::pso_minimize(|x: &[f64]| evaluate(&fun, x), &x0, &params, bounds.as_ref(), seed)
                .map_err(|e| to_py_error(py, e))
        },
    )?;
    Ok(into_python(py, result))
}

fn projection(unit_sphere: bool) -> Projection {
    if unit_sphere {
        Projection::UnitSphere
    } else {
        Projection::None
    }
}

fn bounds_of(
    bounds: Option<(PyReadonlyArrayDyn<'_, f64>, PyReadonlyArrayDyn<'_, f64>)>,
) -> PyResult<Option<Bounds>> {
    bounds
        .map(|(lower, upper)| {
            Bounds::new(vector("bounds", &lower)?, vector("bounds", &upper)?).map_err(to_py)
        })
        .transpose()
}

fn require_callable(fun: &Bound<'_, PyAny>) -> PyResult<()> {
    if fun.is_callable() {
        Ok(())
    } else {
        Err(PyTypeError::new_err(format!("fun must be callable; got {}", type_name(fun))))
    }
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "an object".into())
}

/// One call of the Python cost. A `TypeError` from the conversion to float becomes a
/// `TypeError` naming `fun` (caused by the original); any other exception is returned
/// as it is.
fn evaluate(fun: &Bound<'_, PyAny>, x: &[f64]) -> PyResult<f64> {
    let py = fun.py();
    let value = fun.call1((PyArray1::from_slice(py, x),))?;
    value.extract::<f64>().map_err(|error| {
        if error.is_instance_of::<PyTypeError>(py) {
            let named =
                PyTypeError::new_err(format!("fun must return a real number; got {}", type_name(&value)));
            named.set_cause(py, Some(error));
            named
        } else {
            error
        }
    })
}

fn to_py_error(py: Python<'_>, error: OptimizeError<PyErr>) -> PyErr {
    match error {
        OptimizeError::Cost(error) => error,
        OptimizeError::NonFinite { x, value } => {
            let value = if value.is_nan() {
                "nan".to_string()
            } else if value > 0.0 {
                "inf".to_string()
            } else {
                "-inf".to_string()
            };
            // Python's own float formatting for the point.
            let x =
                PyList::new(py, &x).and_then(|list| list.str()).map(|s| s.to_string()).unwrap_or_default();
            PyValueError::new_err(format!("fun returned {value} at x = {x}"))
        }
        OptimizeError::Invalid(error) => to_py(error),
    }
}

fn into_python(py: Python<'_>, result: OptimizeResult) -> NativeResult<'_> {
    (
        PyArray1::from_vec(py, result.x),
        result.fun,
        result.nfev,
        PyArray1::from_vec(py, result.history),
        result.iterations,
    )
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(pio_minimize, m)?)?;
    m.add_function(wrap_pyfunction!(pso_minimize, m)?)?;
    m.add("PIO_VARIANTS", PioVariant::NAMES.to_vec())?;
    // The defaults of `fsapio.pio_minimize` and `pso_minimize`: the core's.
    let (pio, pso) = (PioParams::default(), PsoParams::default());
    let defaults = pyo3::types::PyDict::new(m.py());
    defaults.set_item("population", pio.population)?;
    defaults.set_item("map_compass_iters", pio.map_compass_iters)?;
    defaults.set_item("landmark_iters", pio.landmark_iters)?;
    defaults.set_item("map_compass_factor", pio.map_compass_factor)?;
    defaults.set_item("variant", pio.variant.as_str())?;
    defaults.set_item("init_spread", pio.init_spread)?;
    defaults.set_item("operators", pio.operators.as_str())?;
    defaults.set_item("tolerance", pio.tolerance)?;
    m.add("PIO_DEFAULTS", defaults)?;
    let defaults = pyo3::types::PyDict::new(m.py());
    defaults.set_item("population", pso.population)?;
    defaults.set_item("iters", pso.iters)?;
    defaults.set_item("init_spread", pso.init_spread)?;
    m.add("PSO_DEFAULTS", defaults)
}
