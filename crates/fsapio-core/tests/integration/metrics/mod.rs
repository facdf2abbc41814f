//! The run metrics.

mod run;
