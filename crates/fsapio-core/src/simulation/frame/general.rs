//! The general frame (docs/method.md §2a "The general frame"): danger-weighted frames
//! fitted once, on the reference flights of a library of generated scenarios
//! (`benchmarks/frame_library.py`, fitted by `benchmarks/fit_general_frame.py`), one per
//! row layout, shipped in `python/fsapio/frames/general.json` and compiled in here.
//!
//! A run that is given no frame scores in the general frame ([`default_frame`]) unless
//! `safety.frame = "scenario"` or the general frame does not fit the scenario: no
//! frame of its set has the scenario's columns ([`crate::safety::rows::row_names`]), or
//! one of the parameters the frames' meaning rests on differs from the value they were
//! fitted with (the set lists them by dotted name: the indicators' constants, θ1, θ2,
//! the conflict distances of the danger label, `safety.calibration`). Then the frame is
//! calibrated on the scenario ([`calibrate`]), as before the general frame existed.
//! Why a general frame: a per-scenario calibration costs a few plain-APF flights (2–5 s
//! for the paper scenario) before every run, and a recorded flight scored in a frame
//! fitted on its own flights calls its own worst moments the top of the scale whatever
//! they were.

use crate::error::{FsapioError, Result};
use crate::safety::model::{FrameChoice, SafetyModel};
use crate::safety::rows::row_names;
use crate::scenario::Scenario;
use crate::simulation::frame::calibrate::{calibrate, calibration_steps};
use crate::simulation::options::RunOptions;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The general frames' file, as shipped.
pub const GENERAL_FRAMES_JSON: &str = include_str!("../../../../../python/fsapio/frames/general.json");

/// The format of [`GENERAL_FRAMES_JSON`].
pub const GENERAL_FRAMES_FORMAT: &str = "fsapio.GeneralFrames/1";

/// A parameter value the general frames were fitted with: a number or a choice's name.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum FittedValue {
    /// A numeric parameter (a count or a flag as a number).
    Number(f64),
    /// A named choice.
    Choice(String),
}

/// The set of general frames: one per row layout, the parameters they were fitted with.
#[derive(Debug, Clone, Deserialize)]
pub struct GeneralFrames {
    /// [`GENERAL_FRAMES_FORMAT`].
    pub format: String,
    /// The set's name and version, which every frame of it carries (`"general-1"`).
    pub name: String,
    /// How the set was fitted (the library, the script, the command).
    pub description: String,
    /// The parameters by dotted name, with the values the frames were fitted with.
    pub parameters: BTreeMap<String, FittedValue>,
    /// The frames, each with its column names.
    pub frames: Vec<SafetyModel>,
}

impl GeneralFrames {
    /// Reads and checks a set: its format, and every frame as [`SafetyModel::from_json`]
    /// checks one (with its column names).
    pub fn from_json(json: &str) -> Result<Self> {
        let set: Self = serde_json::from_str(json).map_err(|e| FsapioError::ModelJson(e.to_string()))?;
        if set.format != GENERAL_FRAMES_FORMAT {
            return Err(FsapioError::ModelJson(format!(
                "general frames: format is {:?}; expected {GENERAL_FRAMES_FORMAT:?}",
                set.format
            )));
        }
        for frame in &set.frames {
            let checked = SafetyModel::from_json(&frame.to_json())?;
            if checked.feature_names.is_empty() {
                return Err(FsapioError::ModelJson("general frames: every frame names its columns".into()));
            }
        }
        Ok(set)
    }

    /// The set shipped with fsapio ([`GENERAL_FRAMES_JSON`], read once).
    pub fn shipped() -> Result<&'static Self> {
        static SET: OnceLock<std::result::Result<GeneralFrames, String>> = OnceLock::new();
        SET.get_or_init(|| Self::from_json(GENERAL_FRAMES_JSON).map_err(|e| e.to_string()))
            .as_ref()
            .map_err(|problem| FsapioError::ModelJson(format!("the shipped general frames: {problem}")))
    }

    /// The first parameter whose value in `scenario` differs from the one the frames were
    /// fitted with, as (name, fitted, scenario's), or `None`.
    pub fn mismatch(&self, scenario: &Scenario) -> Option<(String, String, String)> {
        self.parameters.iter().find_map(|(name, fitted)| {
            let (matches, own) = match fitted {
                FittedValue::Number(x) => match scenario.parameter(name) {
                    Ok(own) => (own == *x, own.to_string()),
                    Err(_) => (false, "unknown".into()),
                },
                FittedValue::Choice(x) => match scenario.choice(name) {
                    Ok(own) => (own == x, own.to_string()),
                    Err(_) => (false, "unknown".into()),
                },
            };
            let fitted = match fitted {
                FittedValue::Number(x) => x.to_string(),
                FittedValue::Choice(x) => x.clone(),
            };
            (!matches).then(|| (name.clone(), fitted, own))
        })
    }

    /// The frame of the set for `scenario`'s rows, if one fits: the same column names and
    /// no [`Self::mismatch`].
    pub fn frame_for(&self, scenario: &Scenario) -> Option<&SafetyModel> {
        if self.mismatch(scenario).is_some() {
            return None;
        }
        let names = row_names(&scenario.safety.indicators, !scenario.obstacles.is_empty());
        self.frames.iter().find(|frame| frame.feature_names == names)
    }
}

/// The shipped general frame for `scenario` (module docs), `None` when it does not fit.
pub fn general_frame(scenario: &Scenario) -> Result<Option<SafetyModel>> {
    Ok(GeneralFrames::shipped()?.frame_for(scenario).cloned())
}

/// Whether a run of `scenario` given no frame uses the general frame
/// (`safety.frame = "general"` and [`general_frame`] fits), so no calibration flies.
pub fn uses_general_frame(scenario: &Scenario) -> bool {
    scenario.safety.frame == FrameChoice::General && matches!(general_frame(scenario), Ok(Some(_)))
}

/// The frame a run of `scenario` uses when given none: the general frame when
/// [`uses_general_frame`], else the scenario's calibration ([`calibrate`], calling
/// `options.before_step()` before each of its steps).
pub fn default_frame(scenario: &Scenario, options: &RunOptions<'_>) -> Result<SafetyModel> {
    scenario.validate()?;
    if scenario.safety.frame == FrameChoice::General {
        if let Some(frame) = general_frame(scenario)? {
            return Ok(frame);
        }
    }
    calibrate(scenario, options)
}

/// The steps [`default_frame`] flies: 0 with the general frame, else
/// [`calibration_steps`].
pub fn default_frame_steps(scenario: &Scenario) -> u64 {
    if uses_general_frame(scenario) {
        0
    } else {
        calibration_steps(scenario)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_set_reads_and_names_itself() {
        let set = GeneralFrames::shipped().unwrap();
        assert!(!set.name.is_empty());
        for frame in &set.frames {
            assert_eq!(frame.name, set.name);
        }
    }

    #[test]
    fn a_set_of_another_format_is_refused() {
        let json = r#"{"format": "x", "name": "n", "description": "", "parameters": {}, "frames": []}"#;
        let err = GeneralFrames::from_json(json).unwrap_err().to_string();
        assert!(err.contains("fsapio.GeneralFrames/1"), "{err}");
    }
}
