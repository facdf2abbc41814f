//! A request to stop long work early, polled between the steps of long loops.
//!
//! The core knows nothing of signals: a caller that wants a long call to be
//! interruptible (the Python binding, on Ctrl-C) passes a [`Cancel`] wrapping its own
//! test in the call's options (the simulation layer's `RunOptions`), and every
//! long loop — a simulation's steps, the calibration flights, the runs of a batch —
//! asks [`Cancel::check`] once per step and returns [`FsapioError::Interrupted`] when
//! the test says stop. A step is never cut in half,
//! so an interrupted simulation is left at
//! the last step it finished. Polling costs one call per step (nanoseconds against a
//! step's microseconds), so a test should be cheap — an atomic load, not a system call.
//! [`Cancel::NEVER`] polls nothing: results never depend on whether a call could be
//! interrupted.

use crate::error::{FsapioError, Result};

/// The caller's "should the work stop now?" test, or none ([`Cancel::NEVER`]).
#[derive(Clone, Copy)]
pub struct Cancel<'a> {
    requested: Option<&'a (dyn Fn() -> bool + Sync)>,
}

impl Cancel<'static> {
    /// Work that cannot be interrupted.
    pub const NEVER: Self = Self { requested: None };
}

impl Default for Cancel<'_> {
    /// [`Cancel::NEVER`].
    fn default() -> Self {
        Cancel::NEVER
    }
}

impl<'a> Cancel<'a> {
    /// Cancellation when `requested()` returns true; it is called from any thread the
    /// work runs on (rayon workers included), so it must be `Sync`.
    pub fn new(requested: &'a (dyn Fn() -> bool + Sync)) -> Self {
        Self { requested: Some(requested) }
    }

    /// True when the caller asks the work to stop.
    pub fn requested(&self) -> bool {
        self.requested.is_some_and(|requested| requested())
    }

    /// `Err(FsapioError::Interrupted)` when the caller asks the work to stop.
    pub fn check(&self) -> Result<()> {
        if self.requested() {
            Err(FsapioError::Interrupted)
        } else {
            Ok(())
        }
    }
}

impl std::fmt::Debug for Cancel<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.requested.is_some() { "Cancel(polled)" } else { "Cancel::NEVER" })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicBool, Ordering};

    #[test]
    fn never_and_a_flag() {
        assert!(Cancel::NEVER.check().is_ok());
        let flag = AtomicBool::new(false);
        let test = || flag.load(Ordering::Relaxed);
        let cancel = Cancel::new(&test);
        assert!(cancel.check().is_ok());
        flag.store(true, Ordering::Relaxed);
        assert_eq!(cancel.check(), Err(FsapioError::Interrupted));
    }
}
