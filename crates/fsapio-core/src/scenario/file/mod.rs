//! Scenario files: a [`Scenario`] written as TOML and read back, every field checked.
//!
//! The format (documented for users in `docs/scenario-format.md`; lengths in m, speeds
//! in m/s, times in s):
//!
//! ```toml
//! format = 1                  # optional; the only version so far
//! name = "mine"               # default "custom"
//!
//! [sim]                       # any parameter of a file section (`sim.*`,
//! duration = 250.0            # `safety.*`, …: `crate::scenario::parameters`) by
//! [safety]                    # its last part; the others keep the paper's values
//! theta2 = 0.75
//! [apf]                       # a named choice is a string
//! field = "paper"
//! [optimiser]                 # a named choice is a string
//! cost = "score"
//!
//! [[drones]]                  # explicit drones, indexed 0, 1, … in file order
//! position = [0.0, 0.0, 60.0]
//! velocity = [10.0, 0.0, 0.0] # default [0, 0, 0]
//! goal = [2000.0, 0.0, 60.0]  # a drone of its own: its carrot flies position → goal
//! cruise_speed = 10.0         # with `goal` only (default 10)
//! radius = 3.0                # body radius, m (default `metrics.body_radius`)
//! cooperative = false         # flies its route and avoids no one (default true)
//!
//! [[formations]]              # a virtual leader flying start → goal with slots
//! start = [0.0, 100.0, 60.0]
//! goal = [2000.0, 100.0, 60.0]
//! cruise_speed = 10.0         # default 10
//! slots = [[0.0, 0.0, 0.0], [-30.0, 30.0, 0.0]]   # leader frame: x forward, y left
//! members = [1, 2]            # drone indices; without `members` the formation
//!                             # creates its drones at the slots, flying at cruise speed
//! # radii = [3.0, 2.0]        # without `members`: its drones' body radii, one per
//!                             # slot (a member's radius is its [[drones]] `radius`)
//! # cooperative = [true, false]  # without `members`: one flag per slot (default true)
//!
//! [[obstacles]]               # vertical cylinders standing on z = 0
//! center = [900.0, 10.0]
//! radius = 40.0
//! height = 200.0
//! ```
//!
//! Groups are built in this order: the formations in file order, then one group per
//! drone with a `goal`, in drone order. Drones a formation creates come after the
//! explicit ones, formation by formation. [`Scenario::to_toml`] writes every field
//! (floats shortest-round-trip, so [`Scenario::from_toml`] gives back an equal
//! scenario, bit for bit; a drone's `radius` only when it has one of its own and its
//! `cooperative = false` only when it does not cooperate, so a scenario without radii or
//! non-cooperative drones writes the file it always did) and falls back to formations only when the scenario's group
//! order cannot be expressed with per-drone goals.
//!
//! Reading goes in three steps: `read` parses the text into typed entries (the
//! parameter sections through the parameters' declarations, `sections`; the rest by
//! serde derive; unknown keys refused, each value's type and finiteness checked), `build`
//! makes the scenario from them, and the validation here runs the parameter structs'
//! own checks ([`Scenario::validate_parameters`]), then the geometry (two drones i, j
//! closer than r_i + r_j at the start, or a drone whose clearance from a cylinder is
//! at most its r_i; r the body radii, [`Scenario::radii`]), then the rest of
//! [`Scenario::validate`]. Every error names the key as a dotted path with 0-based
//! indices (`drones[2].position`, `formations[0].members[3]`, `safety.theta1`).

use crate::error::FsapioError;
use crate::scenario::parameters::find;
use crate::scenario::Scenario;
use crate::world::obstacles::ObstacleField;
use thiserror::Error;

mod build;
mod read;
mod sections;
mod value;
mod write;

/// The format version written in `format = …`.
pub const SCENARIO_FORMAT_VERSION: i64 = 1;

/// What is wrong with a scenario file: the key (a dotted path, `None` for the whole
/// file) and the problem, on one line.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{}{problem}", key.as_ref().map(|k| format!("{k}: ")).unwrap_or_default())]
pub struct ScenarioFileError {
    /// Dotted path of the offending key, e.g. `drones[2].position`.
    pub key: Option<String>,
    /// What is wrong with it.
    pub problem: String,
}

type FileResult<T> = std::result::Result<T, ScenarioFileError>;

fn at(key: impl Into<String>, problem: impl Into<String>) -> ScenarioFileError {
    ScenarioFileError { key: Some(key.into()), problem: problem.into() }
}

/// The message of a core error without the argument name it starts with.
fn problem_of(error: &FsapioError) -> String {
    match error {
        FsapioError::OutOfRange { value, requirement, .. } => {
            format!("must be {requirement}; got {}", crate::error::shown(value))
        }
        FsapioError::Invalid { problem, .. } => problem.clone(),
        other => other.to_string(),
    }
}

/// A core error as a file error: keyed by the dotted parameter it names, if any.
fn keyed(error: FsapioError) -> ScenarioFileError {
    let name = match &error {
        FsapioError::OutOfRange { name, .. } | FsapioError::Invalid { name, .. } => Some(*name),
        _ => None,
    };
    match name.filter(|n| find(n).is_some()) {
        Some(name) => at(name, problem_of(&error)),
        None => ScenarioFileError { key: None, problem: error.to_string() },
    }
}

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
    for j in 0..p.len() {
        for i in 0..j {
            let distance = (p[j] - p[i]).norm();
            let contact = radii[i] + radii[j];
            if distance < contact {
                return Err(at(
                    position_key(scenario, explicit, j),
                    format!(
                        "drone {j} starts {distance} m from drone {i}, closer than their body radii r_{i} + r_{j} ({contact} m)"
                    ),
                ));
            }
        }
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
