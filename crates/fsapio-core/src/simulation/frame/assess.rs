//! The test of a frame: does its high-risk zone flag danger (docs/method.md §2a)?
//!
//! On Monte-Carlo reference flights ([`crate::simulation::frame::flight`]) not used to
//! fit the frame, pooled over every drone-step: `recall` = P(score ≥ θ2 | danger),
//! `precision` = P(danger | score ≥ θ2), `share` = P(score ≥ θ2), and the ROC AUC of the
//! *raw* score against the danger label ([`crate::simulation::frame::danger`];
//! Mann–Whitney, ties counted ½). The frame passes when recall ≥ 0.9 and share ≤ 0.1
//! ([`ZoneAssessment::passes`]).

use crate::error::{FsapioError, Result};
use crate::safety::model::SafetyModel;
use crate::scenario::Scenario;
use crate::simulation::frame::check::require_frame_fits;
use crate::simulation::frame::flight::fly_apf;
use crate::simulation::options::RunOptions;
use rayon::prelude::*;

/// The test of docs/method.md §2a: the high-risk zone catches at least this share of danger …
pub const REQUIRED_RECALL: f64 = 0.9;
/// … while holding at most this share of all drone-steps.
pub const MAX_SHARE: f64 = 0.1;

/// The ROC AUC of `scores` against `labels` (Mann–Whitney U / (n₊ n₋), tied scores
/// counted ½); NaN when either class is empty.
pub fn roc_auc(scores: &[f64], labels: &[bool]) -> f64 {
    assert_eq!(scores.len(), labels.len(), "one label per score");
    let positives = labels.iter().filter(|&&l| l).count() as f64;
    let negatives = labels.len() as f64 - positives;
    if positives == 0.0 || negatives == 0.0 {
        return f64::NAN;
    }
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    // Sum of the (1-based, tie-averaged) ranks of the positives.
    let mut rank_sum = 0.0;
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && scores[order[end]] == scores[order[start]] {
            end += 1;
        }
        let rank = (start + end + 1) as f64 / 2.0;
        let tied_positives = order[start..end].iter().filter(|&&k| labels[k]).count() as f64;
        rank_sum += rank * tied_positives;
        start = end;
    }
    (rank_sum - positives * (positives + 1.0) / 2.0) / (positives * negatives)
}

/// How well a frame's high-risk zone flags danger (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneAssessment {
    /// Drone-steps assessed.
    pub drone_steps: usize,
    /// Of which danger.
    pub danger_steps: usize,
    /// Drone-steps in the high-risk zone (score ≥ θ2).
    pub high_risk_steps: usize,
    /// Danger drone-steps in the high-risk zone.
    pub caught_steps: usize,
    /// Danger drone-steps scoring ≤ θ1 ("safe").
    pub danger_safe_steps: usize,
    /// ROC AUC of the raw score (NaN without danger or without non-danger steps).
    pub auc: f64,
}

impl ZoneAssessment {
    /// Pools raw and normalised scores with their labels; `theta1`, `theta2` the zones.
    pub fn from_scores(raw: &[f64], scores: &[f64], labels: &[bool], theta1: f64, theta2: f64) -> Self {
        assert!(raw.len() == labels.len() && scores.len() == labels.len(), "one label per score");
        let high = |s: f64| s >= theta2;
        Self {
            drone_steps: labels.len(),
            danger_steps: labels.iter().filter(|&&l| l).count(),
            high_risk_steps: scores.iter().filter(|&&s| high(s)).count(),
            caught_steps: scores.iter().zip(labels).filter(|(&s, &l)| l && high(s)).count(),
            danger_safe_steps: scores.iter().zip(labels).filter(|(&s, &l)| l && s <= theta1).count(),
            auc: roc_auc(raw, labels),
        }
    }

    /// P(high-risk | danger); NaN without danger.
    pub fn recall(&self) -> f64 {
        ratio(self.caught_steps, self.danger_steps)
    }

    /// P(danger | high-risk); NaN when the high-risk zone is empty.
    pub fn precision(&self) -> f64 {
        ratio(self.caught_steps, self.high_risk_steps)
    }

    /// P(high-risk).
    pub fn share(&self) -> f64 {
        ratio(self.high_risk_steps, self.drone_steps)
    }

    /// P(score ≤ θ1 | danger): danger called "safe".
    pub fn danger_safe(&self) -> f64 {
        ratio(self.danger_safe_steps, self.danger_steps)
    }

    /// The test of docs/method.md §2a: recall ≥ 0.9 and share ≤ 0.1. Without any danger
    /// step there is nothing to catch, and only the share is tested.
    pub fn passes(&self) -> bool {
        let recall_ok = self.danger_steps == 0 || self.recall() >= REQUIRED_RECALL;
        recall_ok && self.share() <= MAX_SHARE
    }
}

fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 {
        f64::NAN
    } else {
        a as f64 / b as f64
    }
}

/// One assessed flight: raw scores, scores, labels, θ1, θ2.
type FlightScores = (Vec<f64>, Vec<f64>, Vec<bool>, f64, f64);

/// The test of docs/method.md §2a of `model` on reference flights of `scenarios` (run
/// in parallel; the result does not depend on the number of threads), every drone-step
/// of every flight pooled. θ1 and θ2 come from each scenario.
pub fn assess_frame(
    scenarios: &[Scenario],
    model: &SafetyModel,
    options: &RunOptions<'_>,
) -> Result<ZoneAssessment> {
    if scenarios.is_empty() {
        return Err(FsapioError::Invalid { name: "scenarios", problem: "none given".into() });
    }
    let parts: Vec<FlightScores> = scenarios
        .par_iter()
        .map(|scenario| {
            require_frame_fits(model, scenario)?;
            let flight = fly_apf(scenario, 1, None, true, options)?;
            let mut scratch = vec![0.0; model.n_features];
            let raw: Vec<f64> = flight
                .rows
                .chunks_exact(flight.n_features)
                .map(|row| model.raw_score_with(row, &mut scratch))
                .collect();
            let scores = raw.iter().map(|&r| model.normalise(r)).collect();
            Ok((raw, scores, flight.labels, scenario.safety.theta1, scenario.safety.theta2))
        })
        .collect::<Result<_>>()?;
    let (t1, t2) = (parts[0].3, parts[0].4);
    if parts.iter().any(|p| p.3 != t1 || p.4 != t2) {
        return Err(FsapioError::Invalid {
            name: "scenarios",
            problem: "must share safety.theta1 and safety.theta2".into(),
        });
    }
    let raw: Vec<f64> = parts.iter().flat_map(|p| p.0.iter().copied()).collect();
    let scores: Vec<f64> = parts.iter().flat_map(|p| p.1.iter().copied()).collect();
    let labels: Vec<bool> = parts.iter().flat_map(|p| p.2.iter().copied()).collect();
    Ok(ZoneAssessment::from_scores(&raw, &scores, &labels, t1, t2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auc_of_separated_tied_and_reversed_scores() {
        assert_eq!(roc_auc(&[0.1, 0.2, 0.8, 0.9], &[false, false, true, true]), 1.0);
        assert_eq!(roc_auc(&[0.9, 0.8, 0.2, 0.1], &[false, false, true, true]), 0.0);
        assert_eq!(roc_auc(&[0.5, 0.5, 0.5, 0.5], &[false, true, false, true]), 0.5);
        // one positive above one of two negatives, tied with the other: (1 + ½)/2
        assert_eq!(roc_auc(&[0.2, 0.5, 0.5], &[false, false, true]), 0.75);
        assert!(roc_auc(&[0.2, 0.5], &[false, false]).is_nan());
    }
}
