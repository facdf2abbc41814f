//! A [`Snapshot`] owns everything a [`StepContext`] borrows, for one state of a swarm
//! outside any simulation: it is how `fsapio.lookahead_cost` and
//! `fsapio.optimise_direction` (and the benchmarks) evaluate this cost and one
//! optimiser run on a single drone.

use crate::control::controller::{Limits, StepContext};
use crate::control::lookahead::{CostKind, LookAhead};
use crate::control::refined::{optimise_direction, Optimiser, Refinement};
use crate::error::{require_non_negative, require_positive, FsapioError, Result};
use crate::math::Vector;
use crate::optimizers::search_space::OptimizeError;
use crate::safety::assessment::Assessment;
use crate::safety::indicators::{require_bounded_vectors, IndicatorParams};
use crate::safety::model::SafetyModel;
use crate::safety::rows::row_width;
use crate::safety::zones::{Zone, ZoneThresholds};
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use crate::world::separation::Separation;

/// The Δt a snapshot's context reports, s (the paper's 0.05 s; the look-ahead cost
/// does not use it).
pub const SNAPSHOT_DT: f64 = 0.05;

/// One snapshot of a swarm with everything a [`StepContext`] borrows.
///
/// What it fills in, since a snapshot has no scenario:
/// * neighbour lists within R built with the grid ([`NeighborLists::build`]), as the
///   simulator does;
/// * scores: every drone's current score in the given frame (indicator rows exactly as
///   the simulator's); zones from them with the default θ1 = 0.3, θ2 = 0.7;
/// * targets = the current positions and target velocities = the current velocities
///   (not used by the look-ahead cost; the attraction of an APF command would be 0);
/// * Δt = [`SNAPSHOT_DT`] and the default separations ([`Separation`]: the look-ahead's
///   collision term tests against them).
#[derive(Debug, Clone)]
pub struct Snapshot {
    positions: Vec<Vector>,
    velocities: Vec<Vector>,
    neighbors: NeighborLists,
    field: ObstacleField,
    scores: Vec<f64>,
    zones: Vec<Zone>,
    model: SafetyModel,
    indicator_params: IndicatorParams,
    limits: Limits,
    separation: Separation,
}

impl Snapshot {
    /// Validates and assesses one snapshot: `positions` (m) and `velocities` (m/s) of
    /// one length and finite, valid indicator parameters, `v_max` and `a_max` of
    /// `limits` finite and > 0, and a frame with 8 features (no obstacles) or 10
    /// (obstacles given: the two obstacle columns follow the eight).
    pub fn new(
        positions: Vec<Vector>,
        velocities: Vec<Vector>,
        field: ObstacleField,
        model: SafetyModel,
        indicator_params: IndicatorParams,
        limits: Limits,
    ) -> Result<Self> {
        indicator_params.validate()?;
        require_positive("v_max", limits.v_max)?;
        require_positive("a_max", limits.a_max)?;
        if velocities.len() != positions.len() {
            return Err(FsapioError::Shape {
                name: "velocities",
                found: format!("({}, 3)", velocities.len()),
                expected: format!("({}, 3) to match positions", positions.len()),
            });
        }
        require_bounded_vectors("positions", &positions)?;
        require_bounded_vectors("velocities", &velocities)?;
        let expected = row_width(&indicator_params, !field.is_empty());
        if model.n_features != expected {
            let given = if field.is_empty() { "no obstacles are" } else { "obstacles are" };
            return Err(FsapioError::Invalid {
                name: "safety_model",
                problem: format!(
                    "has {} features, but the indicator rows have {expected} when {given} given \
                     ({})",
                    model.n_features,
                    crate::safety::rows::row_names(&indicator_params, !field.is_empty()).join(", ")
                ),
            });
        }
        let mut assessment = Assessment::default();
        let thresholds = ZoneThresholds::default();
        assessment.try_assess(&positions, &velocities, &field, &indicator_params, &model, &thresholds)?;
        let Assessment { neighbors, scores, zones, .. } = assessment;
        Ok(Self {
            positions,
            velocities,
            neighbors,
            field,
            scores,
            zones,
            model,
            indicator_params,
            limits,
            separation: Separation::default(),
        })
    }

    /// Number of drones.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True with no drone.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Every drone's current score in the frame.
    pub fn scores(&self) -> &[f64] {
        &self.scores
    }

    /// The context a controller would see at this state.
    pub fn context(&self) -> StepContext<'_> {
        StepContext {
            time: 0.0,
            dt: SNAPSHOT_DT,
            positions: &self.positions,
            velocities: &self.velocities,
            targets: &self.positions,
            target_velocities: &self.velocities,
            neighbors: &self.neighbors,
            obstacles: &self.field,
            scores: &self.scores,
            zones: &self.zones,
            model: &self.model,
            indicator_params: &self.indicator_params,
            limits: self.limits,
            separation: &self.separation,
            radii: &[],
            filter: None,
            beliefs: None,
        }
    }

    /// Checks a drone index, an acceleration and a horizon.
    fn check(&self, index: usize, acceleration: &Vector, horizon: f64) -> Result<()> {
        if index >= self.len() {
            return Err(FsapioError::Invalid {
                name: "index",
                problem: format!("must be in [0, {}) for {} drones; got {index}", self.len(), self.len()),
            });
        }
        require_bounded_vectors("acceleration", std::slice::from_ref(acceleration))?;
        require_non_negative("horizon", horizon)
    }

    /// f_i(a) of drone `index` over `horizon` seconds (finite, ≥ 0).
    pub fn lookahead_cost(&self, index: usize, acceleration: Vector, horizon: f64) -> Result<f64> {
        self.check(index, &acceleration, horizon)?;
        let ctx = self.context();
        Ok(LookAhead::new(&ctx, index, horizon).cost(&acceleration))
    }

    /// One refinement of drone `index`'s direction from the APF command `acceleration`
    /// ([`optimise_direction`], `horizons` = (H, T_c)).
    pub fn optimise_direction(
        &self,
        index: usize,
        acceleration: Vector,
        optimiser: &Optimiser,
        horizons: (f64, f64),
        cost: (CostKind, f64),
        seed: u64,
    ) -> Result<Refinement> {
        self.check(index, &acceleration, horizons.0)?;
        require_non_negative("conflict horizon", horizons.1)?;
        let ctx = self.context();
        optimise_direction(&ctx, index, acceleration, optimiser, horizons, cost, seed).map_err(|e| match e {
            OptimizeError::Invalid(error) => error,
            other => FsapioError::Invalid { name: "look-ahead cost", problem: other.to_string() },
        })
    }
}
