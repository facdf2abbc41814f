//! Reading a scenario file into typed entries: TOML syntax, the parameter sections
//! through their declarations ([`super::sections`]), then serde derive over the rest
//! of the parsed value, every table with `deny_unknown_fields` and every error keyed by
//! `serde_path_to_error`'s dotted path (`drones[2].position`).
//!
//! The leaf types check what a value is on its own: numbers finite (a float, or an
//! integer taken as one), coordinates within ±[`COORDINATE_LIMIT`], drone indices whole
//! and ≥ 0 (an integer, never a float).
//! Whether a value fits the rest of the scenario (θ1 < θ2, a drone index that exists)
//! is for the build and validation steps.

use super::format::{at, FileResult, ScenarioFileError};
use super::sections::Assignments;
use super::value::{Problem, ValueDeserializer};
use crate::math::{Vector, COORDINATE_LIMIT};
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use std::marker::PhantomData;
use toml::Table;

/// A finite number (a TOML float, or an integer taken as one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Number(pub(super) f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Finite;
        impl Visitor<'_> for Finite {
            type Value = Number;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, x: f64) -> Result<Number, E> {
                if x.is_finite() {
                    Ok(Number(x))
                } else {
                    Err(E::custom(format!("must be finite; got {x}")))
                }
            }
            fn visit_i64<E: de::Error>(self, i: i64) -> Result<Number, E> {
                Ok(Number(i as f64))
            }
            fn visit_u64<E: de::Error>(self, i: u64) -> Result<Number, E> {
                Ok(Number(i as f64))
            }
        }
        deserializer.deserialize_any(Finite)
    }
}

/// A coordinate: a finite number within ±[`COORDINATE_LIMIT`] (m, m/s).
struct Coordinate(f64);

impl<'de> Deserialize<'de> for Coordinate {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let Number(x) = Number::deserialize(deserializer)?;
        if x.abs() > COORDINATE_LIMIT {
            return Err(de::Error::custom(format!(
                "must be within ±{COORDINATE_LIMIT:e} (m, m/s); got {x:e}"
            )));
        }
        Ok(Coordinate(x))
    }
}

/// An array of exactly `N` coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Coordinates<const N: usize>(pub(super) [f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Coordinates<N> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Array<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for Array<N> {
            type Value = Coordinates<N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "an array of {N} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Coordinates<N>, A::Error> {
                let length = seq.size_hint().unwrap_or(0);
                if length != N {
                    return Err(de::Error::custom(format!(
                        "expected an array of {N} numbers; got {length} elements"
                    )));
                }
                let mut out = [0.0; N];
                for x in &mut out {
                    *x = seq.next_element::<Coordinate>()?.map_or(0.0, |c| c.0);
                }
                Ok(Coordinates(out))
            }
        }
        deserializer.deserialize_seq(Array::<N>)
    }
}

impl Coordinates<3> {
    pub(super) fn vector(self) -> Vector {
        Vector::from(self.0)
    }
}

/// A whole number ≥ 0 given as a TOML integer; `what` names it in the messages.
macro_rules! whole_number {
    ($name:ident, $what:literal) => {
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub(super) struct $name(pub(super) u64);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                struct Whole;
                impl Visitor<'_> for Whole {
                    type Value = $name;
                    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                        f.write_str($what)
                    }
                    fn visit_i64<E: de::Error>(self, i: i64) -> Result<$name, E> {
                        u64::try_from(i).map($name).map_err(|_| E::custom(format!("must be >= 0; got {i}")))
                    }
                    fn visit_u64<E: de::Error>(self, i: u64) -> Result<$name, E> {
                        Ok($name(i))
                    }
                }
                deserializer.deserialize_any(Whole)
            }
        }
    };
}

whole_number!(DroneIndex, "a drone index (integer)");

/// The `format = …` version (any integer; only 1 is read).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Version(pub(super) i64);

impl<'de> Deserialize<'de> for Version {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Integer;
        impl Visitor<'_> for Integer {
            type Value = Version;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an integer")
            }
            fn visit_i64<E: de::Error>(self, i: i64) -> Result<Version, E> {
                Ok(Version(i))
            }
        }
        deserializer.deserialize_any(Integer)
    }
}

/// The whole file but its parameter sections ([`super::sections`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ScenarioFile {
    pub(super) format: Option<Version>,
    pub(super) name: Option<String>,
    #[serde(default, deserialize_with = "drones")]
    pub(super) drones: Vec<DroneEntry>,
    #[serde(default, deserialize_with = "formations")]
    pub(super) formations: Vec<FormationEntry>,
    #[serde(default, deserialize_with = "obstacles")]
    pub(super) obstacles: Vec<ObstacleEntry>,
}

/// One `[[drones]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DroneEntry {
    pub(super) position: Coordinates<3>,
    pub(super) velocity: Option<Coordinates<3>>,
    pub(super) goal: Option<Coordinates<3>>,
    pub(super) cruise_speed: Option<Number>,
    pub(super) radius: Option<Number>,
    pub(super) cooperative: Option<bool>,
}

/// One `[[formations]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FormationEntry {
    pub(super) start: Coordinates<3>,
    pub(super) goal: Coordinates<3>,
    pub(super) cruise_speed: Option<Number>,
    #[serde(deserialize_with = "slots")]
    pub(super) slots: Vec<Coordinates<3>>,
    #[serde(default, deserialize_with = "members")]
    pub(super) members: Option<Vec<DroneIndex>>,
    #[serde(default, deserialize_with = "radii")]
    pub(super) radii: Option<Vec<Number>>,
    #[serde(default, deserialize_with = "cooperation")]
    pub(super) cooperative: Option<Vec<bool>>,
}

/// One `[[obstacles]]` entry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObstacleEntry {
    pub(super) center: Coordinates<2>,
    pub(super) radius: Number,
    pub(super) height: Number,
}

/// An array of `T` whose wrong type is reported as `what`.
struct ArrayOf<T> {
    what: &'static str,
    item: PhantomData<T>,
}

impl<'de, T: Deserialize<'de>> Visitor<'de> for ArrayOf<T> {
    type Value = Vec<T>;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.what)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element()? {
            items.push(item);
        }
        Ok(items)
    }
}

fn array_of<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
    deserializer: D,
    what: &'static str,
) -> Result<Vec<T>, D::Error> {
    deserializer.deserialize_seq(ArrayOf { what, item: PhantomData })
}

fn drones<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<DroneEntry>, D::Error> {
    array_of(d, "an array of tables ([[drones]])")
}

fn formations<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<FormationEntry>, D::Error> {
    array_of(d, "an array of tables ([[formations]])")
}

fn obstacles<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<ObstacleEntry>, D::Error> {
    array_of(d, "an array of tables ([[obstacles]])")
}

fn slots<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Coordinates<3>>, D::Error> {
    array_of(d, "an array of [x, y, z] offsets")
}

fn members<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<DroneIndex>>, D::Error> {
    array_of(d, "an array of drone indices").map(Some)
}

fn radii<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<Number>>, D::Error> {
    array_of(d, "an array of body radii (numbers, m), one per slot").map(Some)
}

fn cooperation<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<bool>>, D::Error> {
    array_of(d, "an array of true/false, one per slot").map(Some)
}

/// What a missing key should hold, for the message.
fn missing_hint(key: &str) -> &'static str {
    match key {
        "position" | "start" | "goal" => " (an array of 3 numbers)",
        "slots" => " (an array of [x, y, z] offsets)",
        "center" => " (an array of 2 numbers, [x, y])",
        "radius" | "height" => " (a number, m)",
        _ => "",
    }
}

/// The dotted key of a path: `drones[2].position`; `None` for the whole file.
fn dotted(path: &serde_path_to_error::Path, missing: Option<&str>) -> Option<String> {
    use serde_path_to_error::Segment;
    let mut key = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => key.push_str(&format!("[{index}]")),
            Segment::Map { key: name } | Segment::Enum { variant: name } => {
                if !key.is_empty() {
                    key.push('.');
                }
                key.push_str(name);
            }
            Segment::Unknown => {}
        }
    }
    if let Some(name) = missing {
        if !key.is_empty() {
            key.push('.');
        }
        key.push_str(name);
    }
    (!key.is_empty()).then_some(key)
}

/// Parses the TOML text and reads it into a [`ScenarioFile`] and the parameters its
/// sections set; the error names the key.
pub(super) fn parse(text: &str) -> FileResult<(ScenarioFile, Assignments)> {
    let mut root: Table = toml::from_str(text).map_err(|e| syntax_error(text, &e))?;
    let parameters = super::sections::take(&mut root)?;
    let root = toml::Value::Table(root);
    let file = serde_path_to_error::deserialize(ValueDeserializer(&root)).map_err(|error| {
        let path = error.path().clone();
        let Problem { text, missing } = error.into_inner();
        let problem = match missing {
            Some(name) => format!("{text}{}", missing_hint(name)),
            None => text,
        };
        ScenarioFileError { key: dotted(&path, missing), problem }
    })?;
    Ok((file, parameters))
}

impl ScenarioFile {
    /// The scenario's name (`"custom"` when the file gives none).
    pub(super) fn name(&self) -> FileResult<String> {
        match &self.name {
            None => Ok("custom".to_string()),
            Some(name) if name.trim().is_empty() => Err(at("name", "must not be empty")),
            Some(name) => Ok(name.clone()),
        }
    }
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
