//! The run metrics.

mod proximity;
mod run;
