//! Where a parameter lives in a [`Scenario`]: a field reached by its path
//! (`field!(filter.margin)`), read and written as a [`Value`]
//! whatever the field's type (`f64`, a count, a flag, a named-choice enum).

use crate::error::{FsapioError, NamedChoice, Result};
use crate::scenario::Scenario;
use std::marker::PhantomData;

/// A parameter's value, of its [`Kind`](super::Kind).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
    /// A real number.
    Real(f64),
    /// A whole number (0 for "none" where the count allows none).
    Count(u64),
    /// On or off.
    Flag(bool),
    /// The name of a named choice's value.
    Choice(&'a str),
}

impl Value<'_> {
    /// The value as a number: a count as itself, a flag as 0 or 1; `None` for a choice.
    pub fn number(&self) -> Option<f64> {
        match *self {
            Value::Real(x) => Some(x),
            Value::Count(k) => Some(k as f64),
            Value::Flag(on) => Some(f64::from(u8::from(on))),
            Value::Choice(_) => None,
        }
    }
}

/// The type of a field that holds a parameter, and its [`Value`].
pub trait Slot: Copy {
    /// The field's value.
    fn value(self) -> Value<'static>;
    /// The field's content for `value` (of the field's kind: the parameter converted it).
    fn from_value(value: Value<'_>) -> Result<Self>;
}

fn other_kind() -> FsapioError {
    FsapioError::Invalid { name: "parameter", problem: "a value of another kind".into() }
}

impl Slot for f64 {
    fn value(self) -> Value<'static> {
        Value::Real(self)
    }
    fn from_value(value: Value<'_>) -> Result<Self> {
        match value {
            Value::Real(x) => Ok(x),
            _ => Err(other_kind()),
        }
    }
}

/// A count as the parameter structs hold it (saturating: a count beyond `usize` is
/// refused by the range check).
fn count(k: u64) -> usize {
    usize::try_from(k).unwrap_or(usize::MAX)
}

impl Slot for usize {
    fn value(self) -> Value<'static> {
        Value::Count(self as u64)
    }
    fn from_value(value: Value<'_>) -> Result<Self> {
        match value {
            Value::Count(k) => Ok(count(k)),
            _ => Err(other_kind()),
        }
    }
}

/// A count whose 0 is `None` (`safety.max_neighbors`: no cap).
impl Slot for Option<usize> {
    fn value(self) -> Value<'static> {
        Value::Count(self.map_or(0, |k| k as u64))
    }
    fn from_value(value: Value<'_>) -> Result<Self> {
        match value {
            Value::Count(k) => Ok((k != 0).then(|| count(k))),
            _ => Err(other_kind()),
        }
    }
}

impl Slot for bool {
    fn value(self) -> Value<'static> {
        Value::Flag(self)
    }
    fn from_value(value: Value<'_>) -> Result<Self> {
        match value {
            Value::Flag(on) => Ok(on),
            _ => Err(other_kind()),
        }
    }
}

impl<T: NamedChoice> Slot for T {
    fn value(self) -> Value<'static> {
        Value::Choice(self.name())
    }
    fn from_value(value: Value<'_>) -> Result<Self> {
        match value {
            Value::Choice(name) => name.parse(),
            _ => Err(other_kind()),
        }
    }
}

/// How a parameter is read and set, whatever its field's type.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Field {
    pub(crate) get: fn(&Scenario) -> Value<'static>,
    pub(crate) set: fn(&mut Scenario, Value<'_>) -> Result<()>,
}

/// A field that holds a `T`: the table's constructors ([`super::real`], …) take
/// the type their kind needs, so a real cannot be declared on a count's field.
#[derive(Debug, Clone, Copy)]
pub struct Typed<T> {
    field: Field,
    holds: PhantomData<fn() -> T>,
}

impl<T: Slot> Typed<T> {
    /// The field read by `get` and written by `set`; `_path` (the field itself, by
    /// value) only fixes `T`. Written by `field!(path)` in the table.
    pub const fn new(
        get: fn(&Scenario) -> Value<'static>,
        set: fn(&mut Scenario, Value<'_>) -> Result<()>,
        _path: fn(&Scenario) -> T,
    ) -> Self {
        Self { field: Field { get, set }, holds: PhantomData }
    }

    pub(crate) const fn erased(self) -> Field {
        self.field
    }
}

/// The [`Typed`] field at a path in [`Scenario`]: `field!(filter.margin)` is
/// `scenario.filter.margin`.
macro_rules! field {
    ($($path:ident).+) => {
        $crate::scenario::parameters::slot::Typed::new(
            |s| $crate::scenario::parameters::slot::Slot::value(s.$($path).+),
            |s, v| {
                s.$($path).+ = $crate::scenario::parameters::slot::Slot::from_value(v)?;
                Ok(())
            },
            |s| s.$($path).+,
        )
    };
}
pub(crate) use field;
