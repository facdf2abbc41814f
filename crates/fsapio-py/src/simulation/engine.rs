//! Binding of `fsapio_core::simulation::{run, engine, evaluation}`: a run, a running
//! simulation, and the evaluation of a recorded trajectory.

use crate::errors::to_py;
use crate::runtime::{run_interruptible, run_interruptible_here, run_interruptible_reporting, Progress};
use crate::safety::model::PySafetyModel;
use crate::scenario::PyScenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::evaluation::evaluate_trajectory;
use fsapio_core::simulation::frame::general::default_frame_steps;
use fsapio_core::simulation::recording::{RecordOptions, RecordedArrays, Recording};
use fsapio_core::simulation::run::{run, start};
use fsapio_core::Vector;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::IntoPyArray;
use numpy::{PyArray1, PyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Runs a scenario; returns a dict of arrays (the recorded ones), the metrics dict and
/// the safety model. `record` names the arrays to keep; the recording budget is
/// checked before anything runs (calibration included). `progress(done, total)` is
/// called as the steps of the calibration (when no frame is given) and of the run go.
#[pyfunction]
#[pyo3(signature = (scenario, controller, seed, record_every, safety_model=None, record=None, max_recording_bytes=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    controller: &str,
    seed: u64,
    record_every: usize,
    safety_model: Option<PySafetyModel>,
    record: Option<Vec<String>>,
    max_recording_bytes: Option<u64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyDict>, PySafetyModel)> {
    let scenario = scenario.inner.clone();
    let controller_name = controller.to_string();
    let model = safety_model.map(|m| m.inner);
    let n = scenario.positions.len();
    let options = record_options(record_every, record.as_deref(), max_recording_bytes)?;
    let (steps, _) = recording_shape(&scenario)?;
    // `run` refuses an invalid scenario, a recording beyond the budget and a frame that
    // does not fit before anything runs (the calibration included).
    let calibration = if model.is_none() { default_frame_steps(&scenario) } else { 0 };
    let progress = progress.map(|report| Progress { report, total: calibration + steps as u64 });
    let output = run_interruptible_reporting(
        py,
        || format!("simulate({:?}, controller={controller_name:?}, seed={seed})", scenario.name),
        progress.as_ref(),
        |watch| run(&scenario, &controller_name, model, seed, &watch.recording(options)),
    )?;
    let arrays = recording_arrays(py, output.recording, n)?;
    let metrics = metrics_dict(py, &output.metrics)?;
    Ok((arrays, metrics, PySafetyModel { inner: output.safety_model }))
}

/// The record options from the Python arguments (`None`: every array, default budget).
fn record_options(
    record_every: usize,
    record: Option<&[String]>,
    max_recording_bytes: Option<u64>,
) -> PyResult<RecordOptions> {
    let arrays = match record {
        Some(names) => RecordedArrays::from_names(names.iter().map(String::as_str)).map_err(to_py)?,
        None => RecordedArrays::ALL,
    };
    Ok(RecordOptions {
        every: record_every,
        arrays,
        max_bytes: max_recording_bytes
            .unwrap_or(fsapio_core::simulation::recording::DEFAULT_MAX_RECORDING_BYTES),
    })
}

/// The number of steps and of indicator columns of a scenario's run.
fn recording_shape(scenario: &fsapio_core::scenario::Scenario) -> PyResult<(usize, usize)> {
    let m = fsapio_core::safety::rows::row_width(&scenario.safety.indicators, !scenario.obstacles.is_empty());
    Ok((scenario.flight_steps().map_err(to_py)?, m))
}

/// The exact size in bytes of a run's recording (see `fsapio_core::simulation::recording`).
#[pyfunction]
#[pyo3(signature = (scenario, record_every, record=None))]
fn recording_bytes(scenario: &PyScenario, record_every: usize, record: Option<Vec<String>>) -> PyResult<u64> {
    let options = record_options(record_every, record.as_deref(), None)?;
    let (steps, m) = recording_shape(&scenario.inner)?;
    Ok(options.estimate_bytes(steps, scenario.inner.positions.len(), m))
}

fn metrics_dict<'py>(
    py: Python<'py>,
    metrics: &std::collections::BTreeMap<String, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (k, v) in metrics {
        out.set_item(k, v)?;
    }
    Ok(out)
}

/// The recorded arrays as a dict of numpy arrays.
pub(crate) fn recording_arrays<'py>(
    py: Python<'py>,
    rec: Recording,
    n: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let t = rec.times.len();
    let m = rec.n_indicators;
    let kept = rec.arrays;
    let arrays = PyDict::new(py);
    let shape_err = |e: numpy::ndarray::ShapeError| pyo3::exceptions::PyRuntimeError::new_err(e.to_string());
    arrays.set_item("times", Array1::from(rec.times).into_pyarray(py))?;
    if kept.positions {
        let positions = Array3::from_shape_vec((t, n, 3), rec.positions).map_err(shape_err)?;
        arrays.set_item("positions", positions.into_pyarray(py))?;
    }
    if kept.velocities {
        let velocities = Array3::from_shape_vec((t, n, 3), rec.velocities).map_err(shape_err)?;
        arrays.set_item("velocities", velocities.into_pyarray(py))?;
    }
    if kept.scores {
        arrays.set_item(
            "scores",
            Array2::from_shape_vec((t, n), rec.scores).map_err(shape_err)?.into_pyarray(py),
        )?;
    }
    if kept.zones {
        arrays.set_item(
            "zones",
            Array2::from_shape_vec((t, n), rec.zones).map_err(shape_err)?.into_pyarray(py),
        )?;
    }
    if kept.indicators {
        let indicators = Array3::from_shape_vec((t, n, m), rec.indicators).map_err(shape_err)?;
        arrays.set_item("indicators", indicators.into_pyarray(py))?;
    }
    Ok(arrays)
}

/// A running simulation (see `fsapio.Simulation`): it owns its controller and state.
#[pyclass(name = "Simulation", module = "fsapio._fsapio")]
pub(crate) struct PySimulation {
    inner: Simulation<'static>,
}

/// N vectors as a fresh (N, 3) array.
fn vector_rows<'py>(py: Python<'py>, vectors: &[Vector]) -> Bound<'py, PyArray2<f64>> {
    let data: Vec<f64> = vectors.iter().flat_map(|v| [v.x, v.y, v.z]).collect();
    Array2::from_shape_vec((vectors.len(), 3), data).expect("N rows of 3").into_pyarray(py)
}

#[pymethods]
impl PySimulation {
    /// `progress(done, total)` is called as the calibration's steps go (only when no
    /// frame is given: otherwise there is nothing long to report).
    #[new]
    #[pyo3(signature = (scenario, controller, seed, safety_model=None, progress=None))]
    fn new(
        py: Python<'_>,
        scenario: &PyScenario,
        controller: &str,
        seed: u64,
        safety_model: Option<PySafetyModel>,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Self> {
        let scenario = scenario.inner.clone();
        let controller_name = controller.to_string();
        let model = safety_model.map(|m| m.inner);
        let progress = match (&model, progress) {
            (None, Some(report)) => Some(Progress { report, total: default_frame_steps(&scenario) }),
            _ => None,
        };
        let inner = run_interruptible_reporting(
            py,
            || format!("Simulation({:?}, controller={controller_name:?}, seed={seed})", scenario.name),
            progress.as_ref(),
            |watch| start(&scenario, &controller_name, model, seed, &watch),
        )?;
        Ok(Self { inner })
    }

    /// Advances `n` steps with the GIL released; Ctrl-C stops it between two steps
    /// (the simulation stays at the last step finished).
    fn step(&mut self, py: Python<'_>, n: usize) -> PyResult<()> {
        let sim = &mut self.inner;
        let at = sim.step_index();
        run_interruptible_here(
            py,
            || format!("Simulation.step(n={n}) at step {at}"),
            |watch| {
                for _ in 0..n {
                    watch.before_step()?;
                    sim.try_step()?;
                }
                Ok(())
            },
        )
    }

    #[pyo3(signature = (accelerations, filter = false))]
    fn set_accelerations(
        &mut self,
        accelerations: PyReadonlyArrayDyn<'_, f64>,
        filter: bool,
    ) -> PyResult<()> {
        let a = crate::arrays::vectors("accelerations", &accelerations)?;
        self.inner.set_accelerations_filtered(&a, filter).map_err(to_py)
    }

    #[getter]
    fn filter_active<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<bool>> {
        numpy::PyArray1::from_vec(py, self.inner.filter_active())
    }

    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        metrics_dict(py, &self.inner.metrics())
    }

    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    #[getter]
    fn step_index(&self) -> usize {
        self.inner.step_index()
    }

    #[getter]
    fn total_steps(&self) -> usize {
        self.inner.total_steps()
    }

    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vector_rows(py, self.inner.positions())
    }

    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vector_rows(py, self.inner.velocities())
    }

    #[getter]
    fn accelerations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vector_rows(py, self.inner.accelerations())
    }

    #[getter]
    fn scores<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.scores())
    }

    #[getter]
    fn zones<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i8>> {
        let codes: Vec<i8> = self.inner.zones().iter().map(|z| z.code()).collect();
        codes.into_pyarray(py)
    }

    #[getter]
    fn indicators<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows = self.inner.indicator_rows();
        let m = self.inner.safety_model().n_features;
        Array2::from_shape_vec((rows.len() / m.max(1), m), rows.to_vec())
            .expect("N rows of M")
            .into_pyarray(py)
    }

    #[getter]
    fn safety_model(&self) -> PySafetyModel {
        PySafetyModel { inner: self.inner.safety_model().clone() }
    }

    // --- State snapshots and copies (fsapio_core::simulation::state).

    /// The state as JSON (see `fsapio_core::simulation::state`).
    fn get_state(&self) -> String {
        self.inner.state().to_json()
    }

    /// Puts the simulation in a state from `get_state` (checked first).
    fn set_state(&mut self, state: &str) -> PyResult<()> {
        let state = fsapio_core::simulation::state::SimulationState::from_json(state).map_err(to_py)?;
        self.inner.restore_state(&state).map_err(to_py)
    }

    /// An independent copy: the whole engine, metrics included.
    fn copy(&self) -> Self {
        Self { inner: self.inner.clone() }
    }

    /// The controller's command for the current state (advances its random stream as
    /// the next step would).
    fn controller_command<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vector_rows(py, &self.inner.controller_command())
    }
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
    let (recording, metrics) = run_interruptible(
        py,
        || format!("evaluate({} steps)", times.len()),
        |watch| evaluate_trajectory(&scenario, &model, &times, &p, &v, &watch),
    )?;
    Ok((recording_arrays(py, recording, n)?, metrics_dict(py, &metrics)?))
}

/// A (T, N, 3) array as T snapshots of N vectors.
pub(crate) fn snapshots(
    name: &str,
    array: &PyReadonlyArrayDyn<'_, f64>,
    t: usize,
) -> PyResult<Vec<Vec<Vector>>> {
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
    m.add("CONTROLLER_NAMES", fsapio_core::control::registry::CONTROLLER_NAMES.to_vec())?;
    m.add("METRIC_NAMES", fsapio_core::metrics::run::METRIC_NAMES.to_vec())?;
    m.add("PERCEPTION_METRIC_NAMES", fsapio_core::metrics::perception::PERCEPTION_METRIC_NAMES.to_vec())?;
    m.add("DEFAULT_MAX_RECORDING_BYTES", fsapio_core::simulation::recording::DEFAULT_MAX_RECORDING_BYTES)?;
    m.add("RECORDED_ARRAYS", RecordedArrays::NAMES.to_vec())?;
    m.add_class::<PySimulation>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(recording_bytes, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)
}
