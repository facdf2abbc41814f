//! The world: the neighbour search.

mod neighbors;
