//! The world the drones fly in: their dynamics, neighbour search, obstacles, guidance
//! and the separations they are held to; and the world as drones meet it
//! (docs/method.md §7): what they perceive of each other ([`perception`], on the
//! counter-based draws of [`noise`]) and the wind ([`wind`]).

pub mod dynamics;
pub mod guidance;
pub mod neighbors;
pub mod noise;
pub mod obstacles;
pub mod perception;
pub mod separation;
pub mod wind;
