//! Binding of `fsapio_core::simulator`.

use crate::errors::run_released;
use crate::safety_model::PySafetyModel;
use crate::scenario::PyScenario;
use fsapio_core::controller::controller_by_name;
use fsapio_core::evaluation::evaluate_trajectory;
use fsapio_core::simulator::{Recording, Simulation};
use fsapio_core::Vector;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::IntoPyArray;
use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Runs a scenario; returns a dict of arrays, the metrics dict and the safety model.
#[pyfunction]
#[pyo3(signature = (scenario, controller, seed, record_every, safety_model=None))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    controller: &str,
    seed: u64,
    record_every: usize,
    safety_model: Option<PySafetyModel>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>, PySafetyModel)> {
    let scenario = scenario.inner.clone();
    let controller_name = controller.to_string();
    let model = safety_model.map(|m| m.inner);
    let n = scenario.positions.len();
    let output = run_released(
        py,
        || format!("simulate({:?}, controller={controller_name:?}, seed={seed})", scenario.name),
        || {
            let controller = controller_by_name(&controller_name, &scenario)?;
            let sim = Simulation::new(&scenario, controller.as_ref(), model, seed)?;
            Ok(sim.run(record_every))
        },
    )?;
    let arrays = recording_arrays(py, output.recording, n)?;
    let metrics = PyDict::new(py);
    for (k, v) in output.metrics {
        metrics.set_item(k, v)?;
    }
    Ok((arrays, metrics, PySafetyModel { inner: output.safety_model }))
}

/// The recorded arrays as a dict of numpy arrays.
pub(crate) fn recording_arrays<'py>(
    py: Python<'py>,
    rec: Recording,
    n: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let t = rec.times.len();
    let m = rec.n_indicators;
    let arrays = PyDict::new(py);
    let shape_err = |e: numpy::ndarray::ShapeError| pyo3::exceptions::PyRuntimeError::new_err(e.to_string());
    arrays.set_item("times", Array1::from(rec.times).into_pyarray(py))?;
    arrays.set_item(
        "positions",
        Array3::from_shape_vec((t, n, 3), rec.positions).map_err(shape_err)?.into_pyarray(py),
    )?;
    arrays.set_item(
        "velocities",
        Array3::from_shape_vec((t, n, 3), rec.velocities).map_err(shape_err)?.into_pyarray(py),
    )?;
    arrays.set_item(
        "scores",
        Array2::from_shape_vec((t, n), rec.scores).map_err(shape_err)?.into_pyarray(py),
    )?;
    arrays
        .set_item("zones", Array2::from_shape_vec((t, n), rec.zones).map_err(shape_err)?.into_pyarray(py))?;
    arrays.set_item(
        "indicators",
        Array3::from_shape_vec((t, n, m), rec.indicators).map_err(shape_err)?.into_pyarray(py),
    )?;
    Ok(arrays)
}

/// Scores recorded trajectories (T, N, 3) in a frame: arrays dict and metrics dict.
#[pyfunction]
fn evaluate<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    safety_model: &PySafetyModel,
    times: PyReadonlyArrayDyn<'py, f64>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    velocities: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let times = crate::arrays::vector("times", &times)?;
    let p = snapshots("positions", &positions, times.len())?;
    let v = snapshots("velocities", &velocities, times.len())?;
    let n = p.first().map_or(0, Vec::len);
    let scenario = scenario.inner.clone();
    let model = safety_model.inner.clone();
    let (recording, metrics) = run_released(
        py,
        || format!("evaluate({} steps)", times.len()),
        || evaluate_trajectory(&scenario, &model, &times, &p, &v),
    )?;
    let out = PyDict::new(py);
    for (k, value) in metrics {
        out.set_item(k, value)?;
    }
    Ok((recording_arrays(py, recording, n)?, out))
}

/// A (T, N, 3) array as T snapshots of N vectors.
fn snapshots(name: &str, array: &PyReadonlyArrayDyn<'_, f64>, t: usize) -> PyResult<Vec<Vec<Vector>>> {
    let shape = array.shape();
    if shape.len() != 3 || shape[2] != 3 || shape[0] != t {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{name} has shape {}; expected ({t}, N, 3)",
            crate::arrays::shape_text(shape)
        )));
    }
    let view = array.as_array();
    Ok(view
        .outer_iter()
        .map(|step| step.outer_iter().map(|r| Vector::new(r[0], r[1], r[2])).collect())
        .collect())
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CONTROLLER_NAMES", fsapio_core::controller::CONTROLLER_NAMES.to_vec())?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)
}
