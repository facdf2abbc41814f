//! Reading and setting a scenario's parameters by dotted name, through [`PARAMETERS`];
//! an unknown name, or a number given for a named choice (or the reverse), is an
//! error that lists what is known.

use super::declaration::{Kind, Parameter};
use super::names::{find, unknown_choice, CHOICE_NAMES};
use super::slot::Value;
use super::table::PARAMETERS;
use crate::error::{FsapioError, Result};
use crate::scenario::Scenario;

/// An unknown numeric parameter: the known ones of its section, or all of them.
fn unknown(name: &str) -> FsapioError {
    let section = name.split('.').next().unwrap_or("");
    let same_section: Vec<&str> =
        PARAMETERS.iter().filter(|p| p.section() == section).map(|p| p.name).collect();
    let known =
        if same_section.is_empty() { PARAMETERS.iter().map(|p| p.name).collect() } else { same_section };
    FsapioError::Invalid {
        name: "parameter",
        problem: format!("unknown parameter {name:?}; known: {}", known.join(", ")),
    }
}

/// The numeric parameter `name` (not a named choice).
fn numeric(name: &str) -> Result<&'static Parameter> {
    match find(name) {
        Some(p) if p.is_choice() => Err(not_a_number(p.name, p.values())),
        Some(p) => Ok(p),
        None => Err(unknown(name)),
    }
}

/// The named choice `name`.
fn named_choice(name: &str) -> Result<&'static Parameter> {
    find(name).filter(|p| p.is_choice()).ok_or_else(|| unknown_choice(name))
}

/// `error` with its argument name replaced by the dotted parameter name
/// `section.name` when there is one (`"theta2"` in section `"safety"` becomes
/// `"safety.theta2"`), so that a scenario's validation names what the user sets.
pub(crate) fn qualified(section: &str, error: FsapioError) -> FsapioError {
    let dotted = |name: &'static str| {
        PARAMETERS.iter().find(|p| p.section() == section && p.key() == name).map_or(name, |p| p.name)
    };
    match error {
        FsapioError::OutOfRange { name, value, requirement } => {
            FsapioError::OutOfRange { name: dotted(name), value, requirement }
        }
        FsapioError::Invalid { name, problem } => FsapioError::Invalid { name: dotted(name), problem },
        other => other,
    }
}

impl Scenario {
    /// The value of a numeric parameter by dotted name, as a number (a count as itself,
    /// `safety.max_neighbors` 0 for no cap, a flag 0 or 1; `guidance.cruise_speed`: the
    /// first group's).
    pub fn parameter(&self, name: &str) -> Result<f64> {
        let p = numeric(name)?;
        Ok(p.value(self).number().expect("a numeric parameter"))
    }

    /// Sets a numeric parameter by dotted name (the scenario is not re-validated here:
    /// call [`Scenario::validate`]). A count must be a whole number ≥ 0, a flag 0 or 1.
    /// `guidance.cruise_speed` sets every group's cruise speed and scales the initial
    /// velocities with it.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        numeric(name)?.set(self, Value::Real(value))
    }

    /// Every numeric parameter with its value, in [`PARAMETER_NAMES`](super::PARAMETER_NAMES) order.
    pub fn parameters(&self) -> Vec<(&'static str, f64)> {
        PARAMETERS.iter().filter_map(|p| Some((p.name, p.value(self).number()?))).collect()
    }

    /// The value of a named choice by dotted name (`"apf.field"` → `"paper"`).
    pub fn choice(&self, name: &str) -> Result<&'static str> {
        match named_choice(name)?.value(self) {
            Value::Choice(value) => Ok(value),
            _ => unreachable!("a named choice holds a name"),
        }
    }

    /// Sets a named choice by dotted name; an unknown value is an error naming the
    /// parameter and listing the allowed values.
    pub fn set_choice(&mut self, name: &str, value: &str) -> Result<()> {
        named_choice(name)?.set(self, Value::Choice(value))
    }

    /// Every named choice with its value, in [`CHOICE_NAMES`] order.
    pub fn choices(&self) -> Vec<(&'static str, &'static str)> {
        CHOICE_NAMES.iter().map(|&n| (n, self.choice(n).expect("a known name"))).collect()
    }
}

/// The error of reading or setting the named choice `name` as a number.
fn not_a_number(name: &str, values: &[&str]) -> FsapioError {
    FsapioError::Invalid {
        name: "parameter",
        problem: format!("{name} is a named choice: give it as a string, one of {}", values.join(", ")),
    }
}

impl Parameter {
    /// Sets it in `scenario` (not validated: see [`Self::check`]). The value must be of
    /// its kind: a [`Value::Real`] for a real, … (an integer count may be given as a
    /// [`Value::Real`] holding a whole number, a flag as 0 or 1). A named choice's
    /// unknown value is an error naming the parameter and listing the values.
    pub fn set(&self, scenario: &mut Scenario, value: Value<'_>) -> Result<()> {
        let value = self.kind.convert(self.name, value)?;
        (self.field.set)(scenario, value)
    }
}

impl Kind {
    /// `value` as this kind holds it: a whole number ≥ 0 for a count, 0 or 1 for a flag;
    /// the error names `name`.
    pub(crate) fn convert<'a>(&self, name: &'static str, value: Value<'a>) -> Result<Value<'a>> {
        match (*self, value) {
            (Kind::Real(_), Value::Real(_))
            | (Kind::Count { .. }, Value::Count(_))
            | (Kind::Flag, Value::Flag(_))
            | (Kind::Choice(_), Value::Choice(_)) => Ok(value),
            (Kind::Count { none, .. }, Value::Real(x)) => {
                // 2^53: every whole number below it is exact; a larger count is beyond
                // every range anyway.
                if x >= 0.0 && x.fract() == 0.0 && x < 9_007_199_254_740_992.0 {
                    Ok(Value::Count(x as u64))
                } else {
                    let none = none.map(|what| format!(" (0: {what})")).unwrap_or_default();
                    Err(FsapioError::Invalid {
                        name,
                        problem: format!(
                            "must be a whole number >= 0{none}; got {}",
                            crate::error::shown(&x)
                        ),
                    })
                }
            }
            (Kind::Flag, Value::Real(x)) if x == 0.0 || x == 1.0 => Ok(Value::Flag(x == 1.0)),
            (Kind::Flag, Value::Real(x)) => {
                Err(FsapioError::OutOfRange { name, value: x, requirement: "0 (false) or 1 (true)" })
            }
            (Kind::Choice(values), _) => Err(not_a_number(name, values)),
            (_, Value::Choice(_)) => Err(unknown_choice(name)),
            (kind, value) => Err(FsapioError::Invalid {
                name,
                problem: format!("expected {}; got {value:?}", kind.expected()),
            }),
        }
    }
}
