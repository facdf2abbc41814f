//! Binding of `fsapio_core::scenario`: the native `Scenario` class (wrapped by
//! `fsapio.Scenario`).

use crate::arrays::vectors;
use crate::errors::to_py;
use fsapio_core::guidance::Group;
use fsapio_core::obstacles::Cylinder;
use fsapio_core::scenario::Scenario;
use fsapio_core::Vector;
use numpy::{PyArray2, PyReadonlyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A scenario (see `fsapio.Scenario`).
#[pyclass(name = "Scenario", module = "fsapio._fsapio", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct PyScenario {
    pub(crate) inner: Scenario,
}

fn checked(scenario: Scenario) -> PyResult<PyScenario> {
    scenario.validate().map_err(to_py)?;
    Ok(PyScenario { inner: scenario })
}

fn rows<'py>(py: Python<'py>, vectors: &[Vector]) -> Bound<'py, PyArray2<f64>> {
    let data: Vec<Vec<f64>> = vectors.iter().map(|v| vec![v.x, v.y, v.z]).collect();
    if data.is_empty() {
        return numpy::PyArray2::zeros(py, [0, 3], false);
    }
    PyArray2::from_vec2(py, &data).expect("rows of 3")
}

#[pymethods]
impl PyScenario {
    #[staticmethod]
    fn paper(seed: u64, perturbation: f64) -> PyResult<Self> {
        checked(Scenario::paper(seed, perturbation))
    }

    #[staticmethod]
    fn antipodal(n: usize, radius: f64, seed: u64, noise: f64) -> PyResult<Self> {
        if n == 0 {
            return Err(PyValueError::new_err("n must be at least 1; got 0"));
        }
        checked(Scenario::antipodal(n, radius, seed, noise))
    }

    #[staticmethod]
    fn crossing(n: usize, seed: u64, perturbation: f64) -> PyResult<Self> {
        checked(Scenario::crossing(n, seed, perturbation))
    }

    #[staticmethod]
    fn forest(n: usize, n_obstacles: usize, seed: u64) -> PyResult<Self> {
        checked(Scenario::forest(n, n_obstacles, seed))
    }

    #[staticmethod]
    fn corridor(n: usize, gap: f64, seed: u64, perturbation: f64) -> PyResult<Self> {
        checked(Scenario::corridor(n, gap, seed, perturbation))
    }

    /// Individual goals: each drone's carrot flies from its start to its goal.
    #[staticmethod]
    fn from_goals(
        positions: PyReadonlyArrayDyn<'_, f64>,
        velocities: PyReadonlyArrayDyn<'_, f64>,
        goals: PyReadonlyArrayDyn<'_, f64>,
        obstacles: Vec<(f64, f64, f64, f64)>,
        cruise_speed: f64,
    ) -> PyResult<Self> {
        let p = vectors("positions", &positions)?;
        let v = vectors("velocities", &velocities)?;
        let g = vectors("goals", &goals)?;
        if g.len() != p.len() {
            return Err(PyValueError::new_err(format!(
                "goals has shape ({}, 3); expected ({}, 3) to match positions",
                g.len(),
                p.len()
            )));
        }
        let groups = p
            .iter()
            .zip(&g)
            .enumerate()
            .map(|(i, (start, goal))| Group {
                start: *start,
                goal: *goal,
                cruise_speed,
                members: vec![i],
                slots: vec![Vector::zeros()],
            })
            .collect();
        let obstacles = obstacles
            .into_iter()
            .map(|(center_x, center_y, radius, height)| Cylinder { center_x, center_y, radius, height })
            .collect();
        checked(Scenario::new("custom", p, v, groups, obstacles))
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    #[getter]
    fn n_drones(&self) -> usize {
        self.inner.positions.len()
    }

    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.inner.positions)
    }

    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows(py, &self.inner.velocities)
    }

    /// Cylinders as (center_x, center_y, radius, height) tuples.
    #[getter]
    fn obstacles(&self) -> Vec<(f64, f64, f64, f64)> {
        self.inner.obstacles.iter().map(|c| (c.center_x, c.center_y, c.radius, c.height)).collect()
    }

    /// Final targets of every drone (where it must arrive), m.
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let guidance = fsapio_core::guidance::Guidance::new(self.inner.groups.clone());
        rows(py, &guidance.final_targets(self.inner.positions.len()))
    }

    /// The scalar parameters by section.
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner;
        let out = PyDict::new(py);
        let sim = PyDict::new(py);
        sim.set_item("dt", s.sim.dt)?;
        sim.set_item("duration", s.sim.duration)?;
        sim.set_item("v_max", s.sim.v_max)?;
        sim.set_item("a_max", s.sim.a_max)?;
        out.set_item("sim", sim)?;
        let safety = PyDict::new(py);
        let ind = s.safety.indicators;
        safety.set_item("perception_radius", ind.perception_radius)?;
        safety.set_item("tau", ind.tau)?;
        safety.set_item("k_r", ind.k_r)?;
        safety.set_item("d0", ind.d0)?;
        safety.set_item("max_neighbors", ind.max_neighbors)?;
        safety.set_item("theta1", s.safety.theta1)?;
        safety.set_item("theta2", s.safety.theta2)?;
        safety.set_item("variance_threshold", s.safety.variance_threshold)?;
        out.set_item("safety", safety)?;
        let apf = PyDict::new(py);
        let a = s.apf;
        for (k, v) in [
            ("k_a", a.k_a),
            ("k_r", a.k_r),
            ("d0", a.d0),
            ("d0_drone", a.d0_drone),
            ("attraction_length", a.attraction_length),
            ("k_v", a.k_v),
            ("swirl", a.swirl),
            ("alpha", a.alpha),
            ("beta", a.beta),
        ] {
            apf.set_item(k, v)?;
        }
        out.set_item("apf", apf)?;
        let metrics = PyDict::new(py);
        let m = s.metrics;
        metrics.set_item("body_radius", m.body_radius)?;
        metrics.set_item("conflict_distance", m.conflict_distance)?;
        metrics.set_item("obstacle_conflict_distance", m.obstacle_conflict_distance)?;
        metrics.set_item("arrival_tolerance", m.arrival_tolerance)?;
        out.set_item("metrics", metrics)?;
        Ok(out)
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()
}
