//! The parameter sections of a scenario file (`[sim]`, `[safety]`, …), read through the
//! declarations of [`PARAMETERS`]: a section is the first part of the dotted names, a
//! key the rest, and each value is checked against its parameter's kind (a number,
//! finite; an integer ≥ 0; a boolean; a string, one of the choice's values). Whether it
//! is in range is the validation's: the file sets what it gives, over the defaults.

use super::format::{at, problem_of, FileResult, FILE_KEYS};
use super::value::type_name;
use crate::scenario::parameters::{file_sections, Kind, Parameter, Value, PARAMETERS};
use toml::{Table, Value as Toml};

/// The parameters a file sets, in file order, with their values.
pub(super) type Assignments = Vec<(&'static Parameter, Value<'static>)>;

/// Reads the parameter sections out of `root`, leaving the other keys; an unknown
/// top-level key is an error listing the known ones.
pub(super) fn take(root: &mut Table) -> FileResult<Assignments> {
    let sections = file_sections();
    let mut assignments = Vec::new();
    for (key, value) in root.iter() {
        if sections.contains(&key.as_str()) {
            read_section(key, value, &mut assignments)?;
        } else if !FILE_KEYS.contains(&key.as_str()) {
            let known: Vec<&str> = FILE_KEYS.iter().copied().chain(sections.iter().copied()).collect();
            return Err(at(key.as_str(), format!("unknown key; expected one of {}", known.join(", "))));
        }
    }
    root.retain(|key, _| !sections.contains(&key));
    Ok(assignments)
}

fn read_section(section: &str, value: &Toml, assignments: &mut Assignments) -> FileResult<()> {
    let Toml::Table(table) = value else {
        return Err(at(section, format!("expected a table; got {}", type_name(value))));
    };
    let in_section = || PARAMETERS.iter().filter(move |p| p.in_file && p.section() == section);
    for (key, value) in table {
        let Some(parameter) = in_section().find(|p| p.key() == key) else {
            let keys: Vec<&str> = in_section().map(Parameter::key).collect();
            return Err(at(
                format!("{section}.{key}"),
                format!("unknown key; expected one of {}", keys.join(", ")),
            ));
        };
        let value = read_value(parameter, value).map_err(|problem| at(parameter.name, problem))?;
        assignments.push((parameter, value));
    }
    Ok(())
}

/// The value of `parameter` the file gives, or what is wrong with it.
fn read_value(parameter: &Parameter, value: &Toml) -> Result<Value<'static>, String> {
    match (parameter.kind, value) {
        (Kind::Real(_), Toml::Float(x)) if x.is_finite() => Ok(Value::Real(*x)),
        (Kind::Real(_), Toml::Float(x)) => Err(format!("must be finite; got {x}")),
        (Kind::Real(_), Toml::Integer(i)) => Ok(Value::Real(*i as f64)),
        (Kind::Count { .. }, Toml::Integer(i)) => {
            u64::try_from(*i).map(Value::Count).map_err(|_| format!("must be >= 0; got {i}"))
        }
        (Kind::Flag, Toml::Boolean(on)) => Ok(Value::Flag(*on)),
        (Kind::Choice(values), Toml::String(name)) => match values.iter().find(|v| *v == name) {
            Some(name) => Ok(Value::Choice(name)),
            None => Err(problem_of(&crate::error::unknown_choice_value(parameter.name, name, values))),
        },
        (Kind::Choice(values), other) => {
            Err(format!("expected a string (one of {}); got {}", values.join(", "), type_name(other)))
        }
        (kind, other) => Err(format!("expected {}; got {}", kind.expected(), type_name(other))),
    }
}
