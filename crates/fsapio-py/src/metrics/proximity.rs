//! Binding of `fsapio_core::metrics::proximity`, served to `fsapio.figures.proximity`:
//! separations, clearances and the collision and conflict entries of recorded runs.

use crate::arrays::{frames, vector, vectors};
use crate::errors::ShapeError;
use crate::runtime::run_released;
use fsapio_core::metrics::contacts::ContactRule;
use fsapio_core::metrics::proximity::{self, Entry, Frames};
use fsapio_core::{Obstacle, ObstacleField, Vector};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn};
use pyo3::prelude::*;

/// The cylinders `(center_x, center_y, radius, height)` as an obstacle field.
fn field(cylinders: &[(f64, f64, f64, f64)]) -> fsapio_core::Result<ObstacleField> {
    let obstacles = cylinders
        .iter()
        .map(|&(x, y, r, h)| Obstacle::cylinder(x, y, r, h))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ObstacleField::new(obstacles))
}

/// Columns of one kind of entries: step, drone, other (drone or obstacle index),
/// with_obstacle, distance.
type EntryColumns<'py> = (
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<f64>>,
);

fn entry_columns<'py>(py: Python<'py>, entries: &[Entry], n: usize) -> EntryColumns<'py> {
    let column = |f: &dyn Fn(&Entry) -> i64| PyArray1::from_iter(py, entries.iter().map(f));
    (
        column(&|e| e.step as i64),
        column(&|e| e.contact.pair.0 as i64),
        column(&|e| {
            let other = e.contact.pair.1;
            (if other >= n { other - n } else { other }) as i64
        }),
        PyArray1::from_iter(py, entries.iter().map(|e| e.contact.pair.1 >= n)),
        PyArray1::from_iter(py, entries.iter().map(|e| e.contact.distance)),
    )
}

/// The collision and conflict entries of a recorded run: `(collisions, conflicts)`,
/// each `(step, drone, other, with_obstacle, distance)` sorted by (step, pair).
#[pyfunction]
#[pyo3(signature = (positions, radii, cylinders, *, conflict_distance, obstacle_conflict_distance))]
fn contact_entries<'py>(
    py: Python<'py>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    radii: PyReadonlyArrayDyn<'py, f64>,
    cylinders: Vec<(f64, f64, f64, f64)>,
    conflict_distance: f64,
    obstacle_conflict_distance: f64,
) -> PyResult<(EntryColumns<'py>, EntryColumns<'py>)> {
    let (points, steps, n) = frames("positions", &positions)?;
    let radii = vector("radii", &radii)?;
    if radii.len() != n {
        return Err(ShapeError::new_err(format!(
            "radii has shape ({},); expected ({n},), one per drone",
            radii.len()
        )));
    }
    let entries = run_released(
        py,
        || format!("contact_entries(T = {steps}, N = {n}, {} cylinders)", cylinders.len()),
        || {
            let frames = Frames::new(&points, steps, n)?;
            let rule = ContactRule { radii: &radii, conflict_distance, obstacle_conflict_distance };
            proximity::contact_entries(&frames, &field(&cylinders)?, &rule)
        },
    )?;
    Ok((entry_columns(py, &entries.collisions, n), entry_columns(py, &entries.conflicts, n)))
}

/// Every drone pair closer than `distance` (m) at every step: `(step, i, j,
/// separation)`, i < j, sorted by (step, i, j).
#[pyfunction]
#[pyo3(signature = (positions, distance))]
#[allow(clippy::type_complexity)]
fn close_pairs<'py>(
    py: Python<'py>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    distance: f64,
) -> PyResult<(
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let (points, steps, n) = frames("positions", &positions)?;
    let pairs = run_released(
        py,
        || format!("close_pairs(T = {steps}, N = {n}, distance = {distance})"),
        || proximity::close_pairs(&Frames::new(&points, steps, n)?, distance),
    )?;
    Ok((
        PyArray1::from_iter(py, pairs.iter().map(|p| p.step as i64)),
        PyArray1::from_iter(py, pairs.iter().map(|p| p.i as i64)),
        PyArray1::from_iter(py, pairs.iter().map(|p| p.j as i64)),
        PyArray1::from_iter(py, pairs.iter().map(|p| p.separation)),
    ))
}

/// The smallest drone–drone separation at every step, m (inf with fewer than two drones).
#[pyfunction]
fn min_separation_per_step<'py>(
    py: Python<'py>,
    positions: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (points, steps, n) = frames("positions", &positions)?;
    let best = run_released(
        py,
        || format!("min_separation_per_step(T = {steps}, N = {n})"),
        || Ok(proximity::min_separation_per_step(&Frames::new(&points, steps, n)?)),
    )?;
    Ok(PyArray1::from_vec(py, best))
}

/// The smallest drone–cylinder clearance at every step, m (inf without drones or cylinders).
#[pyfunction]
fn min_clearance_per_step<'py>(
    py: Python<'py>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    cylinders: Vec<(f64, f64, f64, f64)>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (points, steps, n) = frames("positions", &positions)?;
    let best = run_released(
        py,
        || format!("min_clearance_per_step(T = {steps}, N = {n}, {} cylinders)", cylinders.len()),
        || Ok(proximity::min_clearance_per_step(&Frames::new(&points, steps, n)?, &field(&cylinders)?)),
    )?;
    Ok(PyArray1::from_vec(py, best))
}

/// The signed clearance (m) of every point (M, 3) to every cylinder: (M, K).
#[pyfunction]
fn cylinder_clearance<'py>(
    py: Python<'py>,
    points: PyReadonlyArrayDyn<'py, f64>,
    cylinders: Vec<(f64, f64, f64, f64)>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let points: Vec<Vector> = vectors("points", &points)?;
    let (m, k) = (points.len(), cylinders.len());
    let values = run_released(
        py,
        || format!("cylinder_clearance(M = {m}, {k} cylinders)"),
        || proximity::clearances(&points, &field(&cylinders)?),
    )?;
    PyArray1::from_vec(py, values).reshape([m, k])
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(contact_entries, m)?)?;
    m.add_function(wrap_pyfunction!(close_pairs, m)?)?;
    m.add_function(wrap_pyfunction!(min_separation_per_step, m)?)?;
    m.add_function(wrap_pyfunction!(min_clearance_per_step, m)?)?;
    m.add_function(wrap_pyfunction!(cylinder_clearance, m)?)
}
