//! The controllers: APF, the FSA-gated look-ahead and the PIO/PSO-refined direction.

pub mod apf;
pub mod controller;
pub mod deadlock;
pub mod field;
pub mod lookahead;
pub mod optimiser_params;
pub mod passing;
pub mod refined;
pub mod registry;
pub mod safe_set;
pub mod snapshot;
