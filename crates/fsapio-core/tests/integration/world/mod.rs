//! The world: the neighbour search, what the drones perceive, and flying in the world
//! of docs/method.md §7.

mod flight;
mod neighbors;
mod perception;
