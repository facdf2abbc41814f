//! Run metrics, the metrics of what the drones perceive, SwarmLab's swarm metrics, and the contacts (collisions, conflicts) both
//! the metrics and the recorded-run proximity functions are built on.

pub mod contacts;
pub mod perception;
pub mod proximity;
pub mod run;
pub mod swarm;
