//! The world the drones fly in: their dynamics, neighbour search, obstacles and guidance.

pub mod dynamics;
pub mod guidance;
pub mod neighbors;
pub mod obstacles;
