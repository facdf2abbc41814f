//! Run metrics and SwarmLab's swarm metrics.

pub mod run;
pub mod swarm;
