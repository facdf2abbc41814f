//! The simulation: the engine and the evaluation of recorded trajectories.

mod engine;
mod evaluation;
