//! Whether a frozen frame fits the scenario it is asked to score.
//!
//! A [`SafetyModel`] scores rows of the width it was fitted on, and a scenario's rows
//! have [`row_width`] columns: the eight drone–drone indicators ([`INDICATOR_NAMES`]),
//! then, when the world has obstacles, the two obstacle columns, then the
//! closest-approach columns when `safety.columns` asks for them
//! ([`crate::safety::rows`]). A frame of the wrong width, or of the right width
//! with other columns, would standardise column j with column j′'s mean and std, a
//! wrong score that nothing downstream can detect. So the width is checked, and so are
//! the column names when the frame stores them ([`SafetyModel::feature_names`]: the
//! frames fsapio calibrates do; one fitted on a bare matrix, or written before the
//! names existed, does not, and only its width can be checked). Every entry point that
//! takes a frame (simulations, evaluation of recorded flights, the frame assessment,
//! batches) calls [`require_frame_fits`] before the first step.

use crate::error::{FsapioError, Result};
use crate::safety::indicators::INDICATOR_NAMES;
use crate::safety::model::SafetyModel;
use crate::safety::rows::{row_names, row_width};
use crate::scenario::Scenario;

/// `Err(Invalid { name: "safety_model" })` unless `model` scores rows of `scenario`'s
/// width (module docs); the message names both widths and the expected columns.
pub fn require_frame_fits(model: &SafetyModel, scenario: &Scenario) -> Result<()> {
    let obstacles = !scenario.obstacles.is_empty();
    let params = &scenario.safety.indicators;
    let m = row_width(params, obstacles);
    if model.n_features == m {
        return require_names_fit(model, scenario, &row_names(params, obstacles));
    }
    let names = row_names(params, obstacles);
    let extra = &names[INDICATOR_NAMES.len()..];
    let mut columns = if extra.is_empty() {
        format!("the {} indicators", INDICATOR_NAMES.len())
    } else {
        format!("the {} indicators then {}", INDICATOR_NAMES.len(), extra.join(", "))
    };
    if !obstacles {
        columns.push_str("; the scenario has no obstacles, so no obstacle columns");
    }
    columns.push_str(&format!("; safety.columns = {:?}", params.columns.as_str()));
    Err(FsapioError::Invalid {
        name: "safety_model",
        problem: format!(
            "has {} features, but the indicator rows of scenario {:?} have {m} ({columns}); \
             use a frame fitted on this scenario's rows (the default: leave safety_model out)",
            model.n_features, scenario.name
        ),
    })
}

/// The column names of a frame that stores them, against the scenario's `expected`.
fn require_names_fit(model: &SafetyModel, scenario: &Scenario, expected: &[String]) -> Result<()> {
    let names = &model.feature_names;
    if names.is_empty() || names == expected {
        return Ok(());
    }
    let j = names.iter().zip(expected).position(|(a, b)| a != b).unwrap_or(0);
    Err(FsapioError::Invalid {
        name: "safety_model",
        problem: format!(
            "was fitted on the columns {} but the indicator rows of scenario {:?} are {} \
             (column {j}: {:?} where the rows have {:?}); use a frame fitted on this \
             scenario's rows (the default: leave safety_model out)",
            names.join(", "),
            scenario.name,
            expected.join(", "),
            names[j],
            expected[j],
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::matrix::RowMajorView;

    fn frame(m: usize) -> SafetyModel {
        let rows: Vec<f64> = (0..4 * m).map(|k| ((k * 7919) % 13) as f64).collect();
        SafetyModel::fit(RowMajorView::new(&rows, 4, m).unwrap(), 0.9).unwrap()
    }

    #[test]
    fn names_are_checked_when_the_frame_has_them() {
        let mut scenario = Scenario::antipodal(5, 100.0, 0, 0.0);
        scenario.safety.indicators.columns = crate::safety::closest_approach::ColumnSet::Paper;
        let params = scenario.safety.indicators;
        // no names: the width is the whole check
        assert!(require_frame_fits(&frame(8), &scenario).is_ok());
        // the scenario's own names pass
        assert!(
            require_frame_fits(&frame(8).with_feature_names(row_names(&params, false)), &scenario).is_ok()
        );
        // the right width with two columns swapped is refused by name
        let mut swapped = row_names(&params, false);
        swapped.swap(0, 4);
        let err = require_frame_fits(&frame(8).with_feature_names(swapped), &scenario).unwrap_err();
        let message = err.to_string();
        assert!(message.starts_with("safety_model: was fitted on the columns degree, "), "{message}");
        assert!(
            message.contains("(column 0: \"degree\" where the rows have \"approach_rate\")"),
            "{message}"
        );
        // the width is still checked first
        let err = require_frame_fits(&frame(10).with_feature_names(row_names(&params, true)), &scenario)
            .unwrap_err();
        assert!(err.to_string().contains("has 10 features"), "{err}");
    }
}
