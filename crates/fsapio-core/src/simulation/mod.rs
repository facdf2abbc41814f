//! Running scenarios: the stepping engine, recording, calibration, evaluation and batches.

pub mod batch;
pub mod calibration;
pub mod danger_calibration;
pub mod engine;
pub mod evaluation;
pub mod frame_assessment;
pub mod frame_check;
pub mod observation;
pub mod recording;
pub mod state;
pub mod worlds;
