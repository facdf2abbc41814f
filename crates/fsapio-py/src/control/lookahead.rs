//! Binding of `fsapio_core::control::lookahead` and `fsapio_core::control::refined::optimise_direction`
//! on one snapshot: `lookahead_cost` and `optimise_direction`, wrapped by
//! `fsapio.lookahead_cost` and `fsapio.optimise_direction`.
//!
//! Both build a [`Snapshot`] (neighbour lists, current scores in the given frame) and
//! run with the GIL released.

use crate::arrays::{shape_text, vectors};
use crate::errors::to_py;
use crate::runtime::run_released;
use crate::safety::model::PySafetyModel;
use fsapio_core::control::controller::Limits;
use fsapio_core::control::lookahead::CostKind;
use fsapio_core::control::refined::{Optimiser, OptimiserParams};
use fsapio_core::control::snapshot::Snapshot;
use fsapio_core::safety::closest_approach::ColumnSet;
use fsapio_core::safety::rows::row_width;
use fsapio_core::{IndicatorParams, Obstacle, ObstacleField, PioVariant, Vector};
use numpy::{PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// (fused acceleration, u_best, best cost, APF cost, nfev).
type NativeRefinement<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, f64, f64, usize);

/// A (3,) float64 array as a vector.
fn vector3(name: &str, array: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<Vector> {
    if array.shape() != [3] {
        return Err(PyValueError::new_err(format!(
            "{name} has shape {}; expected (3,)",
            shape_text(array.shape())
        )));
    }
    let a = array.as_array();
    Ok(Vector::new(a[0], a[1], a[2]))
}

/// The snapshot's inputs, converted with the GIL held (validated later, released).
struct Inputs {
    positions: Vec<Vector>,
    velocities: Vec<Vector>,
    acceleration: Vector,
    obstacles: Vec<(f64, f64, f64, f64)>,
    params: IndicatorParams,
    limits: Limits,
}

impl Inputs {
    fn snapshot(
        self,
        model: fsapio_core::safety::model::SafetyModel,
    ) -> fsapio_core::Result<(Snapshot, Vector)> {
        let obstacles = self
            .obstacles
            .iter()
            .map(|&(x, y, r, h)| Obstacle::cylinder(x, y, r, h))
            .collect::<fsapio_core::Result<Vec<_>>>()?;
        // The frame's width says whether its rows end with the closest-approach columns.
        let has_obstacles = !obstacles.is_empty();
        let approach = IndicatorParams { columns: ColumnSet::ClosestApproach, ..self.params };
        let columns = if model.n_features == row_width(&approach, has_obstacles) {
            ColumnSet::ClosestApproach
        } else {
            ColumnSet::Paper
        };
        let snapshot = Snapshot::new(
            self.positions,
            self.velocities,
            ObstacleField::new(obstacles),
            model,
            IndicatorParams { columns, ..self.params },
            self.limits,
        )?;
        Ok((snapshot, self.acceleration))
    }
}

#[allow(clippy::too_many_arguments)]
fn inputs(
    positions: &PyReadonlyArrayDyn<'_, f64>,
    velocities: &PyReadonlyArrayDyn<'_, f64>,
    acceleration: &PyReadonlyArrayDyn<'_, f64>,
    perception_radius: f64,
    tau: f64,
    k_r: f64,
    d0: f64,
    v_max: f64,
    a_max: f64,
    obstacles: Vec<(f64, f64, f64, f64)>,
) -> PyResult<Inputs> {
    Ok(Inputs {
        positions: vectors("positions", positions)?,
        velocities: vectors("velocities", velocities)?,
        acceleration: vector3("acceleration", acceleration)?,
        obstacles,
        params: IndicatorParams {
            perception_radius,
            tau,
            k_r,
            d0,
            max_neighbors: None,
            ..IndicatorParams::default()
        },
        limits: Limits { v_max, a_max, planar: false },
    })
}

/// f_i(a) of drone `index` (see `fsapio.lookahead_cost`).
#[pyfunction]
#[pyo3(signature = (
    positions, velocities, index, acceleration, safety_model, *, perception_radius, tau, k_r, d0,
    horizon, v_max, a_max, obstacles
))]
#[allow(clippy::too_many_arguments)]
fn lookahead_cost(
    py: Python<'_>,
    positions: PyReadonlyArrayDyn<'_, f64>,
    velocities: PyReadonlyArrayDyn<'_, f64>,
    index: usize,
    acceleration: PyReadonlyArrayDyn<'_, f64>,
    safety_model: &PySafetyModel,
    perception_radius: f64,
    tau: f64,
    k_r: f64,
    d0: f64,
    horizon: f64,
    v_max: f64,
    a_max: f64,
    obstacles: Vec<(f64, f64, f64, f64)>,
) -> PyResult<f64> {
    let inputs = inputs(
        &positions,
        &velocities,
        &acceleration,
        perception_radius,
        tau,
        k_r,
        d0,
        v_max,
        a_max,
        obstacles,
    )?;
    let n = inputs.positions.len();
    let model = safety_model.inner.clone();
    run_released(
        py,
        || format!("lookahead_cost(N = {n}, index = {index}, horizon = {horizon})"),
        || {
            let (snapshot, a) = inputs.snapshot(model)?;
            snapshot.lookahead_cost(index, a, horizon)
        },
    )
}

/// One PIO refinement of drone `index`'s direction (see `fsapio.optimise_direction`).
#[pyfunction]
#[pyo3(signature = (
    positions, velocities, index, acceleration, safety_model, *, perception_radius, tau, k_r, d0,
    horizon, v_max, a_max, variant, seed, obstacles
))]
#[allow(clippy::too_many_arguments)]
fn optimise_direction<'py>(
    py: Python<'py>,
    positions: PyReadonlyArrayDyn<'py, f64>,
    velocities: PyReadonlyArrayDyn<'py, f64>,
    index: usize,
    acceleration: PyReadonlyArrayDyn<'py, f64>,
    safety_model: &PySafetyModel,
    perception_radius: f64,
    tau: f64,
    k_r: f64,
    d0: f64,
    horizon: f64,
    v_max: f64,
    a_max: f64,
    variant: &str,
    seed: u64,
    obstacles: Vec<(f64, f64, f64, f64)>,
) -> PyResult<NativeRefinement<'py>> {
    let variant: PioVariant = variant.parse().map_err(to_py)?;
    // The controllers' optimiser: OptimiserParams' defaults (the paper's Table 2).
    let optimiser = Optimiser::Pio(OptimiserParams::default().pio(variant));
    let inputs = inputs(
        &positions,
        &velocities,
        &acceleration,
        perception_radius,
        tau,
        k_r,
        d0,
        v_max,
        a_max,
        obstacles,
    )?;
    let n = inputs.positions.len();
    let model = safety_model.inner.clone();
    let refinement = run_released(
        py,
        || format!("optimise_direction(N = {n}, index = {index}, seed = {seed})"),
        || {
            let (snapshot, a) = inputs.snapshot(model)?;
            // The paper's score cost has no collision term: T_c = H changes nothing.
            snapshot.optimise_direction(
                index,
                a,
                &optimiser,
                (horizon, horizon),
                (CostKind::Score, 0.0),
                seed,
            )
        },
    )?;
    Ok((
        PyArray1::from_slice(py, refinement.acceleration.as_slice()),
        PyArray1::from_slice(py, refinement.direction.as_slice()),
        refinement.best_cost,
        refinement.apf_cost,
        refinement.nfev,
    ))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(lookahead_cost, m)?)?;
    m.add_function(wrap_pyfunction!(optimise_direction, m)?)
}
