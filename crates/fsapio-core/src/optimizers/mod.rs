//! The derivative-free optimisers (PIO and the PSO baseline) and the search space they share.

pub mod pio;
pub mod pso;
pub mod search_space;
