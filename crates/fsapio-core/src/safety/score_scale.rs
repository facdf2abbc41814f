//! The score scale of a frozen frame (`safety.calibration`, docs/method.md §2a): which
//! calibration sets it ([`Calibration`]) and the monotone piecewise-linear map from raw
//! score to score in [0, 1] that the calibrated frames carry ([`apply_knots`]).
//!
//! The fitting itself flies plain-APF calibration flights, so it sits in the simulation
//! layer (`simulation/frame/scale.rs`); what a [`SafetyModel`](crate::safety::model::SafetyModel)
//! needs to score a row, and what a scenario's `safety.calibration` names, lives here.

/// How the frame's score scale is calibrated (`safety.calibration`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Calibration {
    /// Indicator weights and knots fitted to danger on plain-APF calibration flights.
    #[default]
    DangerWeighted,
    /// The PCA's γ-weighted raw score, knots fitted to danger.
    DangerAnchored,
    /// Min–max of one plain-APF flight (the first frame).
    ApfRange,
}

crate::error::named_choice!(Calibration, "safety.calibration", {
    DangerWeighted => "danger-weighted",
    DangerAnchored => "danger-anchored",
    ApfRange => "apf-range",
});

/// The score of `raw` under a piecewise-linear map (knots with strictly increasing
/// raws), clipped to the end knots' scores outside them.
pub fn apply_knots(knots: &[[f64; 2]], raw: f64) -> f64 {
    let (first, last) = (knots[0], knots[knots.len() - 1]);
    if raw <= first[0] {
        return first[1];
    }
    if raw >= last[0] {
        return last[1];
    }
    let k = knots.partition_point(|knot| knot[0] <= raw);
    let ([x0, y0], [x1, y1]) = (knots[k - 1], knots[k]);
    y0 + (y1 - y0) * (raw - x0) / (x1 - x0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_an_unknown_one_lists_them() {
        for name in Calibration::NAMES {
            assert_eq!(name.parse::<Calibration>().unwrap().as_str(), name);
        }
        let err = "apf".parse::<Calibration>().unwrap_err().to_string();
        assert!(
            err.contains("safety.calibration") && err.contains("danger-weighted, danger-anchored, apf-range")
        );
    }

    #[test]
    fn knots_interpolate_between_and_clip_outside() {
        let knots = [[0.0, 0.0], [10.0, 0.3], [10.01, 0.7], [10.99, 1.0]];
        assert_eq!(apply_knots(&knots, -5.0), 0.0);
        assert_eq!(apply_knots(&knots, 50.0), 1.0);
        assert_eq!(apply_knots(&knots, 10.0), 0.3);
        assert!((apply_knots(&knots, 5.0) - 0.15).abs() < 1e-12);
        assert!((apply_knots(&knots, 10.005) - 0.5).abs() < 1e-9);
    }
}
