//! The reference flight: one plain-APF flight of a scenario, the one every frame is
//! calibrated on and tested on (docs/method.md §2a).
//!
//! "Plain APF" here is [`reference_scenario`]: the scenario's gains with the paper's
//! literal field (`apf.field = "paper"`) and no safety filter, whatever the scenario
//! flies. The zones exist to flag the danger the uncorrected method runs into, and a
//! label needs danger to happen: the default passing field avoids most conflicts (on
//! the paper scenario its flights hold no danger drone-step at all), which would leave
//! θ2 nowhere to be placed and the test of a frame with nothing to test. The flight is
//! deterministic (APF uses no randomness) and independent of the controller under test,
//! and it is flown in a placeholder frame: APF ignores the scores, so any frame gives
//! the same trajectory, and the rows it keeps do not depend on a frame.

use crate::control::apf::ApfField;
use crate::control::controller::Apf;
use crate::error::Result;
use crate::matrix::RowMajorView;
use crate::safety::model::SafetyModel;
use crate::safety::rows::row_width;
use crate::scenario::Scenario;
use crate::simulation::engine::Simulation;
use crate::simulation::frame::danger::{DangerEvent, DangerTracker, DANGER_HORIZON};
use crate::simulation::options::RunOptions;

/// One reference flight of a scenario: the indicator rows of the kept steps and, when
/// asked for, their danger labels.
#[derive(Debug, Clone)]
pub struct ApfFlight {
    /// Indicator columns M.
    pub n_features: usize,
    /// Drones N.
    pub n_drones: usize,
    /// The kept steps' indices.
    pub kept_steps: Vec<usize>,
    /// Their rows, (kept steps × N) × M, row-major.
    pub rows: Vec<f64>,
    /// Per kept step and drone (step-major), the danger label (empty when not asked for).
    pub labels: Vec<bool>,
}

/// The scenario of the reference flights (see the module docs), flown by
/// `Apf { params: reference.apf }`: `scenario` with `apf.field = "paper"` and without
/// the safety filter (`filter.cbf = false`, which would otherwise apply to any
/// controller and remove the danger the zones are calibrated on).
pub fn reference_scenario(scenario: &Scenario) -> Scenario {
    let mut reference = scenario.clone();
    reference.apf.field = ApfField::Paper;
    reference.filter.cbf = false;
    reference
}

/// Flies plain APF ([`reference_scenario`]) on `scenario` for `steps` steps (its whole
/// duration when `None`), keeping the indicator rows of every `every`-th step (the
/// initial state included) and, with `labels`, their danger labels
/// ([`DangerEvent::InConflict`], T_c = [`DANGER_HORIZON`]; the conflicts are tracked at
/// every step). Calls `options.before_step()` before every step. Refused before the
/// first step beyond [`crate::limits::MAX_CALIBRATION_DRONE_STEPS`] drone-steps.
pub fn fly_apf(
    scenario: &Scenario,
    every: usize,
    steps: Option<usize>,
    labels: bool,
    options: &RunOptions<'_>,
) -> Result<ApfFlight> {
    scenario.validate()?;
    let scenario = &reference_scenario(scenario);
    let every = every.max(1);
    let n = scenario.positions.len();
    let m = row_width(&scenario.safety.indicators, !scenario.obstacles.is_empty());
    let placeholder = SafetyModel::fit(RowMajorView::new(&vec![0.0; 2 * m], 2, m)?, 0.9)?;
    let apf = Apf { params: scenario.apf };
    let mut sim = Simulation::new(scenario, &apf, placeholder, 0)?;
    let total = steps.unwrap_or_else(|| sim.total_steps()).min(sim.total_steps());
    crate::limits::require_calibration_size(n, total)?;
    let mut tracker = labels.then(|| DangerTracker::new(n, scenario.metrics));
    let mut kept_steps = Vec::new();
    let mut rows = Vec::new();
    loop {
        if let Some(tracker) = &mut tracker {
            tracker.observe(sim.time(), sim.positions(), sim.obstacle_field(), sim.complete_neighbor_lists());
        }
        if sim.step_index() % every == 0 {
            kept_steps.push(sim.step_index());
            rows.extend_from_slice(sim.indicator_rows());
        }
        if sim.step_index() >= total {
            break;
        }
        options.before_step()?;
        sim.try_step()?;
    }
    let labels = match tracker {
        Some(tracker) => {
            let all = tracker.labels(DangerEvent::InConflict, DANGER_HORIZON);
            kept_steps.iter().flat_map(|&t| all[t * n..(t + 1) * n].iter().copied()).collect()
        }
        None => Vec::new(),
    };
    Ok(ApfFlight { n_features: m, n_drones: n, kept_steps, rows, labels })
}
