//! Binding of `fsapio_core::simulation::batch`: a batch of runs in parallel, GIL released.

use crate::runtime::run_interruptible;
use crate::safety::model::PySafetyModel;
use crate::scenario::PyScenario;
use fsapio_core::simulation::batch::{run_batch, Job};
use pyo3::prelude::*;
use std::collections::BTreeMap;

/// Runs (scenario, controller, seed) jobs in parallel in one frame; metrics per job.
#[pyfunction]
fn run_batch_metrics(
    py: Python<'_>,
    jobs: Vec<(PyScenario, String, u64)>,
    safety_model: PySafetyModel,
) -> PyResult<Vec<BTreeMap<String, f64>>> {
    let jobs: Vec<Job> =
        jobs.into_iter().map(|(s, controller, seed)| Job { scenario: s.inner, controller, seed }).collect();
    let model = safety_model.inner;
    run_interruptible(
        py,
        || format!("a batch of {} runs", jobs.len()),
        |watch| run_batch(&jobs, &model, &watch),
    )
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_batch_metrics, m)?)
}
