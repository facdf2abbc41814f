//! The safety assessment: indicators, PCA safety score and zones.

pub mod clustering;
pub mod indicators;
pub mod model;
pub mod pca;
pub mod zones;
