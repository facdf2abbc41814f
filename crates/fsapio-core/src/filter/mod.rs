//! The control-barrier-function safety filter (docs/method.md §4b).
//!
//! - [`solver`]: the per-drone QP `min ‖a − â‖² s.t. nₖᵀ a ≤ bₖ, ‖a‖ ≤ a_max`;
//! - [`barrier`]: the pair and surface half-spaces (Wang–Ames–Egerstedt 2017);
//! - [`robust`]: the margins of imperfect information and their robust half-spaces
//!   (docs/method.md §7);
//! - [`drone`]: one drone's filter on plain partner data;
//! - [`goals`]: final targets closer than the separation the filter keeps;
//! - [`step`]: the stage of the simulation step, and [`FilterParams`].
//!
//! # When the guarantee holds
//! In continuous time, h ≥ 0 is forward invariant for a pair when both drones filter,
//! both QPs are feasible, both see each other, and each drone's true acceleration is
//! the filtered command. In the simulator: commands are held over a step Δt (the
//! barrier sees the state at the step's start), `v` is clipped to v_max after the
//! acceleration (a clip that only slows a drone down can still shorten a braking
//! manoeuvre's reach, never lengthen it), a drone whose QP is infeasible takes the
//! least-violation command (counted: `filter_infeasible`), and a controller that does
//! not filter (a mixed swarm) is a partner that does not yield its share.

pub mod barrier;
pub mod drone;
pub mod goals;
pub mod robust;
pub mod solver;
pub mod step;

pub use drone::{filter_drone, half_spaces, DroneLimits, Filtered, Partner, Surface};
pub use goals::{unreachable_goals, TooClose};
pub use robust::{Margins, Uncertainty};
pub use solver::{solve, solve_with, HalfSpace, Scratch, Solution};
pub use step::{FilterParams, StepFilter};
