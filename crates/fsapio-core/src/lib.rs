//! # fsapio-core
//!
//! The numerical core of **fsapio**, a reference implementation of FSA-PIO:
//! safety-assessment-driven collision avoidance for drone formations.
//!
//! The method (see `SPEC.md` in the project docs):
//! 1. every drone's collision risk is measured by eight [`indicators`];
//! 2. principal component analysis folds them into one safety score in [0, 1]
//!    ([`pca`], [`safety_model`]);
//! 3. the score puts each drone in a [`Zone`] (safe, alert, high-risk);
//! 4. high-risk drones refine their direction with pigeon-inspired optimisation
//!    ([`pio`]; [`pso`] is the baseline; [`optimizer`] holds what they share).
//!
//! Units: metres, seconds, m/s. This crate has no Python in it; the bindings live in
//! `fsapio-py`.
//!
//! # Example
//! ```
//! use fsapio_core::{compute_indicators, IndicatorParams, SafetyModel, Vector};
//! let positions = [Vector::new(0.0, 0.0, 0.0), Vector::new(50.0, 0.0, 0.0), Vector::new(0.0, 80.0, 0.0)];
//! let velocities = [Vector::new(10.0, 0.0, 0.0), Vector::new(-10.0, 0.0, 0.0), Vector::zeros()];
//! let ind = compute_indicators(&positions, &velocities, &IndicatorParams::default()).unwrap();
//! assert_eq!(ind.degree, vec![2.0, 2.0, 2.0]);
//! assert_eq!(ind.approach_rate[0], 20.0); // drones 0 and 1 close at 20 m/s
//! let model = SafetyModel::fit(ind.matrix().view(), 0.9).unwrap();
//! let scores = model.score(ind.matrix().view()).unwrap();
//! assert!(scores.iter().all(|s| (0.0..=1.0).contains(s)));
//! ```
#![warn(missing_docs)]

pub mod apf;
pub mod calibration;
pub mod clustering;
pub mod comparison;
pub mod controller;
pub mod error;
pub mod evaluation;
pub mod filter;
pub mod guidance;
pub mod indicators;
pub mod lookahead;
pub mod math;
pub mod matrix;
pub mod metrics;
pub mod neighbors;
pub mod obstacles;
pub mod optimised;
pub mod optimizer;
pub mod parameters;
pub mod pca;
pub mod pio;
pub mod pso;
pub mod recording;
pub mod safety_model;
pub mod scenario;
pub mod scenario_file;
pub mod simulator;
pub mod swarm_metrics;
pub mod zones;

pub use error::{FsapioError, Result};
pub use indicators::{
    compute_indicators, IndicatorParams, Indicators, COORDINATE_LIMIT, INDICATOR_NAMES, MAX_TAU, MIN_DISTANCE,
};
pub use math::{Real, Vector};
pub use matrix::{RowMajor, RowMajorView};
pub use neighbors::{Neighbor, NeighborLists};
pub use obstacles::{
    obstacle_indicators, Cylinder, Obstacle, ObstacleField, ObstacleShape, Proximity,
    OBSTACLE_INDICATOR_NAMES,
};
pub use optimizer::{Bounds, OptimizeError, OptimizeResult, Projection};
pub use pca::pca_score;
pub use pio::{landmark_populations, pio_evaluations, pio_minimize, PioParams, PioVariant};
pub use pso::{pso_evaluations, pso_minimize, PsoParams};
pub use safety_model::SafetyModel;
pub use scenario_file::ScenarioFileError;
pub use zones::{Zone, ZoneThresholds};
