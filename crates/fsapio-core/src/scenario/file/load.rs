//! Reading a whole scenario file: parse, build, check the parameters, the starts and
//! the scenario, every error keyed by the file's dotted path.

use super::format::{at, keyed, FileResult, ScenarioFileError};
use super::{build, read};
use crate::scenario::Scenario;
use crate::world::obstacles::ObstacleField;

impl Scenario {
    /// Reads a scenario file (TOML, see the module docs); the error names the key.
    pub fn from_toml(text: &str) -> Result<Scenario, ScenarioFileError> {
        let (file, parameters) = read::parse(text)?;
        let (scenario, explicit) = build::build(file, parameters)?;
        scenario.validate_parameters().map_err(keyed)?;
        check_geometry(&scenario, explicit)?;
        scenario.validate().map_err(keyed)?;
        Ok(scenario)
    }
}

/// The key of drone i's position: in `[[drones]]`, or in the formation that made it.
fn position_key(scenario: &Scenario, explicit: usize, i: usize) -> String {
    if i < explicit {
        return format!("drones[{i}].position");
    }
    for (k, group) in scenario.groups.iter().enumerate() {
        if let Some(j) = group.members.iter().position(|&m| m == i) {
            return format!("formations[{k}].slots[{j}]");
        }
    }
    format!("drones[{i}].position")
}

/// Overlapping starts and drones inside (or touching) a cylinder.
fn check_geometry(scenario: &Scenario, explicit: usize) -> FileResult<()> {
    let radii = scenario.radii();
    let p = &scenario.positions;
    if let Some(overlap) = crate::scenario::validate::first_overlap(p, &radii) {
        return Err(at(position_key(scenario, explicit, overlap.j), overlap.to_string()));
    }
    let obstacles =
        scenario.obstacle_list().map_err(|e| ScenarioFileError { key: None, problem: e.to_string() })?;
    let field = ObstacleField::new(obstacles);
    for (i, position) in p.iter().enumerate() {
        let body = radii[i];
        let mut nearest: Option<(usize, f64)> = None;
        field.for_each_within(position, body, |k, proximity| {
            if nearest.is_none_or(|(j, c)| (proximity.clearance, k) < (c, j)) {
                nearest = Some((k, proximity.clearance));
            }
        });
        if let Some((k, clearance)) = nearest {
            return Err(at(
                position_key(scenario, explicit, i),
                format!(
                    "drone {i} starts inside obstacles[{k}] (clearance {clearance:.3} m ≤ body radius {body} m)"
                ),
            ));
        }
    }
    Ok(())
}
