//! Binding of `fsapio_core::simulation::frame`: danger labels, the test of a frame
//! (docs/method.md §2a), and calibrating a frame (the scenario's own, or on given
//! flights).

use crate::runtime::{run_interruptible, run_interruptible_reporting, run_released, Progress};
use crate::safety::model::PySafetyModel;
use crate::scenario::PyScenario;
use fsapio_core::safety::score_scale::Calibration;
use fsapio_core::simulation::frame::assess::assess_frame as assess;
use fsapio_core::simulation::frame::calibrate::{
    calibrate as calibrate_frame, calibrate_on as calibrate_on_flights, calibration_steps,
};
use fsapio_core::simulation::frame::danger::{self, DangerEvent};
use fsapio_core::simulation::frame::general::{self, default_frame as frame_by_default, default_frame_steps};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Danger labels (T, N) bool of a recorded trajectory.
#[pyfunction]
#[pyo3(signature = (scenario, times, positions, event="in-conflict", horizon=danger::DANGER_HORIZON))]
fn danger_labels<'py>(
    py: Python<'py>,
    scenario: &PyScenario,
    times: PyReadonlyArrayDyn<'py, f64>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    event: &str,
    horizon: f64,
) -> PyResult<Bound<'py, PyArray2<bool>>> {
    let event = match event {
        "in-conflict" => DangerEvent::InConflict,
        "entry" => DangerEvent::Entry,
        other => {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "event: unknown danger event {other:?}; the events are in-conflict, entry"
            )))
        }
    };
    let times = crate::arrays::vector("times", &times)?;
    let p = crate::simulation::engine::snapshots("positions", &positions, times.len())?;
    let n = scenario.inner.positions.len();
    let s = scenario.inner.clone();
    let labels = run_released(
        py,
        || format!("danger_labels({} steps)", times.len()),
        || danger::danger_labels(&s, &times, &p, event, horizon),
    )?;
    let t = times.len();
    Ok(Array2::from_shape_vec((t, n), labels).expect("T × N labels").into_pyarray(py))
}

/// The test of docs/method.md §2a of a frame on plain-APF flights of the scenarios: a dict.
#[pyfunction]
fn assess_frame<'py>(
    py: Python<'py>,
    scenarios: Vec<PyScenario>,
    safety_model: &PySafetyModel,
) -> PyResult<Bound<'py, PyDict>> {
    let scenarios: Vec<_> = scenarios.into_iter().map(|s| s.inner).collect();
    let model = safety_model.inner.clone();
    let a = run_interruptible(
        py,
        || format!("assess_frame({} flights)", scenarios.len()),
        |watch| assess(&scenarios, &model, &watch),
    )?;
    let out = PyDict::new(py);
    out.set_item("auc", a.auc)?;
    out.set_item("recall", a.recall())?;
    out.set_item("precision", a.precision())?;
    out.set_item("share", a.share())?;
    out.set_item("danger_safe", a.danger_safe())?;
    out.set_item("drone_steps", a.drone_steps)?;
    out.set_item("danger_steps", a.danger_steps)?;
    out.set_item("high_risk_steps", a.high_risk_steps)?;
    out.set_item("passes", a.passes())?;
    Ok(out)
}

/// The scenario's frozen frame, calibrated as its `safety.calibration` says;
/// `progress(done, total)` is called as the calibration's steps go.
#[pyfunction]
#[pyo3(signature = (scenario, progress=None))]
fn calibrate(py: Python<'_>, scenario: &PyScenario, progress: Option<Py<PyAny>>) -> PyResult<PySafetyModel> {
    let scenario = scenario.inner.clone();
    let progress = progress.map(|report| Progress { report, total: calibration_steps(&scenario) });
    let inner = run_interruptible_reporting(
        py,
        || format!("calibrate({:?})", scenario.name),
        progress.as_ref(),
        |watch| calibrate_frame(&scenario, &watch),
    )?;
    Ok(PySafetyModel { inner })
}

/// The frame a run of the scenario uses without one: the general frame when it fits
/// (`safety.frame`), else the scenario's calibration (`progress(done, total)` as the
/// calibration's steps go).
#[pyfunction]
#[pyo3(signature = (scenario, progress=None))]
fn default_frame(
    py: Python<'_>,
    scenario: &PyScenario,
    progress: Option<Py<PyAny>>,
) -> PyResult<PySafetyModel> {
    let scenario = scenario.inner.clone();
    let total = default_frame_steps(&scenario);
    let progress = progress.filter(|_| total > 0).map(|report| Progress { report, total });
    let inner = run_interruptible_reporting(
        py,
        || format!("default_frame({:?})", scenario.name),
        progress.as_ref(),
        |watch| frame_by_default(&scenario, &watch),
    )?;
    Ok(PySafetyModel { inner })
}

/// The shipped general frame for the scenario's rows, or None when it does not fit
/// (another layout, or a parameter the frames' meaning rests on changed).
#[pyfunction]
fn general_frame(scenario: &PyScenario) -> PyResult<Option<PySafetyModel>> {
    Ok(general::general_frame(&scenario.inner)
        .map_err(crate::errors::to_py)?
        .map(|inner| PySafetyModel { inner }))
}

/// The first parameter that keeps the general frame from the scenario, as (name,
/// fitted value, scenario's value), or None.
#[pyfunction]
fn general_frame_mismatch(scenario: &PyScenario) -> PyResult<Option<(String, String, String)>> {
    Ok(general::GeneralFrames::shipped().map_err(crate::errors::to_py)?.mismatch(&scenario.inner))
}

/// Calibrates a frame on plain-APF flights of the given scenarios.
#[pyfunction]
fn calibrate_on(py: Python<'_>, scenarios: Vec<PyScenario>, calibration: &str) -> PyResult<PySafetyModel> {
    let calibration: Calibration = calibration.parse().map_err(crate::errors::to_py)?;
    let scenarios: Vec<_> = scenarios.into_iter().map(|s| s.inner).collect();
    let inner = run_interruptible(
        py,
        || format!("calibrate_on({} flights)", scenarios.len()),
        |watch| calibrate_on_flights(&scenarios, calibration, &watch),
    )?;
    Ok(PySafetyModel { inner })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CALIBRATION_NAMES", Calibration::NAMES.to_vec())?;
    m.add("DANGER_HORIZON", danger::DANGER_HORIZON)?;
    m.add_function(wrap_pyfunction!(danger_labels, m)?)?;
    m.add_function(wrap_pyfunction!(assess_frame, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate_on, m)?)?;
    m.add_function(wrap_pyfunction!(default_frame, m)?)?;
    m.add_function(wrap_pyfunction!(general_frame, m)?)?;
    m.add_function(wrap_pyfunction!(general_frame_mismatch, m)?)?;
    m.add("GENERAL_FRAMES_JSON", general::GENERAL_FRAMES_JSON)?;
    Ok(())
}
