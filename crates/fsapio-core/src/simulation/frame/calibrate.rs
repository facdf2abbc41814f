//! Calibrating a scenario's frozen frame (`safety.calibration`, docs/method.md §2 "why
//! both", and §2a): which flights it is fitted on and how.
//!
//! * `"danger-weighted"` (the default) and `"danger-anchored"`: the score scale is fitted
//!   to danger outcomes ([`crate::simulation::frame::scale`]) on the pooled rows of the
//!   scenario's calibration flights ([`calibration_flights`]): reference flights
//!   ([`crate::simulation::frame::flight`]) of the scenario and of jittered copies.
//! * `"apf-range"`, the first frame, kept by name: the PCA of the pooled indicator rows
//!   (every drone, every [`CALIBRATION_EVERY`]-th step) of one reference flight of the
//!   scenario: the loadings carry the covariance structure of the indicators in the
//!   situations this scenario produces, and the score's 0 and 1 are the least and most
//!   dangerous rows of that flight.
//!
//! Every frame is independent of the controller under test, so the scores of different
//! controllers are comparable; `compare` fits it once on the nominal geometry and passes
//! it to every run.
//!
//! Consequence of `"apf-range"`, measured and reported: a controller that is safer than
//! APF rarely reaches the high-risk zone (θ2 = 0.7 of APF's worst moment), so FSA-PIO's
//! optimiser seldom fires. An alternative tried — anchoring 0 at a drone alone in
//! open sky and 1 at a drone one second (v_max·1 s) from a conflict — left the
//! high-risk zone empty as well: the indicators grow like 1/d² and 1/d³, so such a
//! reference lies tens of standard deviations from the pooled rows.

use crate::error::{FsapioError, Result};
use crate::math::Vector;
use crate::matrix::RowMajorView;
use crate::safety::indicators::indicators_from_neighbors;
use crate::safety::model::SafetyModel;
use crate::safety::rows::{indicator_rows, row_names, row_width};
use crate::safety::score_scale::Calibration;
use crate::scenario::Scenario;
use crate::simulation::frame::flight::{fly_apf, ApfFlight};
use crate::simulation::frame::scale::fit_scale;
use crate::simulation::options::RunOptions;
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// `"apf-range"` samples every this many steps.
pub const CALIBRATION_EVERY: usize = 10;
/// Calibration flights: at most this many (the scenario as given, then jittered copies) …
pub const MAX_FLIGHTS: usize = 8;
/// … and no more than this many drone-steps flown in all (at least one flight).
pub const FLIGHT_BUDGET: usize = 4_000_000;
/// At most this many indicator rows are pooled (the step stride grows beyond it).
pub const ROW_BUDGET: usize = 400_000;

/// The calibration flights of `scenario` (each flown as a reference flight): the
/// scenario itself, then copies
/// whose starts (x, y) are shifted uniformly within ±`metrics.conflict_distance` (15 m
/// by default: the label's own length scale) from the seeded stream `k`, so that the
/// anchors see several versions of the scenario's encounters instead of one. The
/// obstacles stay where they are: the frame is fitted for this world, and shifting each
/// cylinder on its own builds worlds the scenario never has (a corridor with a jagged
/// wall), whose frames tested worse on the real corridor (measured:
/// `benchmarks/DESIGN_CHOICES.md`). The number of flights is
/// min([`MAX_FLIGHTS`], [`FLIGHT_BUDGET`] / (N · steps)), at least 1: a big swarm meets
/// enough conflicts in one flight. A jittered copy that would start a drone inside an
/// obstacle is left out.
pub fn calibration_flights(scenario: &Scenario) -> Vec<Scenario> {
    let n = scenario.positions.len();
    let steps = scenario.flight_steps().unwrap_or(usize::MAX).max(1);
    let count = (FLIGHT_BUDGET / n.saturating_mul(steps).max(1)).clamp(1, MAX_FLIGHTS);
    let amplitude = scenario.metrics.conflict_distance;
    let mut flights = vec![scenario.clone()];
    for k in 1..count as u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(k);
        let mut copy = scenario.clone();
        let mut jitter = || amplitude * rng.random_range(-1.0..=1.0);
        for p in &mut copy.positions {
            *p += Vector::new(jitter(), jitter(), 0.0);
        }
        if copy.validate().is_ok() {
            flights.push(copy);
        }
    }
    flights
}

/// Fits the scenario's frozen frame as `safety.calibration` says (module docs), calling
/// `options.before_step()` before every step of every flight ([`calibration_steps`] in
/// all).
///
/// Refused before anything flies when one flight of the scenario is beyond
/// [`crate::limits::MAX_CALIBRATION_DRONE_STEPS`] drone-steps.
pub fn calibrate(scenario: &Scenario, options: &RunOptions<'_>) -> Result<SafetyModel> {
    scenario.validate()?;
    crate::limits::require_calibration_size(scenario.positions.len(), scenario.flight_steps()?)?;
    let model = match scenario.safety.calibration {
        calibration @ (Calibration::DangerWeighted | Calibration::DangerAnchored) => {
            calibrate_on(&calibration_flights(scenario), calibration, options)
        }
        Calibration::ApfRange => calibrate_apf_range(scenario, options),
    }?;
    // The frames fsapio fits know their columns: written into their JSON, checked
    // wherever they are used (crate::simulation::frame::check).
    let model = if model.feature_names.is_empty() {
        model.with_feature_names(row_names(&scenario.safety.indicators, !scenario.obstacles.is_empty()))
    } else {
        model
    };
    Ok(model.with_name(format!("scenario:{}", scenario.name)))
}

/// The steps [`calibrate`] flies, summed over its flights: the number of times it calls
/// `options.before_step()`, so that a caller can report how far the calibration has
/// come (the binding's progress bar). `"apf-range"` flies the scenario once; the danger
/// calibrations fly [`calibration_flights`]. An invalid scenario counts 0 (the
/// calibration itself reports the error).
pub fn calibration_steps(scenario: &Scenario) -> u64 {
    if scenario.validate().is_err() {
        return 0;
    }
    let steps = |s: &Scenario| s.flight_steps().unwrap_or(0) as u64;
    match scenario.safety.calibration {
        Calibration::DangerWeighted | Calibration::DangerAnchored => {
            calibration_flights(scenario).iter().map(steps).sum()
        }
        Calibration::ApfRange => steps(scenario),
    }
}

/// The first frame (`"apf-range"`, module docs): the PCA, min–max scaled, of the rows
/// of one reference flight, every [`CALIBRATION_EVERY`]-th step.
pub fn calibrate_apf_range(scenario: &Scenario, options: &RunOptions<'_>) -> Result<SafetyModel> {
    let flight = fly_apf(scenario, CALIBRATION_EVERY, None, false, options)?;
    let m = flight.n_features;
    let rows = RowMajorView::new(&flight.rows, flight.rows.len() / m, m)?;
    let mut model = SafetyModel::fit(rows, scenario.safety.variance_threshold)?;
    model.calibration = Some(Calibration::ApfRange);
    Ok(model)
}

/// Fits a danger-calibrated frame (`"danger-weighted"` or `"danger-anchored"`) on the
/// reference flights of `flights` (flown in parallel; the result does not depend on the
/// number of threads): the pooled rows of every `stride`-th step of each flight (the
/// stride that keeps at most [`ROW_BUDGET`] rows) and their danger labels
/// ([`fit_scale`]), θ1 and θ2 from the first scenario.
pub fn calibrate_on(
    flights: &[Scenario],
    calibration: Calibration,
    options: &RunOptions<'_>,
) -> Result<SafetyModel> {
    if calibration == Calibration::ApfRange {
        return Err(FsapioError::Invalid {
            name: "calibration",
            problem: "apf-range is not fitted on flights; use calibrate".into(),
        });
    }
    let first = flights
        .first()
        .ok_or_else(|| FsapioError::Invalid { name: "scenarios", problem: "none given".into() })?;
    let mut total: usize = 0;
    for s in flights {
        s.validate()?;
        let steps = s.flight_steps()?;
        crate::limits::require_calibration_size(s.positions.len(), steps)?;
        total = total.saturating_add(s.positions.len().saturating_mul(steps + 1));
    }
    let stride = total.div_ceil(ROW_BUDGET).max(1);
    let flown: Vec<ApfFlight> =
        flights.par_iter().map(|s| fly_apf(s, stride, None, true, options)).collect::<Result<_>>()?;
    let m = flown[0].n_features;
    let params = &first.safety.indicators;
    let names = row_names(params, !first.obstacles.is_empty());
    let same_rows = |s: &Scenario| row_names(&s.safety.indicators, !s.obstacles.is_empty()) == names;
    if !flights.iter().all(same_rows) {
        return Err(FsapioError::Invalid {
            name: "scenarios",
            problem: "must all have obstacles or all have none, and share safety.columns (one row layout)"
                .into(),
        });
    }
    let rows: Vec<f64> = flown.iter().flat_map(|f| f.rows.iter().copied()).collect();
    let labels: Vec<bool> = flown.iter().flat_map(|f| f.labels.iter().copied()).collect();
    let thresholds = (first.safety.theta1, first.safety.theta2);
    let model = fit_scale(&rows, &labels, m, calibration, first.safety.variance_threshold, thresholds)?;
    Ok(model.with_feature_names(names))
}

/// A frame fitted on the scenario's initial snapshot alone (every drone's indicator
/// row at t = 0), for big swarms where [`calibrate`]'s flights cost more than the
/// experiment: the benchmarks and `examples/swarm_step.rs` use it.
pub fn snapshot_frame(scenario: &Scenario) -> Result<SafetyModel> {
    scenario.validate()?;
    let params = &scenario.safety.indicators;
    let (p, v) = (&scenario.positions[..], &scenario.velocities[..]);
    let mut lists = NeighborLists::default();
    lists.rebuild(p, params.perception_radius, params.max_neighbors);
    let indicators = indicators_from_neighbors(p, v, &lists, params);
    let field = ObstacleField::new(scenario.obstacle_list()?);
    let rows = indicator_rows(&indicators, (p, v), &lists, &field, params);
    let n = p.len();
    let m = row_width(params, !field.is_empty());
    let model = SafetyModel::fit(RowMajorView::new(&rows, n, m)?, scenario.safety.variance_threshold)?;
    Ok(model.with_feature_names(row_names(params, !field.is_empty())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibration_flights_jitter_the_starts_within_a_conflict_distance_and_keep_the_world() {
        let scenario = Scenario::corridor(5, 200.0, 0, 0.0);
        let flights = calibration_flights(&scenario);
        assert_eq!(flights.len(), MAX_FLIGHTS);
        assert_eq!(flights[0].positions, scenario.positions);
        let d = scenario.metrics.conflict_distance;
        for copy in &flights[1..] {
            assert_eq!(copy.obstacles, scenario.obstacles);
            assert_ne!(copy.positions, scenario.positions);
            for (p, q) in copy.positions.iter().zip(&scenario.positions) {
                let shift = p - q;
                assert!(shift.x.abs() <= d && shift.y.abs() <= d && shift.z == 0.0, "{shift:?}");
            }
        }
    }
}
