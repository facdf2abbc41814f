//! Scenarios: drones, their groups and routes, obstacles and every parameter of a run.
//!
//! `mod` holds the types and the parameter structs owned here ([`SimParams`],
//! [`SafetyParams`]); [`builtin`] the named scenarios; [`parameters`] every scalar
//! parameter by dotted name; `validate` the scenario's checks, which call each
//! parameter struct's own `validate()`; [`file`] the TOML scenario files.

pub mod builtin;
pub mod file;
pub mod parameters;
mod validate;

use crate::control::apf::ApfParams;
use crate::control::controller::Limits;
use crate::control::refined::OptimiserParams;
use crate::error::{FsapioError, Result};
use crate::math::Vector;
use crate::metrics::run::MetricThresholds;
use crate::safety::indicators::IndicatorParams;
use crate::safety::zones::ZoneThresholds;
use crate::scenario::parameters::qualified;
use crate::world::guidance::Group;
use crate::world::obstacles::{Cylinder, Obstacle};

/// Time stepping and dynamic limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimParams {
    /// Δt, s (paper: 0.05).
    pub dt: f64,
    /// Duration T, s (paper: 200).
    pub duration: f64,
    /// Speed limit v_max, m/s (paper: 15).
    pub v_max: f64,
    /// Acceleration limit a_max, m/s² (paper: 10).
    pub a_max: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        Self { dt: 0.05, duration: 200.0, v_max: 15.0, a_max: 10.0 }
    }
}

impl SimParams {
    /// The dynamic limits a controller's commands are clipped to.
    pub fn limits(&self) -> Limits {
        Limits { v_max: self.v_max, a_max: self.a_max }
    }

    /// Checks Δt, T, v_max and a_max finite and > 0, and Δt ≤ T: a run takes
    /// round(T/Δt) steps, so a Δt above T gives at most one step, and beyond 2T none
    /// (a run that reports its arrival time as 0 s).
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("sim.dt", self.dt),
            ("sim.duration", self.duration),
            ("sim.v_max", self.v_max),
            ("sim.a_max", self.a_max),
        ] {
            crate::error::require_positive(name, value)?;
        }
        if self.dt > self.duration {
            return Err(FsapioError::Invalid {
                name: "sim.dt",
                problem: format!(
                    "must be at most sim.duration (a run takes duration/dt steps); got dt = {}, duration = {}",
                    self.dt, self.duration
                ),
            });
        }
        Ok(())
    }
}

/// Safety assessment parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyParams {
    /// Indicator parameters (R = 300 m, τ = 2, k_r = 15, d0 = 200 m).
    pub indicators: IndicatorParams,
    /// θ1 (paper: 0.3).
    pub theta1: f64,
    /// θ2 (paper: 0.7).
    pub theta2: f64,
    /// PCA variance threshold μ (0.9).
    pub variance_threshold: f64,
    /// Controllers act on per-snapshot scores instead of the frozen frame (default false).
    pub per_snapshot: bool,
    /// How the frozen frame's scale is calibrated (`safety.calibration`; default
    /// `"danger-weighted"`, see [`crate::simulation::danger_calibration`]).
    pub calibration: crate::simulation::danger_calibration::Calibration,
}

impl Default for SafetyParams {
    fn default() -> Self {
        Self {
            indicators: IndicatorParams::default(),
            theta1: 0.3,
            theta2: 0.7,
            variance_threshold: 0.9,
            per_snapshot: false,
            calibration: crate::simulation::danger_calibration::Calibration::default(),
        }
    }
}

impl SafetyParams {
    /// Checks the indicator parameters ([`IndicatorParams::validate`]), 0 ≤ θ1 < θ2 ≤ 1
    /// and μ in (0, 1]; the error names the dotted parameter (`safety.tau`).
    pub fn validate(&self) -> Result<()> {
        let safety = |e| qualified("safety", e);
        self.indicators.validate().map_err(safety)?;
        let (theta1, theta2) = (self.theta1, self.theta2);
        ZoneThresholds::new(theta1, theta2).map_err(|e| match e {
            // both names dotted, so a user who set only safety.theta2 sees it named
            FsapioError::Invalid { name: "theta1", .. } => FsapioError::Invalid {
                name: "safety.theta1",
                problem: format!("must be below safety.theta2; got theta1 = {theta1}, theta2 = {theta2}"),
            },
            other => safety(other),
        })?;
        crate::safety::pca::require_variance_threshold(self.variance_threshold).map_err(safety)
    }
}

/// Everything a run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name ("paper", "antipodal", … or the user's).
    pub name: String,
    /// Initial positions, m.
    pub positions: Vec<Vector>,
    /// Initial velocities, m/s.
    pub velocities: Vec<Vector>,
    /// Groups and their virtual leaders (every drone in exactly one).
    pub groups: Vec<Group>,
    /// Vertical cylinders.
    pub obstacles: Vec<Cylinder>,
    /// Time stepping and limits.
    pub sim: SimParams,
    /// Safety assessment.
    pub safety: SafetyParams,
    /// Potential field.
    pub apf: ApfParams,
    /// Metric thresholds.
    pub metrics: MetricThresholds,
    /// Optimiser-based controllers (PIO, PSO).
    pub optimiser: OptimiserParams,
    /// The safety filter (SPEC.md §4b).
    pub filter: crate::filter::FilterParams,
}

impl Scenario {
    /// A scenario from drones and groups, with the default parameters.
    pub fn new(
        name: &str,
        positions: Vec<Vector>,
        velocities: Vec<Vector>,
        groups: Vec<Group>,
        obstacles: Vec<Cylinder>,
    ) -> Self {
        Self {
            name: name.to_string(),
            positions,
            velocities,
            groups,
            obstacles,
            sim: SimParams::default(),
            safety: SafetyParams::default(),
            apf: ApfParams::default(),
            metrics: MetricThresholds::default(),
            optimiser: OptimiserParams::default(),
            filter: crate::filter::FilterParams::default(),
        }
    }

    /// The obstacles as collision geometry.
    pub fn obstacle_list(&self) -> Result<Vec<Obstacle>> {
        self.obstacles
            .iter()
            .map(|c| Obstacle::cylinder(c.center_x, c.center_y, c.radius, c.height))
            .collect()
    }
}
