//! Monte-Carlo batches: many (scenario, controller, seed) runs in parallel, all scored
//! in one frozen frame so that their safety columns are comparable.
//!
//! Runs are independent and each has its own seeded random stream, so the metrics of
//! a run do not depend on the number of threads or on the order of the batch.
//! Aggregation (means, confidence intervals, tables) lives in the Python layer.

use crate::cancel::Cancel;
use crate::control::registry::controller_by_name;
use crate::error::Result;
use crate::safety::model::SafetyModel;
use crate::scenario::Scenario;
use crate::simulation::engine::Simulation;
use crate::simulation::recording::RecordOptions;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// One run of a batch.
#[derive(Debug, Clone)]
pub struct Job {
    /// The (already perturbed) scenario.
    pub scenario: Scenario,
    /// The controller's registered name.
    pub controller: String,
    /// The controller's random seed.
    pub seed: u64,
}

/// Runs every job (in parallel over jobs, rayon) in the frame `model`; returns the
/// metrics of each, in job order. The first failing job's error is returned.
pub fn run_batch(jobs: &[Job], model: &SafetyModel) -> Result<Vec<BTreeMap<String, f64>>> {
    run_batch_until(jobs, model, Cancel::NEVER)
}

/// [`run_batch`], asking `cancel` before every step of every run.
pub fn run_batch_until(
    jobs: &[Job],
    model: &SafetyModel,
    cancel: Cancel<'_>,
) -> Result<Vec<BTreeMap<String, f64>>> {
    jobs.par_iter()
        .map(|job| {
            let controller = controller_by_name(&job.controller, job.scenario.apf, &job.scenario.optimiser)?;
            let sim = Simulation::new(&job.scenario, controller.as_ref(), model.clone(), job.seed)?;
            let steps = sim.total_steps();
            let options = RecordOptions { max_bytes: u64::MAX, ..RecordOptions::every(steps.max(1)) };
            Ok(sim.run_recorded_until(options, cancel)?.metrics)
        })
        .collect()
}
