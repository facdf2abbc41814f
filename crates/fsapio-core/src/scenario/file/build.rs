//! Building a [`Scenario`] from the typed entries of a file: drones, formations and
//! their groups in the order the format defines, then every parameter the sections
//! give, over the defaults. Checks here are those only a file can fail (a member index that no
//! `[[drones]]` entry defines, a cruise speed given twice); the scenario's own rules
//! are [`Scenario::validate`]'s.

use super::format::{at, FileResult, ScenarioFileError, SCENARIO_FORMAT_VERSION};
use super::read::{Coordinates, FormationEntry, Number, ScenarioFile};
use super::sections::Assignments;
use crate::math::Vector;
use crate::scenario::{Scenario, DEFAULT_CRUISE_SPEED};
use crate::world::guidance::Group;
use crate::world::obstacles::Cylinder;

fn number(value: Option<Number>) -> Option<f64> {
    value.map(|n| n.0)
}

/// A cruise speed, m/s: the given one (> 0) or the default.
fn cruise_speed(key: String, value: Option<Number>) -> FileResult<f64> {
    let speed = number(value).unwrap_or(DEFAULT_CRUISE_SPEED);
    if speed > 0.0 {
        Ok(speed)
    } else {
        Err(at(key, format!("must be > 0; got {speed}")))
    }
}

/// A drone's body radius, m: > 0 and at most [`crate::math::COORDINATE_LIMIT`].
fn body_radius(key: String, Number(value): Number) -> FileResult<f64> {
    if value > 0.0 && value <= crate::math::COORDINATE_LIMIT {
        Ok(value)
    } else {
        Err(at(key, format!("must be > 0 and at most 1e9 (m); got {value}")))
    }
}

/// A length of an obstacle, m (> 0).
fn length(key: String, Number(value): Number) -> FileResult<f64> {
    if value > 0.0 {
        Ok(value)
    } else {
        Err(at(key, format!("must be > 0; got {value}")))
    }
}

/// The scenario the file describes, with the `parameters` its sections set, and the
/// number of its `[[drones]]` entries (the drones that formations create come after them).
pub(super) fn build(file: ScenarioFile, parameters: Assignments) -> FileResult<(Scenario, usize)> {
    if let Some(version) = file.format {
        if version.0 != SCENARIO_FORMAT_VERSION {
            return Err(at(
                "format",
                format!("unsupported version {}; this fsapio reads version 1", version.0),
            ));
        }
    }
    let name = file.name()?;
    let explicit = file.drones.len();
    let mut positions: Vec<Vector> = file.drones.iter().map(|d| d.position.vector()).collect();
    let mut velocities: Vec<Vector> =
        file.drones.iter().map(|d| d.velocity.map_or_else(Vector::zeros, Coordinates::vector)).collect();
    let mut radii = file
        .drones
        .iter()
        .enumerate()
        .map(|(i, d)| d.radius.map(|r| body_radius(format!("drones[{i}].radius"), r)).transpose())
        .collect::<FileResult<Vec<Option<f64>>>>()?;
    let mut cooperative: Vec<bool> = file.drones.iter().map(|d| d.cooperative.unwrap_or(true)).collect();
    let mut own_goals = Vec::with_capacity(explicit);
    for (i, drone) in file.drones.iter().enumerate() {
        let key = format!("drones[{i}].cruise_speed");
        own_goals.push(match drone.goal {
            Some(goal) => Some((goal.vector(), cruise_speed(key, drone.cruise_speed)?)),
            None if drone.cruise_speed.is_some() => {
                return Err(at(key, "only allowed with goal (a formation's speed is its own)"))
            }
            None => None,
        });
    }

    let mut owner: Vec<Option<usize>> = vec![None; explicit];
    let mut groups = Vec::with_capacity(file.formations.len() + explicit);
    for (k, formation) in file.formations.iter().enumerate() {
        let mut group = formation_group(k, formation)?;
        match &formation.members {
            Some(members) => {
                for (j, member) in members.iter().enumerate() {
                    let key = format!("formations[{k}].members[{j}]");
                    let i = usize::try_from(member.0).unwrap_or(usize::MAX);
                    match owner.get(i) {
                        None => {
                            return Err(at(
                                key,
                                format!(
                                    "drone {} does not exist; [[drones]] defines {explicit} (0 to {})",
                                    member.0,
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
                    if own_goals[i].is_some() {
                        return Err(at(
                            key,
                            format!("drone {i} has its own goal; give it a goal or a formation, not both"),
                        ));
                    }
                    group.members.push(i);
                }
            }
            None => {
                let given = match &formation.radii {
                    Some(given) => given
                        .iter()
                        .enumerate()
                        .map(|(j, &r)| body_radius(format!("formations[{k}].radii[{j}]"), r).map(Some))
                        .collect::<FileResult<Vec<_>>>()?,
                    None => vec![None; group.slots.len()],
                };
                radii.extend(given);
                match &formation.cooperative {
                    Some(flags) => cooperative.extend(flags),
                    None => cooperative.extend(std::iter::repeat_n(true, group.slots.len())),
                }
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
        groups.push(group);
    }
    for (i, goal) in own_goals.into_iter().enumerate() {
        match (goal, owner[i]) {
            (Some((goal, cruise_speed)), _) => groups.push(Group {
                start: positions[i],
                goal,
                cruise_speed,
                members: vec![i],
                slots: vec![Vector::zeros()],
            }),
            (None, None) => return Err(at(
                format!("drones[{i}]"),
                "has no goal and is in no formation (give it a goal, or list it in a formation's members)",
            )),
            (None, Some(_)) => {}
        }
    }
    if positions.is_empty() {
        return Err(ScenarioFileError {
            key: None,
            problem: "the scenario has no drones (add [[drones]] or [[formations]])".into(),
        });
    }
    let obstacles = file
        .obstacles
        .iter()
        .enumerate()
        .map(|(k, o)| {
            Ok(Cylinder {
                center_x: o.center.0[0],
                center_y: o.center.0[1],
                radius: length(format!("obstacles[{k}].radius"), o.radius)?,
                height: length(format!("obstacles[{k}].height"), o.height)?,
            })
        })
        .collect::<FileResult<Vec<_>>>()?;
    let mut scenario = Scenario::new(&name, positions, velocities, groups, obstacles);
    if radii.iter().any(Option::is_some) {
        scenario.radii = radii;
    }
    if cooperative.iter().any(|&c| !c) {
        scenario.cooperative = cooperative;
    }
    apply_parameters(&mut scenario, parameters)?;
    Ok((scenario, explicit))
}

/// A formation's group, members still to be filled in.
fn formation_group(k: usize, formation: &FormationEntry) -> FileResult<Group> {
    let cruise_speed = cruise_speed(format!("formations[{k}].cruise_speed"), formation.cruise_speed)?;
    if formation.slots.is_empty() {
        return Err(at(format!("formations[{k}].slots"), "must hold at least one slot"));
    }
    if let Some(radii) = &formation.radii {
        if formation.members.is_some() {
            return Err(at(
                format!("formations[{k}].radii"),
                "only allowed without members (a member's radius is its [[drones]] entry's `radius`)",
            ));
        }
        if radii.len() != formation.slots.len() {
            return Err(at(
                format!("formations[{k}].radii"),
                format!(
                    "has {} radii but slots has {}; give one radius per slot",
                    radii.len(),
                    formation.slots.len()
                ),
            ));
        }
    }
    if let Some(flags) = &formation.cooperative {
        if formation.members.is_some() {
            return Err(at(
                format!("formations[{k}].cooperative"),
                "only allowed without members (a member's flag is its [[drones]] entry's `cooperative`)",
            ));
        }
        if flags.len() != formation.slots.len() {
            return Err(at(
                format!("formations[{k}].cooperative"),
                format!(
                    "has {} flags but slots has {}; give one flag per slot",
                    flags.len(),
                    formation.slots.len()
                ),
            ));
        }
    }
    if let Some(members) = &formation.members {
        if members.len() != formation.slots.len() {
            return Err(at(
                format!("formations[{k}].members"),
                format!(
                    "has {} drones but slots has {}; give one slot per member",
                    members.len(),
                    formation.slots.len()
                ),
            ));
        }
    }
    Ok(Group {
        start: formation.start.vector(),
        goal: formation.goal.vector(),
        cruise_speed,
        members: Vec::new(),
        slots: formation.slots.iter().map(|s| s.vector()).collect(),
    })
}

/// Sets every parameter the file gives (the others keep their defaults).
fn apply_parameters(scenario: &mut Scenario, parameters: Assignments) -> FileResult<()> {
    for (parameter, value) in parameters {
        parameter.set(scenario, value).map_err(|e| at(parameter.name, super::format::problem_of(&e)))?;
    }
    Ok(())
}
