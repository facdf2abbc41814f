//! The safety filter: its QP solver against Clarabel, the separations it keeps.

mod separations;
mod solver;
