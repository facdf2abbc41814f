//! Binding of `fsapio_core::simulation::worlds` (and the observation layout): the
//! native `Worlds` class behind `fsapio.envs`, and `EnvInUseError`.
//!
//! A `Worlds` is used by one thread at a time: a call made while another thread's call
//! runs (the GIL is released during steps) raises `EnvInUseError` instead of PyO3's
//! bare "Already borrowed". A step is all or nothing: an error leaves every world as
//! it was, and `undo_step` takes the last step back (the environments use it when
//! Ctrl-C comes during a step, see `fsapio.envs._calls`).

use crate::errors::{to_py, FsapioError, ShapeError};
use crate::runtime::run_released;
use crate::safety::model::PySafetyModel;
use crate::scenario::PyScenario;
use fsapio_core::simulation::observation::ObservationLayout;
use fsapio_core::simulation::run::controller as controller_named;
use fsapio_core::simulation::state::SimulationState;
use fsapio_core::simulation::worlds::{DroneSignals, World, WorldOptions, WorldReset, Worlds};
use fsapio_core::FsapioError as CoreError;
use fsapio_core::Vector;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray3, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// `fsapio.envs.EnvInUseError`, created at registration (a subclass of both
/// `fsapio.FsapioError` and `RuntimeError`, which `create_exception!` cannot make).
static ENV_IN_USE_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

/// The docstring of `EnvInUseError`.
const ENV_IN_USE_DOC: &str = "A call on a fsapio environment (or its native Worlds) while another \
thread's call on it runs: an environment is not thread-safe; give each thread its own. \
A fsapio.FsapioError and a RuntimeError.";

/// An `EnvInUseError` saying that `call` found the worlds in use.
pub(crate) fn env_in_use(py: Python<'_>, call: &str) -> PyErr {
    let message = format!(
        "{call}: this environment is in use by another thread's call; an environment is not \
thread-safe (give each thread its own)"
    );
    match ENV_IN_USE_ERROR.get(py) {
        Some(class) => PyErr::from_type(class.bind(py).clone(), message),
        None => PyRuntimeError::new_err(message),
    }
}

/// Many worlds of one scenario family (see `fsapio.envs`).
#[pyclass(name = "Worlds", module = "fsapio._fsapio")]
pub(crate) struct PyWorlds {
    inner: Worlds,
    /// How to take every world back to before the last step, for
    /// [`PyWorlds::undo_step`].
    before_step: Option<Vec<Before>>,
}

/// How to take one world back to where it was before a step.
enum Before {
    /// Its simulation state, observations and signals (it stepped): a few vectors,
    /// where a clone of the whole world (scenario, frame, assessment) cost as much as
    /// the step itself for small worlds.
    State(Box<(SimulationState, Vec<f32>, DroneSignals)>),
    /// The whole world (it was reset, which replaces it).
    World(Box<World>),
}

impl Before {
    fn state_of(world: &World) -> Self {
        Before::State(Box::new((world.sim.state(), world.observations.clone(), world.signals.clone())))
    }

    /// `world` put back. Restoring a state assesses it again: from there the world
    /// steps bit for bit as it would have (`Simulation::restore_state`).
    fn restore(self, world: &mut World) -> Result<(), CoreError> {
        match self {
            Before::World(old) => *world = *old,
            Before::State(saved) => {
                let (state, observations, signals) = *saved;
                world.sim.restore_state(&state)?;
                world.observations = observations;
                world.signals = signals;
            }
        }
        Ok(())
    }
}

/// Every world put back to `before`.
fn restore_all(worlds: &mut [World], before: Vec<Before>) -> Result<(), CoreError> {
    worlds.iter_mut().zip(before).try_for_each(|(world, before)| before.restore(world))
}

/// `slf` borrowed mutably, or `EnvInUseError` naming `call`.
fn exclusive<'py>(slf: &Bound<'py, PyWorlds>, call: &str) -> PyResult<PyRefMut<'py, PyWorlds>> {
    slf.try_borrow_mut().map_err(|_| env_in_use(slf.py(), call))
}

/// `slf` borrowed, or `EnvInUseError` naming `call`.
fn shared<'py>(slf: &Bound<'py, PyWorlds>, call: &str) -> PyResult<PyRef<'py, PyWorlds>> {
    slf.try_borrow().map_err(|_| env_in_use(slf.py(), call))
}

/// (index, scenario, seed) triples as core resets.
fn core_resets(resets: Vec<(usize, PyScenario, u64)>) -> Vec<WorldReset> {
    resets
        .into_iter()
        .map(|(index, scenario, seed)| WorldReset { index, scenario: scenario.inner, seed })
        .collect()
}

#[pymethods]
impl PyWorlds {
    /// World w starts at `scenarios[w]` with seed `seeds[w]`; the controller is built
    /// from the first scenario's parameters; `k` neighbours are observed.
    #[new]
    #[pyo3(signature = (scenarios, seeds, controller, safety_model, k, residual, shield))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenarios: Vec<PyScenario>,
        seeds: Vec<u64>,
        controller: &str,
        safety_model: PySafetyModel,
        k: usize,
        residual: bool,
        shield: bool,
    ) -> PyResult<Self> {
        let scenarios: Vec<_> = scenarios.into_iter().map(|s| s.inner).collect();
        let first = scenarios.first().ok_or_else(|| {
            crate::errors::InvalidArgumentError::new_err("scenarios: expected at least one world")
        })?;
        let controller = controller_named(controller, first).map_err(to_py)?;
        let m = safety_model.inner.n_features;
        let options = WorldOptions { layout: ObservationLayout { k, m }, residual, shield };
        let model = safety_model.inner;
        let inner = run_released(
            py,
            || format!("Worlds({} worlds)", scenarios.len()),
            || Worlds::new(&scenarios, &seeds, controller, model, options),
        )?;
        Ok(Self { inner, before_step: None })
    }

    /// Resets the worlds named by (index, scenario, seed) triples (an error changes
    /// nothing). A later `undo_step` takes it back with the step before it.
    fn reset(slf: &Bound<'_, Self>, worlds: Vec<(usize, PyScenario, u64)>) -> PyResult<()> {
        let mut this = exclusive(slf, "reset")?;
        let this = &mut *this;
        let resets = core_resets(worlds);
        let (inner, before_step) = (&mut this.inner, &mut this.before_step);
        run_released(
            slf.py(),
            || format!("Worlds.reset({} worlds)", resets.len()),
            || {
                // The undo of the step before must now put back whole worlds for these.
                if let Some(before) = before_step.as_mut() {
                    let count = inner.worlds.len();
                    for reset in resets.iter().filter(|r| r.index < count) {
                        let entry = &mut before[reset.index];
                        if matches!(entry, Before::State(_)) {
                            let world = Box::new(inner.worlds[reset.index].clone());
                            let saved = std::mem::replace(entry, Before::World(world));
                            if let Before::World(old) = entry {
                                saved.restore(old)?;
                            }
                        }
                    }
                }
                inner.reset(&resets)
            },
        )
    }

    /// Steps every world with `actions` (W, N, 3) for the drones `controlled` (W, N)
    /// marks; the worlds of `resets` are reset instead. The GIL is released. All or
    /// nothing: after an error every world is as before the call; after success
    /// `undo_step()` restores that state.
    fn step(
        slf: &Bound<'_, Self>,
        actions: PyReadonlyArrayDyn<'_, f64>,
        controlled: PyReadonlyArrayDyn<'_, bool>,
        resets: Vec<(usize, PyScenario, u64)>,
    ) -> PyResult<()> {
        let py = slf.py();
        let mut this = exclusive(slf, "step")?;
        let this = &mut *this;
        let (w, n) = (this.inner.worlds.len(), this.inner.n);
        if actions.shape() != [w, n, 3] {
            return Err(ShapeError::new_err(format!(
                "actions has shape {}; expected ({w}, {n}, 3): one acceleration row per drone of each world",
                crate::arrays::shape_text(actions.shape())
            )));
        }
        if controlled.shape() != [w, n] {
            return Err(ShapeError::new_err(format!(
                "controlled has shape {}; expected ({w}, {n})",
                crate::arrays::shape_text(controlled.shape())
            )));
        }
        let view = actions.as_array();
        let rows: Vec<Vector> = view.rows().into_iter().map(|r| Vector::new(r[0], r[1], r[2])).collect();
        let controlled: Vec<bool> = controlled.as_array().iter().copied().collect();
        let resets = core_resets(resets);
        let inner = &mut this.inner;
        let before = run_released(
            py,
            || format!("Worlds.step({w} worlds of {n} drones)"),
            || {
                let count = inner.worlds.len();
                let mut replaced = vec![false; count];
                for reset in resets.iter().filter(|r| r.index < count) {
                    replaced[reset.index] = true;
                }
                let before: Vec<Before> = inner
                    .worlds
                    .iter()
                    .zip(&replaced)
                    .map(|(world, &replaced)| {
                        if replaced {
                            Before::World(Box::new(world.clone()))
                        } else {
                            Before::state_of(world)
                        }
                    })
                    .collect();
                match inner.step(&rows, &controlled, &resets) {
                    Ok(()) => Ok(before),
                    Err(error) => {
                        restore_all(&mut inner.worlds, before)?;
                        Err(error)
                    }
                }
            },
        );
        // Cleared first: after an error there is no step to take back (and after a
        // panic, caught as an InternalError, the worlds are not known to be consistent).
        this.before_step = None;
        this.before_step = Some(before?);
        Ok(())
    }

    /// Takes the last `step` back, with any `reset` made since: every world as it was
    /// before that step (once; an `InvalidArgumentError` when there is no step to take
    /// back).
    fn undo_step(slf: &Bound<'_, Self>) -> PyResult<()> {
        let mut this = exclusive(slf, "undo_step")?;
        let this = &mut *this;
        let before = this
            .before_step
            .take()
            .ok_or_else(|| crate::errors::InvalidArgumentError::new_err("undo_step: no step to take back"))?;
        let inner = &mut this.inner;
        run_released(slf.py(), || "Worlds.undo_step()".to_string(), || restore_all(&mut inner.worlds, before))
    }

    /// The observations, (W, N, D) float32.
    fn observations<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let this = shared(slf, "observations")?;
        let inner = &this.inner;
        let d = inner.options.layout.width();
        let data: Vec<f32> = inner.worlds.iter().flat_map(|w| w.observations.iter().copied()).collect();
        Ok(Array3::from_shape_vec((inner.worlds.len(), inner.n, d), data)
            .expect("W × N × D")
            .into_pyarray(slf.py()))
    }

    /// The drones' positions, (W, N, 3) float64, m.
    fn positions<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let this = shared(slf, "positions")?;
        let inner = &this.inner;
        let data: Vec<f64> = inner
            .worlds
            .iter()
            .flat_map(|w| w.sim.positions().iter().flat_map(|p| [p.x, p.y, p.z]))
            .collect();
        Ok(Array3::from_shape_vec((inner.worlds.len(), inner.n, 3), data)
            .expect("W × N × 3")
            .into_pyarray(slf.py()))
    }

    /// The last step's per-drone signals as (W, N) arrays, and per world `step_index`
    /// and `total_steps` (W,).
    fn signals<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyDict>> {
        let py = slf.py();
        let this = shared(slf, "signals")?;
        let (w, n) = (this.inner.worlds.len(), this.inner.n);
        let out = PyDict::new(py);
        let worlds = &this.inner.worlds;
        let floats = |pick: fn(&fsapio_core::simulation::worlds::DroneSignals) -> &Vec<f64>| {
            let data: Vec<f64> = worlds.iter().flat_map(|x| pick(&x.signals).iter().copied()).collect();
            Array2::from_shape_vec((w, n), data).expect("W × N")
        };
        let flags = |pick: fn(&fsapio_core::simulation::worlds::DroneSignals) -> &Vec<bool>| {
            let data: Vec<bool> = worlds.iter().flat_map(|x| pick(&x.signals).iter().copied()).collect();
            Array2::from_shape_vec((w, n), data).expect("W × N")
        };
        out.set_item("progress", floats(|s| &s.progress).into_pyarray(py))?;
        out.set_item("effort", floats(|s| &s.effort).into_pyarray(py))?;
        out.set_item("shield_correction", floats(|s| &s.shield_correction).into_pyarray(py))?;
        out.set_item("collided", flags(|s| &s.collided).into_pyarray(py))?;
        out.set_item("conflict", flags(|s| &s.conflict).into_pyarray(py))?;
        out.set_item("arrived", flags(|s| &s.arrived).into_pyarray(py))?;
        out.set_item("shield_active", flags(|s| &s.shield_active).into_pyarray(py))?;
        let steps: Vec<u64> = worlds.iter().map(|x| x.sim.step_index() as u64).collect();
        let totals: Vec<u64> = worlds.iter().map(|x| x.sim.total_steps() as u64).collect();
        out.set_item("step_index", Array1::from(steps).into_pyarray(py))?;
        out.set_item("total_steps", Array1::from(totals).into_pyarray(py))?;
        Ok(out)
    }

    /// (name, first column, one past the last) of every observation field.
    #[getter]
    fn fields(slf: &Bound<'_, Self>) -> PyResult<Vec<(&'static str, usize, usize)>> {
        Ok(shared(slf, "fields")?.inner.options.layout.fields())
    }

    #[getter]
    fn num_worlds(slf: &Bound<'_, Self>) -> PyResult<usize> {
        Ok(shared(slf, "num_worlds")?.inner.worlds.len())
    }

    #[getter]
    fn n_drones(slf: &Bound<'_, Self>) -> PyResult<usize> {
        Ok(shared(slf, "n_drones")?.inner.n)
    }

    /// World `index`'s simulation state as JSON (see `Simulation.get_state`).
    fn world_state(slf: &Bound<'_, Self>, index: usize) -> PyResult<String> {
        let this = shared(slf, "world_state")?;
        let world = this.inner.worlds.get(index).ok_or_else(|| {
            crate::errors::InvalidArgumentError::new_err(format!(
                "index: world {index} of {}",
                this.inner.worlds.len()
            ))
        })?;
        Ok(world.sim.state().to_json())
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("OBSERVATION_FIELDS", ObservationLayout::FIELDS.to_vec())?;
    let bases = PyTuple::new(py, [py.get_type::<FsapioError>(), py.get_type::<PyRuntimeError>()])?;
    let namespace = PyDict::new(py);
    namespace.set_item("__doc__", ENV_IN_USE_DOC)?;
    namespace.set_item("__module__", "fsapio.envs")?;
    let class = py.get_type::<PyType>().call1(("EnvInUseError", bases, namespace))?.cast_into::<PyType>()?;
    m.add("EnvInUseError", &class)?;
    ENV_IN_USE_ERROR.get_or_init(py, || class.unbind());
    m.add_class::<PyWorlds>()
}
