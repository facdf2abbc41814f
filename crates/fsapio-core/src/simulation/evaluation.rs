//! Scoring trajectories that fsapio did not fly: the indicators, safety scores, zones
//! and the full metrics of docs/method.md §6 for recorded positions and velocities — for an
//! outside method (ORCA) or a real flight log — in a given frozen frame.

use crate::error::{FsapioError, Result};
use crate::math::Vector;
use crate::metrics::run::{MetricsAccumulator, StepObservation};
use crate::safety::assessment::Assessment;
use crate::safety::indicators::require_bounded_vectors;
use crate::safety::model::SafetyModel;
use crate::safety::rows::row_width;
use crate::safety::zones::ZoneThresholds;
use crate::scenario::Scenario;
use crate::simulation::options::RunOptions;
use crate::simulation::recording::{RecordedArrays, Recording};
use crate::world::guidance::Guidance;
use crate::world::obstacles::ObstacleField;
use std::collections::BTreeMap;

/// Evaluates a trajectory of T steps: `positions[t]` and `velocities[t]` hold the N
/// drones at `times[t]` (strictly increasing). The scenario supplies the obstacles,
/// the targets (for formation error and arrival), the body radii of the collision
/// metrics ([`Scenario::radii`]), the thresholds and parameters. The
/// recording holds every step and every array (`options.record` is not read);
/// `options.before_step()` is called before every step.
pub fn evaluate_trajectory(
    scenario: &Scenario,
    model: &SafetyModel,
    times: &[f64],
    positions: &[Vec<Vector>],
    velocities: &[Vec<Vector>],
    options: &RunOptions<'_>,
) -> Result<(Recording, BTreeMap<String, f64>)> {
    scenario.validate()?;
    let n = scenario.positions.len();
    if positions.len() != times.len() || velocities.len() != times.len() {
        return Err(FsapioError::Invalid {
            name: "positions",
            problem: format!(
                "{} position and {} velocity snapshots for {} times",
                positions.len(),
                velocities.len(),
                times.len()
            ),
        });
    }
    crate::error::require_snapshot_times("times", times)?;
    let field = ObstacleField::new(scenario.obstacle_list()?);
    let m = row_width(&scenario.safety.indicators, !field.is_empty());
    crate::simulation::frame::check::require_frame_fits(model, scenario)?;
    let thresholds = ZoneThresholds::new(scenario.safety.theta1, scenario.safety.theta2)?;
    let guidance = Guidance::new(scenario.groups.clone());
    let params = scenario.safety.indicators;
    let mut metrics = MetricsAccumulator::new(
        scenario.metrics,
        params.perception_radius,
        guidance.final_targets(n),
        scenario.radii(),
    );
    let mut recording = Recording { n_indicators: m, arrays: RecordedArrays::ALL, ..Recording::default() };
    let mut targets = vec![Vector::zeros(); n];
    let mut target_velocities = vec![Vector::zeros(); n];
    let mut assessment = Assessment::default();
    for (t, ((&time, p), v)) in times.iter().zip(positions).zip(velocities).enumerate() {
        options.before_step()?;
        if p.len() != n || v.len() != n {
            return Err(FsapioError::Invalid {
                name: "positions",
                problem: format!("step {t} has {} drones; the scenario has {n}", p.len().min(v.len())),
            });
        }
        require_bounded_vectors("positions", p)?;
        require_bounded_vectors("velocities", v)?;
        guidance.targets_at(time, &mut targets, &mut target_velocities);
        assessment.try_assess(p, v, &field, &params, model, &thresholds)?;
        let Assessment { neighbors, indicators, scores, zones, .. } = &assessment;
        metrics.observe(&StepObservation {
            time,
            positions: p,
            velocities: v,
            targets: &targets,
            neighbors,
            obstacles: &field,
            indicators,
            scores,
            zones,
            complete_lists: neighbors.complete_within(0.0).then_some(neighbors),
        });
        recording.push(time, p, v, &assessment);
    }
    Ok((recording, metrics.finish()))
}
