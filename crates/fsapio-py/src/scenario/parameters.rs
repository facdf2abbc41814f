//! Binding of `fsapio_core::scenario::parameters`: the declaration of every scenario
//! parameter, as `_fsapio.PARAMETERS` (wrapped by `fsapio.PARAMETERS`), so that Python's
//! keyword defaults, name lists and sweeps read the one table.

use fsapio_core::scenario::parameters::{Kind, Parameter, Value, PARAMETERS};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// One row: (name, kind, default, unit, doc, range, values, none, in_file). `kind` is
/// "real", "count", "flag" or "choice"; `default` a float, int, bool or str; `range` the
/// interval a number must lie in (`"(0, 100]"`, empty for flags and choices); `values`
/// a choice's names; `none` what 0 means for a count that allows none (else None).
fn row<'py>(py: Python<'py>, parameter: &Parameter) -> PyResult<Bound<'py, PyTuple>> {
    let (kind, range, none) = match parameter.kind {
        Kind::Real(range) => ("real", range.to_string(), None),
        Kind::Count { range, none } => ("count", range.to_string(), none),
        Kind::Flag => ("flag", String::new(), None),
        Kind::Choice(_) => ("choice", String::new(), None),
    };
    let default = match parameter.default_value() {
        Value::Real(x) => x.into_pyobject(py)?.into_any(),
        Value::Count(k) => k.into_pyobject(py)?.into_any(),
        Value::Flag(on) => on.into_pyobject(py)?.to_owned().into_any(),
        Value::Choice(name) => name.into_pyobject(py)?.into_any(),
    };
    (
        parameter.name,
        kind,
        default,
        parameter.unit,
        parameter.doc,
        range,
        parameter.values().to_vec(),
        none,
        parameter.in_file,
    )
        .into_pyobject(py)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let rows = PARAMETERS.iter().map(|p| row(m.py(), p)).collect::<PyResult<Vec<_>>>()?;
    m.add("PARAMETERS", PyTuple::new(m.py(), rows)?)
}
