//! The run metrics.

mod radii;
mod run;
