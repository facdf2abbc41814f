//! The controllers: the look-ahead cost, the optimiser-based controllers, liveness.

mod liveness;
mod lookahead;
mod lookahead_lanes;
mod lookahead_ranked;
mod lookahead_scale;
mod optimised;
mod radii;
mod safe_set;
