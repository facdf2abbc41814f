//! Writing a scenario file: [`Scenario::to_toml`] (the format is in the parent
//! module's docs). Floats are written shortest-round-trip (Rust's `{:?}`), so reading
//! the text back gives the same bits.

use super::format::SCENARIO_FORMAT_VERSION;
use crate::math::Vector;
use crate::scenario::parameters::{file_sections, Kind, Parameter, Value, PARAMETERS};
use crate::scenario::Scenario;
use crate::world::guidance::Group;
use std::fmt::Write as _;

/// A float as TOML, shortest round trip (`0.05`, `200.0`, `1e-7`, `inf`, `nan`).
fn float(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else {
        format!("{x:?}")
    }
}

fn vector(v: &Vector) -> String {
    format!("[{}, {}, {}]", float(v.x), float(v.y), float(v.z))
}

/// A parameter's value as the file writes it, and its comment: what it is, its unit,
/// what 0 means for a count that allows none, a named choice's values.
fn entry(parameter: &Parameter, scenario: &Scenario) -> (String, String) {
    let mut comment = parameter.doc.to_string();
    if !parameter.unit.is_empty() {
        let _ = write!(comment, ", {}", parameter.unit);
    }
    let text = match parameter.value(scenario) {
        Value::Real(x) => float(x),
        Value::Count(k) => k.to_string(),
        Value::Flag(on) => on.to_string(),
        Value::Choice(name) => toml_string(name),
    };
    match parameter.kind {
        Kind::Count { none: Some(none), .. } => {
            let _ = write!(comment, "; 0: {none}");
        }
        Kind::Choice(values) => {
            let _ = write!(comment, "; one of {}", values.join(", "));
        }
        _ => {}
    }
    (text, comment)
}

/// For each group, whether it is written as a drone's own `goal`: the trailing run of
/// single-drone groups (slot 0, starting at the drone) in increasing drone order, the
/// order [`Scenario::from_toml`] rebuilds; every other group is written as a formation.
fn drone_goals(scenario: &Scenario) -> Vec<bool> {
    let own = |g: &Group| {
        g.members.len() == 1
            && g.slots[0] == Vector::zeros()
            && scenario.positions.get(g.members[0]).is_some_and(|p| *p == g.start)
    };
    // Formations first, then drones' own goals in increasing drone order.
    let first_own = scenario.groups.iter().position(&own).unwrap_or(scenario.groups.len());
    let tail = &scenario.groups[first_own..];
    let expressible = tail.iter().all(own) && tail.windows(2).all(|w| w[0].members[0] < w[1].members[0]);
    let mut goal = vec![false; scenario.groups.len()];
    if expressible {
        for flag in goal.iter_mut().skip(first_own) {
            *flag = true;
        }
    }
    goal
}

impl Scenario {
    /// The scenario as a scenario file: every parameter (with what it is and its unit
    /// as a comment, from its declaration),
    /// every drone, group and cylinder; [`Scenario::from_toml`] reads it back equal.
    pub fn to_toml(&self) -> String {
        let mut out = String::new();
        let w = &mut out;
        let _ =
            writeln!(w, "# fsapio scenario file (docs/scenario-format.md). Lengths m, speeds m/s, times s.");
        let _ = writeln!(w, "format = {SCENARIO_FORMAT_VERSION}");
        let _ = writeln!(w, "name = {}", toml_string(&self.name));
        for section in file_sections() {
            let _ = writeln!(w, "\n[{section}]");
            for parameter in PARAMETERS.iter().filter(|p| p.in_file && p.section() == section) {
                let (text, comment) = entry(parameter, self);
                let _ = writeln!(w, "{} = {text}  # {comment}", parameter.key());
            }
        }
        let as_goal = drone_goals(self);
        let mut goal_of: Vec<Option<&Group>> = vec![None; self.positions.len()];
        for (group, &flag) in self.groups.iter().zip(&as_goal) {
            if flag {
                goal_of[group.members[0]] = Some(group);
            }
        }
        for (i, (p, v)) in self.positions.iter().zip(&self.velocities).enumerate() {
            let _ = writeln!(w, "\n[[drones]]  # {i}\nposition = {}\nvelocity = {}", vector(p), vector(v));
            if let Some(radius) = self.radii.get(i).copied().flatten() {
                let _ = writeln!(w, "radius = {}  # body radius, m", float(radius));
            }
            if !self.is_cooperative(i) {
                let _ = writeln!(w, "cooperative = false  # flies its route, avoids no one");
            }
            if let Some(group) = goal_of[i] {
                let _ = writeln!(
                    w,
                    "goal = {}\ncruise_speed = {}",
                    vector(&group.goal),
                    float(group.cruise_speed)
                );
            }
        }
        for (group, _) in self.groups.iter().zip(&as_goal).filter(|(_, &flag)| !flag) {
            let members: Vec<String> = group.members.iter().map(usize::to_string).collect();
            let slots: Vec<String> = group.slots.iter().map(vector).collect();
            let _ = writeln!(
                w,
                "\n[[formations]]\nstart = {}\ngoal = {}\ncruise_speed = {}\nmembers = [{}]\nslots = [{}]",
                vector(&group.start),
                vector(&group.goal),
                float(group.cruise_speed),
                members.join(", "),
                slots.join(", ")
            );
        }
        for c in &self.obstacles {
            let _ = writeln!(
                w,
                "\n[[obstacles]]\ncenter = [{}, {}]\nradius = {}\nheight = {}",
                float(c.center_x),
                float(c.center_y),
                float(c.radius),
                float(c.height)
            );
        }
        out
    }
}

/// A TOML basic string with the escapes TOML requires.
fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
