//! Running scenarios: the stepping engine, recording, calibration, evaluation and batches.

pub mod batch;
pub mod engine;
pub mod evaluation;
pub mod frame;
pub(crate) mod imperfect;
mod lists;
pub mod observation;
pub mod options;
pub mod perception;
pub mod recording;
pub mod run;
pub mod state;
pub mod worlds;
