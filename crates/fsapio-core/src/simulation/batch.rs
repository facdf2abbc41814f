//! Monte-Carlo batches: many (scenario, controller, seed) runs in parallel, all scored
//! in one frozen frame so that their safety columns are comparable.
//!
//! Runs are independent and each has its own seeded random stream, so the metrics of
//! a run do not depend on the number of threads or on the order of the batch.
//! Aggregation (means, confidence intervals, tables) lives in the Python layer.

use crate::error::Result;
use crate::safety::model::SafetyModel;
use crate::scenario::Scenario;
use crate::simulation::options::RunOptions;
use crate::simulation::recording::RecordOptions;
use crate::simulation::run::run;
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

/// Runs every job ([`run`], in parallel over jobs, rayon) in the frame `model`; returns
/// the metrics of each, in job order. The first failing job's error is returned.
/// `options.before_step()` is called before every step of every run; the runs record
/// nothing (`options.record` is not read).
pub fn run_batch(
    jobs: &[Job],
    model: &SafetyModel,
    options: &RunOptions<'_>,
) -> Result<Vec<BTreeMap<String, f64>>> {
    let options = options.recording(RecordOptions::NOTHING);
    jobs.par_iter()
        .map(|job| Ok(run(&job.scenario, &job.controller, Some(model.clone()), job.seed, &options)?.metrics))
        .collect()
}
