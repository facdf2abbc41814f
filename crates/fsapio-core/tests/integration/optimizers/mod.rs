//! The optimisers (PIO, PSO) on their own: budgets, repairs, the standard test functions.

mod behaviour;
mod benchmark_functions;
mod pio_repairs;
mod standard_functions;
