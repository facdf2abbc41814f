//! The parameters by name: the name lists, finding a declaration, the sections of a
//! scenario file and the values of a named choice.

use super::declaration::{Kind, Parameter};
use super::table::PARAMETERS;
use crate::error::{FsapioError, Result};

/// The number of entries of `table` that are (`choices`) or are not named choices.
const fn count_kind(table: &[Parameter], choices: bool) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < table.len() {
        if matches!(table[i].kind, Kind::Choice(_)) == choices {
            n += 1;
        }
        i += 1;
    }
    n
}

/// The names of the entries of `table` that are (`choices`) or are not named choices.
const fn names_of_kind<const N: usize>(table: &[Parameter], choices: bool) -> [&'static str; N] {
    let mut names = [""; N];
    let (mut i, mut n) = (0, 0);
    while i < table.len() {
        if matches!(table[i].kind, Kind::Choice(_)) == choices {
            names[n] = table[i].name;
            n += 1;
        }
        i += 1;
    }
    names
}

/// The dotted names of the numeric parameters (reals, counts, flags), in table order
/// (sections sim, safety, apf, metrics, guidance, optimiser, filter).
pub const PARAMETER_NAMES: [&str; count_kind(PARAMETERS, false)] = names_of_kind(PARAMETERS, false);

/// The dotted names of the named-choice (string-valued) parameters, in table order.
pub const CHOICE_NAMES: [&str; count_kind(PARAMETERS, true)] = names_of_kind(PARAMETERS, true);

/// The parameter of dotted name `name`.
pub fn find(name: &str) -> Option<&'static Parameter> {
    PARAMETERS.iter().find(|p| p.name == name)
}

/// The sections of the scenario files, in table order (`sim`, `safety`, …).
pub fn file_sections() -> Vec<&'static str> {
    let mut sections: Vec<&'static str> = Vec::new();
    for p in PARAMETERS.iter().filter(|p| p.in_file) {
        if !sections.contains(&p.section()) {
            sections.push(p.section());
        }
    }
    sections
}

/// The allowed values of the named choice `name`.
pub fn choice_values(name: &str) -> Result<&'static [&'static str]> {
    match find(name) {
        Some(p) if p.is_choice() => Ok(p.values()),
        _ => Err(unknown_choice(name)),
    }
}

pub(crate) fn unknown_choice(name: &str) -> FsapioError {
    let problem = if PARAMETER_NAMES.contains(&name) {
        format!("{name} is a number, not a named choice; the named choices are {}", CHOICE_NAMES.join(", "))
    } else {
        format!("unknown named choice {name:?}; the named choices are {}", CHOICE_NAMES.join(", "))
    };
    FsapioError::Invalid { name: "parameter", problem }
}
