//! The one options value every long call of the simulation layer takes: how it can be
//! stopped, how it reports its progress, and what a run records.
//!
//! A run ([`crate::simulation::run::run`], [`Simulation::run`](crate::simulation::engine::Simulation::run)), a batch, the
//! calibration flights, the test of a frame and the evaluation of a recorded trajectory
//! all step through time; each calls [`RunOptions::before_step`] once before every step
//! it takes (every step of every flight, in every thread a call runs on), which counts
//! the step for [`RunOptions::progress`] and then asks [`RunOptions::cancel`]. So a
//! caller that knows how many steps a call takes (a run's `round(T/Δt)`, a calibration's
//! [`crate::simulation::frame::calibrate::calibration_steps`]) can show how far it has
//! come, and stop it between two steps. [`RunOptions::default`] records every step and
//! every array within the default budget, reports nothing and cannot be stopped:
//! results never depend on the options other than `record`.

use crate::cancel::Cancel;
use crate::error::Result;
use crate::simulation::recording::RecordOptions;

/// How a long call runs (see the module docs).
#[derive(Clone, Copy, Default)]
pub struct RunOptions<'a> {
    /// Asked before every step; [`Cancel::NEVER`] by default.
    pub cancel: Cancel<'a>,
    /// Called once before every step (from any thread the call runs on, so it must be
    /// `Sync`; a counter should be an atomic); none by default.
    pub progress: Option<&'a (dyn Fn() + Sync)>,
    /// What a simulated run records: read by the calls that return a run's recording
    /// ([`crate::simulation::run::run`], [`Simulation::run`](crate::simulation::engine::Simulation::run)); the other calls record
    /// nothing of their own or, for an evaluated trajectory, every step.
    pub record: RecordOptions,
}

impl<'a> RunOptions<'a> {
    /// Records every `every`-th step (≥ 1), every array, the default budget.
    pub fn every(every: usize) -> Self {
        Self { record: RecordOptions::every(every), ..Self::default() }
    }

    /// These options recording as `record` says.
    pub fn recording(self, record: RecordOptions) -> Self {
        Self { record, ..self }
    }

    /// These options stopped by `cancel`.
    pub fn cancelled_by(self, cancel: Cancel<'a>) -> Self {
        Self { cancel, ..self }
    }

    /// Called once before every step: reports the step to [`Self::progress`], then
    /// `Err(FsapioError::Interrupted)` when [`Self::cancel`] asks the work to stop.
    pub fn before_step(&self) -> Result<()> {
        if let Some(progress) = self.progress {
            progress();
        }
        self.cancel.check()
    }
}

impl std::fmt::Debug for RunOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("cancel", &self.cancel)
            .field("progress", &self.progress.map(|_| "reported"))
            .field("record", &self.record)
            .finish()
    }
}
