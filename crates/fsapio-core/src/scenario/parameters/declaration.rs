//! A parameter's declaration: its [`Parameter`] record, its [`Kind`], and the
//! constructors the table declares parameters with (`real`, `count`, `flag`, …).

use super::range::Range;
use super::slot::{Field, Typed, Value};
use crate::error::{FsapioError, NamedChoice, Result};
use crate::scenario::Scenario;

/// One parameter: its name, what it holds and where, its unit and what it means.
#[derive(Debug, Clone, Copy)]
pub struct Parameter {
    /// The dotted name `section.key` (`"filter.margin"`).
    pub name: &'static str,
    /// What it holds: the kind of number and its range, or the choice's values.
    pub kind: Kind,
    /// The unit (`"m"`, `"s"`, `"m/s²"`, `"1/s"`, …); empty for a pure number.
    pub unit: &'static str,
    /// What it is, in one line.
    pub doc: &'static str,
    /// Whether scenario files hold it in their `[section]` (`guidance.cruise_speed` is
    /// per group, given with each drone's goal or formation instead).
    pub in_file: bool,
    pub(crate) field: Field,
}

/// What a parameter holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// A real number in its range.
    Real(Range),
    /// A whole number ≥ 0 in its range; with `none`, 0 means none of it (`"no cap"`).
    Count {
        /// The values allowed (0 always, when `none` is set).
        range: Range,
        /// What 0 means, for a count whose 0 is "none" (stored as `None`).
        none: Option<&'static str>,
    },
    /// On or off (`true`, `false`; 1 and 0 where a number is given).
    Flag,
    /// One of the named values (a string).
    Choice(&'static [&'static str]),
}

/// A real parameter.
pub const fn real(
    name: &'static str,
    field: Typed<f64>,
    range: Range,
    unit: &'static str,
    doc: &'static str,
) -> Parameter {
    Parameter { name, kind: Kind::Real(range), unit, doc, in_file: true, field: field.erased() }
}

/// A count (a `usize` field).
pub const fn count(name: &'static str, field: Typed<usize>, range: Range, doc: &'static str) -> Parameter {
    Parameter {
        name,
        kind: Kind::Count { range, none: None },
        unit: "",
        doc,
        in_file: true,
        field: field.erased(),
    }
}

/// A count whose 0 means `none` (an `Option<usize>` field, `None` for 0).
pub const fn count_or_none(
    name: &'static str,
    field: Typed<Option<usize>>,
    none: &'static str,
    doc: &'static str,
) -> Parameter {
    let kind = Kind::Count { range: Range::ANY, none: Some(none) };
    Parameter { name, kind, unit: "", doc, in_file: true, field: field.erased() }
}

/// An on/off parameter (a `bool` field).
pub const fn flag(name: &'static str, field: Typed<bool>, doc: &'static str) -> Parameter {
    Parameter { name, kind: Kind::Flag, unit: "", doc, in_file: true, field: field.erased() }
}

/// A named choice (a field of a [`NamedChoice`] enum).
pub const fn choice<T: NamedChoice>(name: &'static str, field: Typed<T>, doc: &'static str) -> Parameter {
    Parameter { name, kind: Kind::Choice(T::NAMES), unit: "", doc, in_file: true, field: field.erased() }
}

impl Parameter {
    /// The section, before the dot (`"filter"`).
    pub fn section(&self) -> &'static str {
        self.name.split_once('.').map_or(self.name, |(section, _)| section)
    }

    /// The key within the section, after the dot (`"margin"`).
    pub fn key(&self) -> &'static str {
        self.name.split_once('.').map_or(self.name, |(_, key)| key)
    }

    /// Its value in `scenario`.
    pub fn value(&self, scenario: &Scenario) -> Value<'static> {
        (self.field.get)(scenario)
    }

    /// Its default: the value in a scenario of default parameters, i.e. the owning
    /// struct's `Default`.
    pub fn default_value(&self) -> Value<'static> {
        self.value(&Scenario::new("", Vec::new(), Vec::new(), Vec::new(), Vec::new()))
    }

    /// The allowed values of a named choice; empty for the others.
    pub fn values(&self) -> &'static [&'static str] {
        match self.kind {
            Kind::Choice(values) => values,
            _ => &[],
        }
    }

    /// Whether it is a named choice (string-valued).
    pub fn is_choice(&self) -> bool {
        matches!(self.kind, Kind::Choice(_))
    }

    /// Checks its value in `scenario`: a number at most
    /// [`crate::math::COORDINATE_LIMIT`] (1e9) in magnitude and in its range. The error
    /// names the dotted parameter and says what it must be.
    pub fn check(&self, scenario: &Scenario) -> Result<()> {
        let range = match self.kind {
            Kind::Real(range) | Kind::Count { range, .. } => range,
            Kind::Flag | Kind::Choice(_) => return Ok(()),
        };
        let value = self.value(scenario).number().unwrap_or(0.0);
        crate::error::require_within_limit(self.name, value)?;
        range.check(value).map_err(|requirement| FsapioError::OutOfRange {
            name: self.name,
            value,
            requirement,
        })
    }
}

impl Kind {
    /// What a value of this kind is, for messages.
    pub fn expected(&self) -> &'static str {
        match self {
            Kind::Real(_) => "a number",
            Kind::Count { .. } => "an integer",
            Kind::Flag => "a boolean",
            Kind::Choice(_) => "a string",
        }
    }
}
