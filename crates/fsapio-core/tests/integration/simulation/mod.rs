//! The simulation: the engine and the evaluation of recorded trajectories.

mod calibration;
mod engine;
mod evaluation;
