//! The safety assessment: clustering, indicators and the PCA score.

mod clustering;
mod invariants;
