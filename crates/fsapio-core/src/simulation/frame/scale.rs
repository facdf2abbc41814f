//! Fitting the score scale of a frozen frame (`safety.calibration`, docs/method.md §2a; the
//! choice and the map are [`crate::safety::score_scale`]).
//!
//! A frame's PCA (loadings, γ, standardisation) ranks drone-steps; the *scale* — which
//! raw score is 0.3 and which 0.7 — decides what the zones mean. Two scales:
//!
//! * `"danger-weighted"` (the default) and `"danger-anchored"`: the raw score (the
//!   danger-fitted weighting [`danger_weights`], or the paper's PCA projection) is
//!   mapped to [0, 1] by a monotone piecewise-linear map whose knots are fitted to danger
//!   outcomes on the calibration flights of the scenario
//!   ([`crate::simulation::frame::calibrate::calibration_flights`]):
//!
//!   ```text
//!   raw:   r_min ──── r₁ ──────── r₂ ──────── r_max
//!   score:   0       θ1           θ2           1
//!   ```
//!
//!   with r_min, r_max the extreme raw scores of the calibration rows, r₂ the raw score
//!   above which [`ANCHOR_RECALL_HIGH`] = 98% of the calibration's danger drone-steps
//!   lie (so the high-risk zone, score ≥ θ2, catches 98% of danger on the runs it was
//!   fitted on; the test of docs/method.md §2a asks 90% on runs it was not fitted on — the 8 points
//!   are the margin for the difference) unless that holds more than
//!   [`ANCHOR_MAX_SHARE`] = 10% of the drone-steps, and r₁ the raw score above which
//!   [`ANCHOR_RECALL_ALERT`] = 99.5% lie (a danger drone-step is almost never "safe").
//!   When the calibration flights see fewer than [`MIN_DANGER_STEPS`] danger
//!   drone-steps (plain APF meets no conflict there: nothing to anchor on), r₁ and r₂
//!   fall back to the min–max positions θ1 and θ2 of [r_min, r_max]. Between knots the
//!   map is linear, outside it is clipped to 0 and 1. Danger is the label of
//!   [`crate::simulation::frame::danger`] (in conflict within T_c = 3 s).
//!
//!   Why quantiles of danger and not a fitted probability (isotonic or logistic
//!   P(danger | raw)): danger is rare (0.5–2% of drone-steps), so P(danger | raw) ≥ 0.7
//!   holds only at the very top of the raw scale and the high-risk zone would catch a
//!   small fraction of danger — the opposite of what the zones are for. Anchoring θ2
//!   on the recall keeps θ1 = 0.3 and θ2 = 0.7 and fixes the scale instead.
//! * `"apf-range"`: min–max of the raw scores of one plain-APF flight of the scenario
//!   (every 10th step), the first frame; kept for the record.

use crate::error::Result;
use crate::matrix::RowMajorView;
use crate::safety::model::SafetyModel;
use crate::safety::score_scale::Calibration;

/// θ2's knot: this share of the calibration's danger drone-steps lies above it.
pub const ANCHOR_RECALL_HIGH: f64 = 0.98;
/// … unless that puts more than this share of the calibration's drone-steps in the
/// high-risk zone: then θ2's knot is the raw score that holds this share.
pub const ANCHOR_MAX_SHARE: f64 = 0.1;
/// θ1's knot: this share of the calibration's danger drone-steps lies above it.
pub const ANCHOR_RECALL_ALERT: f64 = 0.995;
/// Fewer danger drone-steps than this leave the anchors at their min–max positions
/// (the 5% quantile of fewer than 20 values is their minimum).
pub const MIN_DANGER_STEPS: usize = 20;
/// Ridge penalty of the danger weighting (per unit of the class-balanced sample weight).
pub const RIDGE: f64 = 1e-2;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `log(1 + e^z)` without overflow.
fn softplus(z: f64) -> f64 {
    if z > 0.0 {
        z + (-z).exp().ln_1p()
    } else {
        z.exp().ln_1p()
    }
}

/// The danger weighting: a class-balanced, ridge-penalised logistic regression of the
/// danger label on the standardised indicator rows (K × M, row-major),
///
/// ```text
/// min_{w, b}  Σ_i c_i [log(1 + e^{z_i}) − y_i z_i] + (λ/2)|w|²,   z_i = w·y'_i + b,
/// ```
///
/// with c_i = 1/(2 K₊) for danger rows and 1/(2 K₋) for the others (each class weighs
/// ½: danger is 1–2% of drone-steps and would otherwise barely move the fit) and
/// λ = [`RIDGE`]; solved by Newton's method with step halving (deterministic, M + 1
/// unknowns). Returns w (the intercept does not rank), or `None` without at least
/// [`MIN_DANGER_STEPS`] danger rows and as many others.
pub fn danger_weights(standardised: &[f64], labels: &[bool], m: usize) -> Option<Vec<f64>> {
    let positives = labels.iter().filter(|&&l| l).count();
    let negatives = labels.len() - positives;
    if positives < MIN_DANGER_STEPS || negatives < MIN_DANGER_STEPS {
        return None;
    }
    let (cp, cn) = (0.5 / positives as f64, 0.5 / negatives as f64);
    let d = m + 1;
    let loss = |beta: &[f64]| -> f64 {
        let data: f64 = standardised
            .chunks_exact(m)
            .zip(labels)
            .map(|(y, &l)| {
                let z = dot(&beta[..m], y) + beta[m];
                if l {
                    cp * (softplus(z) - z)
                } else {
                    cn * softplus(z)
                }
            })
            .sum();
        data + 0.5 * RIDGE * dot(&beta[..m], &beta[..m])
    };
    let mut beta = vec![0.0; d];
    let mut current = loss(&beta);
    for _ in 0..100 {
        let mut gradient = nalgebra::DVector::<f64>::zeros(d);
        let mut hessian = nalgebra::DMatrix::<f64>::zeros(d, d);
        for (y, &l) in standardised.chunks_exact(m).zip(labels) {
            let z = dot(&beta[..m], y) + beta[m];
            let p = 1.0 / (1.0 + (-z).exp());
            let c = if l { cp } else { cn };
            let residual = c * (p - f64::from(u8::from(l)));
            let curvature = c * p * (1.0 - p);
            for a in 0..d {
                let xa = if a < m { y[a] } else { 1.0 };
                gradient[a] += residual * xa;
                for b in 0..=a {
                    let xb = if b < m { y[b] } else { 1.0 };
                    hessian[(a, b)] += curvature * xa * xb;
                }
            }
        }
        for a in 0..d {
            for b in 0..a {
                hessian[(b, a)] = hessian[(a, b)];
            }
            let penalty = if a < m { RIDGE } else { 1e-9 };
            hessian[(a, a)] += penalty;
            if a < m {
                gradient[a] += RIDGE * beta[a];
            }
        }
        let step = hessian.cholesky()?.solve(&gradient);
        let mut scale = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let trial: Vec<f64> = beta.iter().zip(step.iter()).map(|(b, s)| b - scale * s).collect();
            let value = loss(&trial);
            if value <= current {
                beta = trial;
                current = value;
                accepted = true;
                break;
            }
            scale *= 0.5;
        }
        if !accepted || scale * step.norm() < 1e-10 {
            break;
        }
    }
    beta.truncate(m);
    beta.iter().all(|w| w.is_finite()).then_some(beta)
}

/// The lower empirical quantile `sorted[⌊q (n − 1)⌋]` of sorted values.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    sorted[((q * (sorted.len() - 1) as f64).floor() as usize).min(sorted.len() - 1)]
}

/// The knots (raw, score) of the danger-anchored map from the raw scores of the
/// calibration rows and their labels (module docs). Raws strictly increase; a knot that
/// does not is dropped, except that θ2's wins over θ1's when the two coincide.
pub fn anchor_knots(raw: &[f64], labels: &[bool], theta1: f64, theta2: f64) -> Vec<[f64; 2]> {
    let lo = raw.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = raw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut danger: Vec<f64> = raw.iter().zip(labels).filter(|(_, &l)| l).map(|(&r, _)| r).collect();
    danger.sort_by(f64::total_cmp);
    let (r1, r2) = if danger.len() >= MIN_DANGER_STEPS {
        let mut all = raw.to_vec();
        all.sort_by(f64::total_cmp);
        let share_anchor = quantile(&all, 1.0 - ANCHOR_MAX_SHARE);
        (
            quantile(&danger, 1.0 - ANCHOR_RECALL_ALERT),
            quantile(&danger, 1.0 - ANCHOR_RECALL_HIGH).max(share_anchor),
        )
    } else {
        (lo + theta1 * (hi - lo), lo + theta2 * (hi - lo))
    };
    let mut knots: Vec<[f64; 2]> = Vec::with_capacity(4);
    // θ2's knot is the one the zones are for: when the danger's low quantiles tie
    // (few distinct encounters) r₁ = r₂, and it is θ1's knot that goes.
    let alert = if r1 < r2 { Some([r1, theta1]) } else { None };
    for knot in [Some([lo, 0.0]), alert, Some([r2, theta2]), Some([hi, 1.0])].into_iter().flatten() {
        match knots.last() {
            Some(last) if knot[0] <= last[0] => {}
            _ => knots.push(knot),
        }
    }
    knots
}

/// The danger-calibrated frame of the pooled indicator rows `rows` (K × M, row-major)
/// and their danger labels: the PCA on the rows (with μ = `variance_threshold`), for
/// `"danger-weighted"` the weighting [`danger_weights`] (when it can be fitted), and
/// the knots of [`anchor_knots`] for the zone thresholds θ1, θ2.
pub fn fit_scale(
    rows: &[f64],
    labels: &[bool],
    m: usize,
    calibration: Calibration,
    variance_threshold: f64,
    (theta1, theta2): (f64, f64),
) -> Result<SafetyModel> {
    let view = RowMajorView::new(rows, rows.len() / m, m)?;
    let (mut model, mut raw) = SafetyModel::fit_with_raw_scores(view, variance_threshold)?;
    if calibration == Calibration::DangerWeighted {
        let k = rows.len() / m;
        let mut standardised = vec![0.0; k * m];
        for (row, out) in rows.chunks_exact(m).zip(standardised.chunks_exact_mut(m)) {
            crate::safety::pca::standardise_row(&model.means, &model.stds, row, out);
        }
        if let Some(weights) = danger_weights(&standardised, labels, m) {
            raw = standardised.chunks_exact(m).map(|y| dot(&weights, y)).collect();
            model.danger_weights = weights;
        }
    }
    model.score_map = anchor_knots(&raw, labels, theta1, theta2);
    model.calibration = Some(calibration);
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::safety::score_scale::apply_knots;

    #[test]
    fn knots_put_theta2_at_the_recall_anchor() {
        // 1 000 safe rows at raw 0..1, 100 danger rows at raw 10..11.
        let mut raw: Vec<f64> = (0..1000).map(|i| i as f64 / 1000.0).collect();
        let mut labels = vec![false; 1000];
        raw.extend((0..100).map(|i| 10.0 + i as f64 / 100.0));
        labels.extend([true; 100]);
        let knots = anchor_knots(&raw, &labels, 0.3, 0.7);
        assert_eq!(knots, vec![[0.0, 0.0], [10.0, 0.3], [10.01, 0.7], [10.99, 1.0]]);
        let high = raw.iter().zip(&labels).filter(|(&r, &l)| l && apply_knots(&knots, r) >= 0.7).count();
        assert_eq!(high, 99);
        assert_eq!(apply_knots(&knots, -5.0), 0.0);
        assert_eq!(apply_knots(&knots, 50.0), 1.0);
        assert!((apply_knots(&knots, 5.0) - 0.15).abs() < 1e-12);
    }

    #[test]
    fn tied_danger_quantiles_keep_the_high_risk_knot() {
        // 1 000 safe rows at raw 0..1 and 100 danger rows all at raw 5: r₁ = r₂ = 5.
        let mut raw: Vec<f64> = (0..1000).map(|i| i as f64 / 1000.0).collect();
        let mut labels = vec![false; 1000];
        raw.extend([5.0; 100]);
        labels.extend([true; 100]);
        let knots = anchor_knots(&raw, &labels, 0.3, 0.7);
        assert_eq!(knots, vec![[0.0, 0.0], [5.0, 0.7]]);
        assert!(raw.iter().zip(&labels).all(|(&r, &l)| !l || apply_knots(&knots, r) >= 0.7));
    }

    #[test]
    fn without_danger_the_knots_are_min_max() {
        let raw: Vec<f64> = (0..=10).map(f64::from).collect();
        let knots = anchor_knots(&raw, &[false; 11], 0.3, 0.7);
        for r in [0.0, 2.5, 7.0, 10.0] {
            assert!((apply_knots(&knots, r) - r / 10.0).abs() < 1e-12);
        }
    }
}
