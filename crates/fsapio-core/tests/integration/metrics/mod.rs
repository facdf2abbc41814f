//! The run metrics.

mod proximity;
mod radii;
mod run;
