//! The world the drones fly in: neighbour search, obstacles and guidance.

pub mod guidance;
pub mod neighbors;
pub mod obstacles;
