//! The file format's version and its errors: what is wrong with a file, keyed by the
//! dotted path of the offending key.

use crate::error::FsapioError;
use crate::scenario::parameters::find;
use thiserror::Error;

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

pub(crate) type FileResult<T> = std::result::Result<T, ScenarioFileError>;

pub(crate) fn at(key: impl Into<String>, problem: impl Into<String>) -> ScenarioFileError {
    ScenarioFileError { key: Some(key.into()), problem: problem.into() }
}

/// The message of a core error without the argument name it starts with.
pub(crate) fn problem_of(error: &FsapioError) -> String {
    match error {
        FsapioError::OutOfRange { value, requirement, .. } => {
            format!("must be {requirement}; got {}", crate::error::shown(value))
        }
        FsapioError::Invalid { problem, .. } => problem.clone(),
        other => other.to_string(),
    }
}

/// A core error as a file error: keyed by the dotted parameter it names, if any.
pub(crate) fn keyed(error: FsapioError) -> ScenarioFileError {
    let name = match &error {
        FsapioError::OutOfRange { name, .. } | FsapioError::Invalid { name, .. } => Some(*name),
        _ => None,
    };
    match name.filter(|n| find(n).is_some()) {
        Some(name) => at(name, problem_of(&error)),
        None => ScenarioFileError { key: None, problem: error.to_string() },
    }
}

/// The keys of `read::ScenarioFile`, in its field order; the parameter sections follow
/// them in a file's list of keys ([`super::sections`]).
pub(crate) const FILE_KEYS: [&str; 5] = ["format", "name", "drones", "formations", "obstacles"];
