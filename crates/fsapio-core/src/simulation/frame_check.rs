//! Whether a frozen frame fits the scenario it is asked to score.
//!
//! A [`SafetyModel`] scores rows of the width it was fitted on, and a scenario's rows
//! have [`row_width`] columns: the eight drone–drone indicators ([`INDICATOR_NAMES`]),
//! then, when the world has obstacles, the two obstacle columns
//! ([`OBSTACLE_INDICATOR_NAMES`]). A frame stores no column names, so the width is the
//! whole check: every row in fsapio puts its columns in that one order, and a frame of
//! the wrong width would standardise column j with column j′'s mean and std, a wrong
//! score that nothing downstream can detect. Every entry point that takes a frame
//! (simulations, evaluation of recorded flights, the frame assessment, batches) calls
//! [`require_frame_fits`] before the first step.

use crate::error::{FsapioError, Result};
use crate::safety::indicators::INDICATOR_NAMES;
use crate::safety::model::SafetyModel;
use crate::safety::obstacle_indicators::OBSTACLE_INDICATOR_NAMES;
use crate::safety::rows::row_width;
use crate::scenario::Scenario;

/// `Err(Invalid { name: "safety_model" })` unless `model` scores rows of `scenario`'s
/// width (module docs); the message names both widths and the expected columns.
pub fn require_frame_fits(model: &SafetyModel, scenario: &Scenario) -> Result<()> {
    let obstacles = !scenario.obstacles.is_empty();
    let m = row_width(obstacles);
    if model.n_features == m {
        return Ok(());
    }
    let columns = if obstacles {
        format!("the {} indicators then {}", INDICATOR_NAMES.len(), OBSTACLE_INDICATOR_NAMES.join(", "))
    } else {
        format!(
            "the {} indicators; the scenario has no obstacles, so no obstacle columns",
            INDICATOR_NAMES.len()
        )
    };
    Err(FsapioError::Invalid {
        name: "safety_model",
        problem: format!(
            "has {} features, but the indicator rows of scenario {:?} have {m} ({columns}); \
             use a frame fitted on this scenario's rows (the default: leave safety_model out)",
            model.n_features, scenario.name
        ),
    })
}
