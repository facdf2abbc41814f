//! Binding of `fsapio_core::scenario`: the native `Scenario` class (wrapped by
//! `fsapio.Scenario`), its parameters by dotted name and the scenario files.

pub(crate) mod file;
pub(crate) mod parameters;

use crate::arrays::vectors;
use crate::errors::to_py;
use fsapio_core::scenario::Scenario;
use fsapio_core::world::guidance::Group;
use fsapio_core::world::obstacles::Cylinder;
use fsapio_core::Vector;
use numpy::{PyArray1, PyArray2, PyReadonlyArrayDyn};
use pyo3::prelude::*;

/// A scenario (see `fsapio.Scenario`).
#[pyclass(name = "Scenario", module = "fsapio._fsapio", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct PyScenario {
    pub(crate) inner: Scenario,
}

/// A parameter's value from Python: a number (`set_parameter`) or the name of a
/// named choice's value (`set_choice`).
#[derive(FromPyObject)]
pub(crate) enum ParameterValue {
    /// A named choice's value (`"apf.field"`: `"paper"`, …).
    Choice(String),
    /// A number.
    Number(f64),
}

/// Applies (dotted name, value) pairs in order: strings to the named choices, numbers to
/// the numeric parameters.
fn apply(scenario: &mut Scenario, parameters: Vec<(String, ParameterValue)>) -> PyResult<()> {
    for (key, value) in parameters {
        match value {
            ParameterValue::Choice(text) => scenario.set_choice(&key, &text),
            ParameterValue::Number(x) => scenario.set_parameter(&key, x),
        }
        .map_err(to_py)?;
    }
    Ok(())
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

/// A built-in scenario from its fallible builder (arguments checked, then validated).
fn wrapped(built: fsapio_core::Result<Scenario>) -> PyResult<PyScenario> {
    built.map(|inner| PyScenario { inner }).map_err(to_py)
}

#[pymethods]
impl PyScenario {
    #[staticmethod]
    fn paper(seed: u64, perturbation: f64) -> PyResult<Self> {
        wrapped(Scenario::try_paper(seed, perturbation))
    }

    #[staticmethod]
    fn antipodal(n: usize, radius: f64, seed: u64, noise: f64) -> PyResult<Self> {
        wrapped(Scenario::try_antipodal(n, radius, seed, noise))
    }

    #[staticmethod]
    fn crossing(n: usize, seed: u64, perturbation: f64) -> PyResult<Self> {
        wrapped(Scenario::try_crossing(n, seed, perturbation))
    }

    #[staticmethod]
    fn forest(n: usize, n_obstacles: usize, seed: u64) -> PyResult<Self> {
        wrapped(Scenario::try_forest(n, n_obstacles, seed))
    }

    #[staticmethod]
    fn corridor(n: usize, gap: f64, seed: u64, perturbation: f64) -> PyResult<Self> {
        wrapped(Scenario::try_corridor(n, gap, seed, perturbation))
    }

    /// A scenario from its parts: `groups` are (start, goal, cruise_speed, members,
    /// slots) tuples; `parameters` are (dotted name, value) pairs applied in order;
    /// `radii` one body radius per drone (None: `metrics.body_radius`), or empty;
    /// `cooperative` one flag per drone, or empty (every drone cooperates).
    #[staticmethod]
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    #[pyo3(signature = (name, positions, velocities, groups, obstacles, parameters, radii=Vec::new(), cooperative=Vec::new()))]
    fn build(
        name: &str,
        positions: PyReadonlyArrayDyn<'_, f64>,
        velocities: PyReadonlyArrayDyn<'_, f64>,
        groups: Vec<([f64; 3], [f64; 3], f64, Vec<usize>, Vec<[f64; 3]>)>,
        obstacles: Vec<(f64, f64, f64, f64)>,
        parameters: Vec<(String, ParameterValue)>,
        radii: Vec<Option<f64>>,
        cooperative: Vec<bool>,
    ) -> PyResult<Self> {
        let p = vectors("positions", &positions)?;
        let v = vectors("velocities", &velocities)?;
        let groups = groups
            .into_iter()
            .map(|(start, goal, cruise_speed, members, slots)| Group {
                start: Vector::from(start),
                goal: Vector::from(goal),
                cruise_speed,
                members,
                slots: slots.into_iter().map(Vector::from).collect(),
            })
            .collect();
        let obstacles = obstacles
            .into_iter()
            .map(|(center_x, center_y, radius, height)| Cylinder { center_x, center_y, radius, height })
            .collect();
        let mut scenario = Scenario::new(name, p, v, groups, obstacles);
        if radii.iter().any(Option::is_some) {
            scenario.radii = radii;
        }
        if cooperative.iter().any(|&c| !c) {
            scenario.cooperative = cooperative;
        }
        apply(&mut scenario, parameters)?;
        checked(scenario)
    }

    /// A copy with parameters changed by dotted name (a str value sets a named
    /// choice), validated.
    fn with_parameters(&self, parameters: Vec<(String, ParameterValue)>) -> PyResult<Self> {
        let mut scenario = self.inner.clone();
        apply(&mut scenario, parameters)?;
        checked(scenario)
    }

    /// The groups as (start, goal, cruise_speed, members, slots) tuples.
    #[getter]
    #[allow(clippy::type_complexity)]
    fn groups(&self) -> Vec<([f64; 3], [f64; 3], f64, Vec<usize>, Vec<[f64; 3]>)> {
        self.inner
            .groups
            .iter()
            .map(|g| {
                let slots = g.slots.iter().map(|s| [s.x, s.y, s.z]).collect();
                (
                    [g.start.x, g.start.y, g.start.z],
                    [g.goal.x, g.goal.y, g.goal.z],
                    g.cruise_speed,
                    g.members.clone(),
                    slots,
                )
            })
            .collect()
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The names of the columns of the scenario's indicator rows (safety.columns and
    /// whether it has obstacles decide them).
    #[getter]
    fn indicator_names(&self) -> Vec<String> {
        fsapio_core::safety::rows::row_names(&self.inner.safety.indicators, !self.inner.obstacles.is_empty())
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

    /// The body radius of every drone, m (N,): its own, or `metrics.body_radius`.
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.radii())
    }

    /// The radii given per drone (None: the default), empty when none is.
    #[getter]
    fn own_radii(&self) -> Vec<Option<f64>> {
        if self.inner.has_own_radii() {
            self.inner.radii.clone()
        } else {
            Vec::new()
        }
    }

    /// Whether every drone cooperates (N,).
    #[getter]
    fn cooperative<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let n = self.inner.positions.len();
        PyArray1::from_vec(py, (0..n).map(|i| self.inner.is_cooperative(i)).collect())
    }

    /// The flags given per drone, empty when every drone cooperates.
    #[getter]
    fn own_cooperative(&self) -> Vec<bool> {
        self.inner.cooperative.clone()
    }

    /// Cylinders as (center_x, center_y, radius, height) tuples.
    #[getter]
    fn obstacles(&self) -> Vec<(f64, f64, f64, f64)> {
        self.inner.obstacles.iter().map(|c| (c.center_x, c.center_y, c.radius, c.height)).collect()
    }

    /// Final targets of every drone (where it must arrive), m.
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let guidance = fsapio_core::world::guidance::Guidance::new(self.inner.groups.clone());
        rows(py, &guidance.final_targets(self.inner.positions.len()))
    }

    /// Every drone's target position and velocity at time t (s): two (N, 3) arrays.
    fn targets_at<'py>(
        &self,
        py: Python<'py>,
        time: f64,
    ) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>) {
        let n = self.inner.positions.len();
        let guidance = fsapio_core::world::guidance::Guidance::new(self.inner.groups.clone());
        let (mut targets, mut velocities) = (vec![Vector::zeros(); n], vec![Vector::zeros(); n]);
        guidance.targets_at(time, &mut targets, &mut velocities);
        (rows(py, &targets), rows(py, &velocities))
    }

    /// The pairs of drones whose final targets lie closer together than the safety
    /// filter's separation D_s = r_i + r_j + `filter.margin`
    /// (`fsapio_core::filter::unreachable_goals`): (i, j, distance m, D_s m), i < j.
    fn unreachable_goals(&self) -> Vec<(usize, usize, f64, f64)> {
        let n = self.inner.positions.len();
        let guidance = fsapio_core::world::guidance::Guidance::new(self.inner.groups.clone());
        let targets = guidance.final_targets(n);
        fsapio_core::filter::unreachable_goals(&targets, &self.inner.radii(), self.inner.filter.margin)
            .into_iter()
            .map(|c| (c.pair.0, c.pair.1, c.distance, c.separation))
            .collect()
    }

    /// Every parameter as (dotted name, value) pairs (`safety.max_neighbors` 0: no cap).
    fn parameters(&self) -> Vec<(String, f64)> {
        self.inner.parameters().into_iter().map(|(k, v)| (k.to_string(), v)).collect()
    }

    /// Every named choice as (dotted name, value) pairs.
    fn choices(&self) -> Vec<(String, String)> {
        self.inner.choices().into_iter().map(|(k, v)| (k.to_string(), v.to_string())).collect()
    }
}

/// The first pair (i, j, distance, r_i + r_j) whose bodies overlap at the start, or
/// `None`: the start-geometry check of every scenario (`Scenario::validate`), for
/// checks before a scenario exists (`fsapio.Formation`).
#[pyfunction]
fn first_overlap(
    positions: PyReadonlyArrayDyn<'_, f64>,
    radii: PyReadonlyArrayDyn<'_, f64>,
) -> PyResult<Option<(usize, usize, f64, f64)>> {
    let positions = vectors("positions", &positions)?;
    let radii = crate::arrays::vector("radii", &radii)?;
    if radii.len() != positions.len() {
        return Err(pyo3::exceptions::PyValueError::new_err("radii must have one value per position"));
    }
    Ok(fsapio_core::scenario::validate::first_overlap(&positions, &radii)
        .map(|o| (o.i, o.j, o.distance, o.contact)))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(first_overlap, m)?)?;
    file::register(m)?;
    parameters::register(m)?;
    m.add_class::<PyScenario>()
}
