//! The controllers: the look-ahead cost, the optimiser-based controllers, liveness.

mod liveness;
mod lookahead;
mod lookahead_ranked;
mod optimised;
