//! Scenario files: a [`Scenario`] written as TOML and read back, every field checked.
//!
//! The format (documented for users in `docs/scenario-format.md`; lengths in m, speeds
//! in m/s, times in s):
//!
//! ```toml
//! format = 1                  # optional; the only version so far
//! name = "mine"               # default "custom"
//!
//! [sim]                       # any dotted parameter `sim.*`, `safety.*`, `apf.*`,
//! duration = 250.0            # `metrics.*`, `optimiser.*` by its last part; the
//! [safety]                    # others keep the paper's values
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
//!
//! [[formations]]              # a virtual leader flying start → goal with slots
//! start = [0.0, 100.0, 60.0]
//! goal = [2000.0, 100.0, 60.0]
//! cruise_speed = 10.0         # default 10
//! slots = [[0.0, 0.0, 0.0], [-30.0, 30.0, 0.0]]   # leader frame: x forward, y left
//! members = [1, 2]            # drone indices; without `members` the formation
//!                             # creates its drones at the slots, flying at cruise speed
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
//! scenario, bit for bit) and falls back to formations only when the scenario's group
//! order cannot be expressed with per-drone goals.
//!
//! Validation goes beyond [`Scenario::validate`]: two drones closer than twice the
//! body radius (`metrics.body_radius`) at the start, or a drone whose clearance from
//! a cylinder is at most the body radius, are errors. Every error names the key as a
//! dotted path with 0-based indices (`drones[2].position`, `formations[0].members[3]`).

use crate::error::FsapioError;
use crate::math::Vector;
use crate::math::COORDINATE_LIMIT;
use crate::scenario::parameters::{CHOICE_NAMES, PARAMETER_NAMES};
use crate::scenario::Scenario;
use crate::world::guidance::Group;
use crate::world::obstacles::{Cylinder, ObstacleField};
use thiserror::Error;

mod write;
use toml::{Table, Value};

/// The format version written in `format = …`.
pub const SCENARIO_FORMAT_VERSION: i64 = 1;

/// Parameter sections of the file, in the order they are written.
const SECTIONS: [&str; 6] = ["sim", "safety", "apf", "metrics", "optimiser", "filter"];

/// Every key allowed at the top of the file.
const TOP_LEVEL_KEYS: [&str; 11] = [
    "format",
    "name",
    "drones",
    "formations",
    "obstacles",
    "sim",
    "safety",
    "apf",
    "metrics",
    "optimiser",
    "filter",
];

/// Parameters held as whole numbers in the file (the others are floats, except
/// `safety.per_snapshot`, a boolean).
const INTEGER_PARAMETERS: [&str; 4] = [
    "safety.max_neighbors",
    "optimiser.population",
    "optimiser.map_compass_iters",
    "optimiser.landmark_iters",
];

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

fn type_name(value: &Value) -> &'static str {
    match value {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

fn wrong_type(key: &str, expected: &str, found: &Value) -> ScenarioFileError {
    at(key, format!("expected {expected}; got {}", type_name(found)))
}

/// One TOML table being read: every key must be taken, the rest is "unknown".
struct Fields<'a> {
    path: String,
    table: &'a Table,
}

impl<'a> Fields<'a> {
    fn new(path: &str, value: &'a Value, known: &'static [&'static str]) -> FileResult<Self> {
        match value {
            Value::Table(table) => Self::of(path, table, known),
            other => Err(wrong_type(path, "a table", other)),
        }
    }

    fn of(path: &str, table: &'a Table, known: &'static [&'static str]) -> FileResult<Self> {
        let fields = Self { path: path.to_string(), table };
        for key in table.keys() {
            if !known.contains(&key.as_str()) {
                return Err(at(
                    fields.key(key),
                    format!("unknown key; expected one of {}", known.join(", ")),
                ));
            }
        }
        Ok(fields)
    }

    fn key(&self, name: &str) -> String {
        if self.path.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.path)
        }
    }

    fn get(&self, name: &str) -> Option<&'a Value> {
        self.table.get(name)
    }

    fn number(&self, name: &str) -> FileResult<Option<f64>> {
        self.get(name).map(|v| number(&self.key(name), v)).transpose()
    }

    fn vector(&self, name: &str) -> FileResult<Option<Vector>> {
        self.get(name).map(|v| vector3(&self.key(name), v)).transpose()
    }

    fn required_vector(&self, name: &str) -> FileResult<Vector> {
        self.vector(name)?.ok_or_else(|| at(self.key(name), "missing (an array of 3 numbers)"))
    }
}

fn number(key: &str, value: &Value) -> FileResult<f64> {
    let x = match value {
        Value::Float(x) => *x,
        Value::Integer(i) => *i as f64,
        other => return Err(wrong_type(key, "a number", other)),
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(at(key, format!("must be finite; got {x}")))
    }
}

fn numbers(key: &str, value: &Value, length: usize) -> FileResult<Vec<f64>> {
    let Value::Array(items) = value else {
        return Err(wrong_type(key, &format!("an array of {length} numbers"), value));
    };
    if items.len() != length {
        return Err(at(key, format!("expected an array of {length} numbers; got {} elements", items.len())));
    }
    items
        .iter()
        .enumerate()
        .map(|(k, item)| {
            let key = format!("{key}[{k}]");
            let x = number(&key, item)?;
            if x.abs() > COORDINATE_LIMIT {
                return Err(at(key, format!("must be within ±{COORDINATE_LIMIT:e} (m, m/s); got {x:e}")));
            }
            Ok(x)
        })
        .collect()
}

fn vector3(key: &str, value: &Value) -> FileResult<Vector> {
    let v = numbers(key, value, 3)?;
    Ok(Vector::new(v[0], v[1], v[2]))
}

fn array_of<'a>(key: &str, value: &'a Value, what: &str) -> FileResult<&'a [Value]> {
    match value {
        Value::Array(items) => Ok(items),
        other => Err(wrong_type(key, what, other)),
    }
}

/// What one `[[formations]]` entry says.
struct FormationEntry {
    group: Group,
    members: Option<Vec<usize>>,
}

/// What one `[[drones]]` entry says.
struct DroneEntry {
    position: Vector,
    velocity: Vector,
    goal: Option<(Vector, f64)>,
}

fn read_drone(key: &str, value: &Value) -> FileResult<DroneEntry> {
    let f = Fields::new(key, value, &["position", "velocity", "goal", "cruise_speed"])?;
    let position = f.required_vector("position")?;
    let velocity = f.vector("velocity")?.unwrap_or_else(Vector::zeros);
    let speed = f.number("cruise_speed")?;
    let goal = f.vector("goal")?;
    if goal.is_none() && speed.is_some() {
        return Err(at(f.key("cruise_speed"), "only allowed with goal (a formation's speed is its own)"));
    }
    let goal = match goal {
        Some(g) => {
            let speed = speed.unwrap_or(10.0);
            require_positive(&f.key("cruise_speed"), speed)?;
            Some((g, speed))
        }
        None => None,
    };
    Ok(DroneEntry { position, velocity, goal })
}

fn require_positive(key: &str, value: f64) -> FileResult<()> {
    if value > 0.0 {
        Ok(())
    } else {
        Err(at(key, format!("must be > 0; got {value}")))
    }
}

fn read_formation(key: &str, value: &Value) -> FileResult<FormationEntry> {
    let f = Fields::new(key, value, &["start", "goal", "cruise_speed", "slots", "members"])?;
    let start = f.required_vector("start")?;
    let goal = f.required_vector("goal")?;
    let cruise_speed = f.number("cruise_speed")?.unwrap_or(10.0);
    require_positive(&f.key("cruise_speed"), cruise_speed)?;
    let slots_key = f.key("slots");
    let slots = f.get("slots").ok_or_else(|| at(&slots_key, "missing (an array of [x, y, z] offsets)"))?;
    let slots: Vec<Vector> = array_of(&slots_key, slots, "an array of [x, y, z] offsets")?
        .iter()
        .enumerate()
        .map(|(k, s)| vector3(&format!("{slots_key}[{k}]"), s))
        .collect::<FileResult<_>>()?;
    if slots.is_empty() {
        return Err(at(slots_key, "must hold at least one slot"));
    }
    let members = match f.get("members") {
        None => None,
        Some(value) => {
            let members_key = f.key("members");
            let items = array_of(&members_key, value, "an array of drone indices")?;
            if items.len() != slots.len() {
                return Err(at(
                    members_key,
                    format!(
                        "has {} drones but slots has {}; give one slot per member",
                        items.len(),
                        slots.len()
                    ),
                ));
            }
            let indices = items
                .iter()
                .enumerate()
                .map(|(k, item)| match item {
                    Value::Integer(i) if *i >= 0 => Ok(*i as usize),
                    Value::Integer(i) => {
                        Err(at(format!("{members_key}[{k}]"), format!("must be >= 0; got {i}")))
                    }
                    other => {
                        Err(wrong_type(&format!("{members_key}[{k}]"), "a drone index (integer)", other))
                    }
                })
                .collect::<FileResult<_>>()?;
            Some(indices)
        }
    };
    Ok(FormationEntry { group: Group { start, goal, cruise_speed, members: Vec::new(), slots }, members })
}

fn read_obstacle(key: &str, value: &Value) -> FileResult<Cylinder> {
    let f = Fields::new(key, value, &["center", "radius", "height"])?;
    let center_key = f.key("center");
    let center = f.get("center").ok_or_else(|| at(&center_key, "missing (an array of 2 numbers, [x, y])"))?;
    let center = numbers(&center_key, center, 2)?;
    let read = |name: &str| -> FileResult<f64> {
        let value = f.number(name)?.ok_or_else(|| at(f.key(name), "missing (a number, m)"))?;
        require_positive(&f.key(name), value)?;
        Ok(value)
    };
    Ok(Cylinder {
        center_x: center[0],
        center_y: center[1],
        radius: read("radius")?,
        height: read("height")?,
    })
}

/// Sets the parameters of one `[section]`, checking each against the rules of
/// [`Scenario::validate`] on its own (θ1 < θ2 is checked once both are set).
fn read_section(scenario: &mut Scenario, section: &str, value: &Value) -> FileResult<()> {
    let Value::Table(table) = value else {
        return Err(wrong_type(section, "a table", value));
    };
    let reference = Scenario::paper(0, 0.0);
    for (name, value) in table {
        let key = format!("{section}.{name}");
        if CHOICE_NAMES.contains(&key.as_str()) {
            let Value::String(text) = value else {
                let values = crate::scenario::parameters::choice_values(&key)
                    .map(|v| v.join(", "))
                    .unwrap_or_default();
                return Err(wrong_type(&key, &format!("a string (one of {values})"), value));
            };
            scenario.set_choice(&key, text).map_err(|e| at(&key, problem_of(&e)))?;
            continue;
        }
        let Some(&dotted) = PARAMETER_NAMES.iter().find(|n| **n == key && !n.starts_with("guidance.")) else {
            let known: Vec<&str> = PARAMETER_NAMES
                .iter()
                .chain(&CHOICE_NAMES)
                .filter_map(|n| n.strip_prefix(section).and_then(|rest| rest.strip_prefix('.')))
                .collect();
            return Err(at(key, format!("unknown key; expected one of {}", known.join(", "))));
        };
        let x = if dotted == "safety.per_snapshot" || dotted == "filter.cbf" {
            match value {
                Value::Boolean(b) => f64::from(u8::from(*b)),
                other => return Err(wrong_type(&key, "a boolean", other)),
            }
        } else if INTEGER_PARAMETERS.contains(&dotted) {
            match value {
                Value::Integer(i) if *i >= 0 => *i as f64,
                Value::Integer(i) => return Err(at(key, format!("must be >= 0; got {i}"))),
                other => return Err(wrong_type(&key, "an integer", other)),
            }
        } else {
            number(&key, value)?
        };
        scenario.set_parameter(dotted, x).map_err(|e| at(&key, problem_of(&e)))?;
        let mut probe = reference.clone();
        probe.set_parameter(dotted, x).map_err(|e| at(&key, problem_of(&e)))?;
        if dotted == "safety.theta1" || dotted == "safety.theta2" {
            if !(0.0..=1.0).contains(&x) {
                return Err(at(key, format!("must be in [0, 1]; got {x}")));
            }
        } else if let Err(e) = probe.validate() {
            return Err(at(key, problem_of(&e)));
        }
    }
    Ok(())
}

impl Scenario {
    /// Reads a scenario file (TOML, see the module docs); the error names the key.
    pub fn from_toml(text: &str) -> Result<Scenario, ScenarioFileError> {
        let root: Table = toml::from_str(text).map_err(|e| syntax_error(text, &e))?;
        let f = Fields::of("", &root, &TOP_LEVEL_KEYS)?;
        if let Some(format) = f.get("format") {
            match format {
                Value::Integer(SCENARIO_FORMAT_VERSION) => {}
                Value::Integer(v) => {
                    return Err(at("format", format!("unsupported version {v}; this fsapio reads version 1")))
                }
                other => return Err(wrong_type("format", "an integer", other)),
            }
        }
        let name = match f.get("name") {
            None => "custom".to_string(),
            Some(Value::String(s)) if !s.trim().is_empty() => s.clone(),
            Some(Value::String(_)) => return Err(at("name", "must not be empty")),
            Some(other) => return Err(wrong_type("name", "a string", other)),
        };
        let entries = |name: &str| -> FileResult<&[Value]> {
            match f.get(name) {
                None => Ok(&[]),
                Some(v) => array_of(name, v, &format!("an array of tables ([[{name}]])")),
            }
        };
        let drones: Vec<DroneEntry> = entries("drones")?
            .iter()
            .enumerate()
            .map(|(i, v)| read_drone(&format!("drones[{i}]"), v))
            .collect::<FileResult<_>>()?;
        let mut formations: Vec<FormationEntry> = entries("formations")?
            .iter()
            .enumerate()
            .map(|(k, v)| read_formation(&format!("formations[{k}]"), v))
            .collect::<FileResult<_>>()?;
        let obstacles: Vec<Cylinder> = entries("obstacles")?
            .iter()
            .enumerate()
            .map(|(k, v)| read_obstacle(&format!("obstacles[{k}]"), v))
            .collect::<FileResult<_>>()?;

        let mut positions: Vec<Vector> = drones.iter().map(|d| d.position).collect();
        let mut velocities: Vec<Vector> = drones.iter().map(|d| d.velocity).collect();
        let explicit = drones.len();
        let mut owner: Vec<Option<usize>> = vec![None; explicit];
        for (k, formation) in formations.iter_mut().enumerate() {
            let group = &mut formation.group;
            match &formation.members {
                Some(members) => {
                    for (j, &i) in members.iter().enumerate() {
                        let key = format!("formations[{k}].members[{j}]");
                        match owner.get(i) {
                            None => {
                                return Err(at(
                                    key,
                                    format!(
                                        "drone {i} does not exist; [[drones]] defines {explicit} (0 to {})",
                                        explicit.saturating_sub(1)
                                    ),
                                ))
                            }
                            Some(Some(other)) => {
                                return Err(at(
                                    key,
                                    format!("drone {i} is already a member of formations[{other}]"),
                                ))
                            }
                            Some(None) => owner[i] = Some(k),
                        }
                        if drones[i].goal.is_some() {
                            return Err(at(
                                key,
                                format!(
                                    "drone {i} has its own goal; give it a goal or a formation, not both"
                                ),
                            ));
                        }
                    }
                    group.members = members.clone();
                }
                None => {
                    let rotation = group.rotation();
                    let route = group.goal - group.start;
                    let heading = if route.norm() > 0.0 { route.normalize() } else { Vector::zeros() };
                    for slot in &group.slots {
                        group.members.push(positions.len());
                        positions.push(group.start + rotation * slot);
                        velocities.push(heading * group.cruise_speed);
                    }
                }
            }
        }
        let mut groups: Vec<Group> = formations.into_iter().map(|f| f.group).collect();
        for (i, drone) in drones.iter().enumerate() {
            match (drone.goal, owner[i]) {
                (Some((goal, cruise_speed)), _) => groups.push(Group {
                    start: drone.position,
                    goal,
                    cruise_speed,
                    members: vec![i],
                    slots: vec![Vector::zeros()],
                }),
                (None, None) => {
                    return Err(at(
                        format!("drones[{i}]"),
                        "has no goal and is in no formation (give it a goal, or list it in a formation's members)",
                    ))
                }
                (None, Some(_)) => {}
            }
        }
        if positions.is_empty() {
            return Err(ScenarioFileError {
                key: None,
                problem: "the scenario has no drones (add [[drones]] or [[formations]])".into(),
            });
        }

        let mut scenario = Scenario::new(&name, positions, velocities, groups, obstacles);
        for section in SECTIONS {
            if let Some(value) = f.get(section) {
                read_section(&mut scenario, section, value)?;
            }
        }
        if scenario.safety.theta1 >= scenario.safety.theta2 {
            return Err(at(
                "safety.theta1",
                format!(
                    "must be below safety.theta2; got theta1 = {}, theta2 = {}",
                    scenario.safety.theta1, scenario.safety.theta2
                ),
            ));
        }
        check_geometry(&scenario, explicit)?;
        scenario.validate().map_err(|e| ScenarioFileError { key: None, problem: e.to_string() })?;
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
    let body = scenario.metrics.body_radius;
    let p = &scenario.positions;
    for j in 0..p.len() {
        for i in 0..j {
            let distance = (p[j] - p[i]).norm();
            if distance < 2.0 * body {
                return Err(at(
                    position_key(scenario, explicit, j),
                    format!(
                        "drone {j} starts {distance} m from drone {i}, closer than 2 body radii ({} m)",
                        2.0 * body
                    ),
                ));
            }
        }
    }
    let obstacles =
        scenario.obstacle_list().map_err(|e| ScenarioFileError { key: None, problem: e.to_string() })?;
    let field = ObstacleField::new(obstacles);
    for (i, position) in p.iter().enumerate() {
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

fn syntax_error(text: &str, error: &toml::de::Error) -> ScenarioFileError {
    let message = error.message().trim().replace('\n', " ");
    let problem = match error.span() {
        Some(span) => {
            let mut start = span.start.min(text.len());
            while !text.is_char_boundary(start) {
                start -= 1;
            }
            let before = &text[..start];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("invalid TOML at line {line}, column {column}: {message}")
        }
        None => format!("invalid TOML: {message}"),
    };
    ScenarioFileError { key: None, problem }
}
