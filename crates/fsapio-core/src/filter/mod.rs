//! The control-barrier-function safety filter (SPEC.md §4b).
//!
//! - [`solver`]: the per-drone QP `min ‖a − â‖² s.t. nₖᵀ a ≤ bₖ, ‖a‖ ≤ a_max`.

pub mod solver;

pub use solver::{solve, solve_with, HalfSpace, Scratch, Solution};
