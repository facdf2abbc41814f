//! The world the drones fly in: their dynamics, neighbour search, obstacles, guidance
//! and the separations they are held to.

pub mod dynamics;
pub mod guidance;
pub mod neighbors;
pub mod obstacles;
pub mod separation;
