//! Binding of `fsapio_core::simulator`.

use crate::errors::run_released;
use crate::safety_model::PySafetyModel;
use crate::scenario::PyScenario;
use fsapio_core::controller::controller_by_name;
use fsapio_core::simulator::Simulation;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::IntoPyArray;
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
            let controller = controller_by_name(&controller_name, scenario.apf)?;
            let sim = Simulation::new(&scenario, controller.as_ref(), model, seed)?;
            Ok(sim.run(record_every))
        },
    )?;
    let rec = output.recording;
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
    let metrics = PyDict::new(py);
    for (k, v) in output.metrics {
        metrics.set_item(k, v)?;
    }
    Ok((arrays, metrics, PySafetyModel { inner: output.safety_model }))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CONTROLLER_NAMES", fsapio_core::controller::CONTROLLER_NAMES.to_vec())?;
    m.add_function(wrap_pyfunction!(simulate, m)?)
}
