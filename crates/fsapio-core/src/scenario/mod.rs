//! Scenarios: drones, their groups and routes, obstacles and every parameter of a run.
//!
//! `mod` holds the types and the parameter structs owned here ([`SafetyParams`]; the
//! `[sim]` section, [`SimParams`], is the drones' dynamics and lives in
//! [`crate::world::dynamics`]); [`builtin`] the named scenarios; [`parameters`] the one
//! declaration of every scalar parameter (dotted name, field, range, unit, doc);
//! `validate` the scenario's checks (every parameter's range from the declaration, then
//! what spans several fields); [`file`](mod@file) the TOML scenario files.

pub mod builtin;
pub mod file;
pub mod parameters;
pub mod validate;

use crate::control::apf::ApfParams;
use crate::control::optimiser_params::OptimiserParams;
use crate::error::Result;
use crate::math::Vector;
use crate::safety::indicators::IndicatorParams;
pub use crate::world::dynamics::SimParams;
use crate::world::guidance::Group;
use crate::world::obstacles::{Cylinder, Obstacle};
pub use crate::world::perception::{CommsParams, SenseParams};
use crate::world::separation::Separation;
pub use crate::world::wind::WindParams;

/// The cruise speed of a formation or of a drone's own goal when none is given, m/s.
pub const DEFAULT_CRUISE_SPEED: f64 = 10.0;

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
    /// `"danger-weighted"`, see [`crate::safety::score_scale::Calibration`]).
    pub calibration: crate::safety::score_scale::Calibration,
    /// The frame a run uses when none is given (`safety.frame`; default `"general"`,
    /// see [`crate::safety::model::FrameChoice`]).
    pub frame: crate::safety::model::FrameChoice,
}

impl Default for SafetyParams {
    fn default() -> Self {
        Self {
            indicators: IndicatorParams::default(),
            theta1: 0.3,
            theta2: 0.7,
            variance_threshold: 0.9,
            per_snapshot: false,
            calibration: crate::safety::score_scale::Calibration::default(),
            frame: crate::safety::model::FrameChoice::default(),
        }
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
    /// Body radius of each drone, m: empty (every drone `metrics.body_radius`), or one
    /// entry per drone, `None` for the default. Read them with [`Scenario::radii`].
    pub radii: Vec<Option<f64>>,
    /// Whether each drone cooperates: empty (every drone does), or one entry per drone.
    /// A non-cooperative drone flies its route (attraction and damping toward its
    /// target, nothing else), avoids no one and is never filtered; the others take the
    /// whole responsibility for it (docs/method.md §7). Read them with
    /// [`Scenario::is_cooperative`].
    pub cooperative: Vec<bool>,
    /// Time stepping and limits.
    pub sim: SimParams,
    /// Safety assessment.
    pub safety: SafetyParams,
    /// Potential field.
    pub apf: ApfParams,
    /// Metric thresholds.
    pub metrics: Separation,
    /// Optimiser-based controllers (PIO, PSO).
    pub optimiser: OptimiserParams,
    /// The safety filter (docs/method.md §4b).
    pub filter: crate::filter::FilterParams,
    /// Sensing noise (docs/method.md §7).
    pub sense: SenseParams,
    /// The radio: delay and loss of the neighbours' states (docs/method.md §7).
    pub comms: CommsParams,
    /// Wind and gusts (docs/method.md §7).
    pub wind: WindParams,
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
            radii: Vec::new(),
            cooperative: Vec::new(),
            sim: SimParams::default(),
            safety: SafetyParams::default(),
            apf: ApfParams::default(),
            metrics: Separation::default(),
            optimiser: OptimiserParams::default(),
            filter: crate::filter::FilterParams::default(),
            sense: SenseParams::default(),
            comms: CommsParams::default(),
            wind: WindParams::default(),
        }
    }

    /// The body radius r_i of every drone, m, in drone order: its own radius where one
    /// is given, `metrics.body_radius` elsewhere. A pair collides closer than r_i + r_j,
    /// a drone and a cylinder at a clearance below r_i; the safety filter keeps
    /// D_s = r_i + r_j + `filter.margin` (docs/method.md §4b, §6).
    pub fn radii(&self) -> Vec<f64> {
        (0..self.positions.len()).map(|i| self.radius(i)).collect()
    }

    /// The body radius of drone `i`, m (see [`Self::radii`]).
    pub fn radius(&self, i: usize) -> f64 {
        self.radii.get(i).copied().flatten().unwrap_or(self.metrics.body_radius)
    }

    /// Whether some drone has a radius of its own (else every drone has
    /// `metrics.body_radius`).
    pub fn has_own_radii(&self) -> bool {
        self.radii.iter().any(Option::is_some)
    }

    /// Whether drone `i` cooperates (see [`Self::cooperative`]).
    pub fn is_cooperative(&self, i: usize) -> bool {
        self.cooperative.get(i).copied().unwrap_or(true)
    }

    /// Whether some drone does not cooperate.
    pub fn has_non_cooperative(&self) -> bool {
        self.cooperative.iter().any(|&c| !c)
    }

    /// True when the drones meet the world of docs/method.md §1–§6: perfect information
    /// (no sensing noise, no delay or loss), no wind, no actuator lag, no planar
    /// constraint and every drone cooperating. Then a run is the one it was before
    /// §7's effects existed, bit for bit.
    pub fn is_ideal_world(&self) -> bool {
        self.sim.is_plain()
            && self.sense.is_perfect()
            && self.comms.is_perfect()
            && self.wind.is_calm()
            && !self.has_non_cooperative()
    }

    /// The obstacles as collision geometry.
    pub fn obstacle_list(&self) -> Result<Vec<Obstacle>> {
        self.obstacles
            .iter()
            .map(|c| Obstacle::cylinder(c.center_x, c.center_y, c.radius, c.height))
            .collect()
    }
}
