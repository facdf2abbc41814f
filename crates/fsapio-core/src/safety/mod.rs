//! The safety assessment: indicators, PCA safety score and zones.

pub mod assessment;
pub mod closest_approach;
pub mod clustering;
pub mod indicators;
pub mod model;
pub mod obstacle_indicators;
pub mod pca;
pub mod rows;
pub mod score_scale;
pub mod zones;
