//! The safety filter under imperfect information (docs/method.md §7): margins derived
//! from the bounds on what a drone does not know, applied in the barrier.
//!
//! # The bounds
//! At a stated confidence — the one-sided normal quantile z = [`CONFIDENCE_Z`] (99.9%)
//! for every Gaussian error projected on the line of centres, to first order in the
//! error (the direction of that line is taken as known) — a drone's filter bounds, for a
//! partner whose information is τ_j old and with the actuator lag τ_a
//! (`sim.actuator_lag`; both drones predicted τ_a ahead, t_j = τ_j + τ_a):
//!
//! ```text
//! E_p = z √(2σ_p² + σ_v² (τ_a² + t_j²)) + ½ (a_max + δ₁) t_j² + ½ δ₁ τ_a²        (m)
//! E_v = z √2 σ_v + (a_max + δ₁) t_j + δ₁ τ_a                                      (m/s)
//! δ₂  = c z √2 σ_g,     δ₁ = c (|w| + z σ_g)                                      (m/s²)
//! ```
//!
//! E_p bounds the error of the separation: the two position estimates are independent
//! (own and observed noise, √2 σ_p per axis), the extrapolations over τ_a and t_j carry
//! the velocity noise, and the partner's unknown acceleration over t_j (its delivered
//! command, at most a_max, plus its disturbance δ₁) moves it by at most ½ (a_max + δ₁) t_j²
//! from the constant-velocity extrapolation. E_v bounds the error of the closing speed
//! the same way. δ₂ bounds the difference of the two drones' wind disturbances (the
//! constant wind cancels, the gusts do not), δ₁ one drone's (for a surface), from
//! [`crate::world::wind::WindParams`].
//!
//! # The robust barrier
//! The pair's half-space of [`super::barrier`] is built for the worst state within those
//! bounds and made robust to the disturbance (Jankovic, "Robust control barrier
//! functions for constrained stabilization of nonlinear systems", Automatica 96, 2018:
//! the barrier condition holds for every disturbance within its bound; the bounds from
//! the noise at a stated confidence follow the probabilistic safety barrier certificates
//! of Luo, Sun and Kapoor, NeurIPS 2020, which turn the chance constraint of a Gaussian
//! error into a deterministic tightening):
//!
//! ```text
//! D_s → D_s + E_p                    (the separation inflated by the distance error)
//! Δv  → Δv − E_v n̂                   (the pair closing faster by the speed error)
//! A   → A − δ₂                        (the braking left after the worst disturbance)
//! b   → b − d δ₂                      (the disturbance's worst effect on d̈ d)
//! ```
//!
//! and then shared as before (the slack by αᵢ/(αᵢ + αⱼ), a correction whole). A surface
//! the same way with E_p = z σ_p, E_v = z σ_v (the obstacle map is exact, the own
//! estimate is not), α → α − δ₁ and b → b − δ₁. A budget the disturbance would consume
//! entirely keeps [`BUDGET_FLOOR`] of itself: the barrier then still steers away, but the
//! guarantee does not hold (docs/method.md §7 says when).

use super::barrier::{pair_half_space, surface_half_space};
use super::solver::HalfSpace;
use crate::math::Vector;
use crate::world::wind::WindParams;

/// z: the one-sided standard normal quantile at 99.9%, Φ⁻¹(0.999).
pub const CONFIDENCE_Z: f64 = 3.090_232_306_167_813;

/// The share of a braking budget kept when the disturbance bound would exceed it.
pub const BUDGET_FLOOR: f64 = 0.05;

/// How much a drone's filter does not know about one partner or surface.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Margins {
    /// E_p, m: the bound on the error of the separation (or clearance).
    pub position: f64,
    /// E_v, m/s: the bound on the error of the closing speed.
    pub closing: f64,
    /// δ, m/s²: the bound on the disturbance of the pair's relative (or the drone's own)
    /// acceleration along the line.
    pub disturbance: f64,
}

impl Margins {
    /// No margin: the barrier of docs/method.md §4b as it is.
    pub const NONE: Margins = Margins { position: 0.0, closing: 0.0, disturbance: 0.0 };

    /// True when every margin is 0.
    pub fn is_none(&self) -> bool {
        *self == Self::NONE
    }
}

/// The bounds a drone's filter works with (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Uncertainty {
    /// σ_p, m.
    pub position_noise: f64,
    /// σ_v, m/s.
    pub velocity_noise: f64,
    /// τ_a, s.
    pub lag: f64,
    /// a_max, m/s².
    pub a_max: f64,
    /// δ₁, m/s².
    pub drone_disturbance: f64,
    /// δ₂, m/s².
    pub pair_disturbance: f64,
}

impl Uncertainty {
    /// The bounds of a world with sensing noise (σ_p, σ_v), actuator lag `lag`, the
    /// acceleration limit `a_max` and `wind`.
    pub fn new(position_noise: f64, velocity_noise: f64, lag: f64, a_max: f64, wind: &WindParams) -> Self {
        Self {
            position_noise,
            velocity_noise,
            lag,
            a_max,
            drone_disturbance: wind.drone_bound(CONFIDENCE_Z),
            pair_disturbance: wind.pair_bound(CONFIDENCE_Z),
        }
    }

    /// True when nothing is uncertain: every margin is 0.
    pub fn is_none(&self) -> bool {
        self.position_noise == 0.0
            && self.velocity_noise == 0.0
            && self.lag == 0.0
            && self.drone_disturbance == 0.0
            && self.pair_disturbance == 0.0
    }

    /// The margins of a pair whose partner information is `age` s old (module docs).
    pub fn pair(&self, age: f64) -> Margins {
        let z = CONFIDENCE_Z;
        let (sp, sv, lag, d1) = (self.position_noise, self.velocity_noise, self.lag, self.drone_disturbance);
        let t = age + lag;
        let reach = self.a_max + d1;
        let spread = (2.0 * sp * sp + sv * sv * (lag * lag + t * t)).sqrt();
        Margins {
            position: z * spread + 0.5 * reach * t * t + 0.5 * d1 * lag * lag,
            closing: z * std::f64::consts::SQRT_2 * sv + reach * t + d1 * lag,
            disturbance: self.pair_disturbance,
        }
    }

    /// The margins of a surface (module docs).
    pub fn surface(&self) -> Margins {
        let z = CONFIDENCE_Z;
        let lag = self.lag;
        let d1 = self.drone_disturbance;
        let spread = (self.position_noise.powi(2) + (self.velocity_noise * lag).powi(2)).sqrt();
        Margins {
            position: z * spread + 0.5 * d1 * lag * lag,
            closing: z * self.velocity_noise + d1 * lag,
            disturbance: d1,
        }
    }
}

/// [`pair_half_space`] for the worst state within `margins` (module docs). `dp`, `dv`:
/// i minus j, as estimated; `braking_own` αᵢ, `braking_other` αⱼ (0 for a partner that
/// does not brake: it then takes no share).
pub fn robust_pair_half_space(
    dp: Vector,
    dv: Vector,
    separation: f64,
    braking_own: f64,
    braking_other: f64,
    gamma: f64,
    margins: &Margins,
) -> (HalfSpace, bool) {
    let budget = braking_own + braking_other;
    let share = if budget > 0.0 { braking_own / budget } else { 1.0 };
    let kept = (budget - margins.disturbance).max(BUDGET_FLOOR * budget);
    let d = dp.norm();
    let along = if d > 0.0 { dp / d } else { Vector::zeros() };
    let worst = dv - along * margins.closing;
    // αⱼ = 0 makes the share 1: the offset comes back unshared, the whole b.
    let (half_space, inside) = pair_half_space(dp, worst, separation + margins.position, kept, 0.0, gamma);
    let b = if inside { half_space.offset } else { half_space.offset - d * margins.disturbance };
    (HalfSpace { normal: half_space.normal, offset: if b >= 0.0 { share * b } else { b } }, inside)
}

/// [`surface_half_space`] for the worst state within `margins` (module docs).
pub fn robust_surface_half_space(
    clearance: f64,
    outward: Vector,
    velocity: Vector,
    separation: f64,
    braking: f64,
    gamma: f64,
    margins: &Margins,
) -> (HalfSpace, bool) {
    let kept = (braking - margins.disturbance).max(BUDGET_FLOOR * braking);
    let worst = velocity - outward * margins.closing;
    let (half_space, inside) =
        surface_half_space(clearance, outward, worst, separation + margins.position, kept, gamma);
    let offset = if inside { half_space.offset } else { half_space.offset - margins.disturbance };
    (HalfSpace { normal: half_space.normal, offset }, inside)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_margins_the_robust_barrier_is_the_barrier() {
        for (dp, dv) in [
            (Vector::new(20.0, 1.0, 0.0), Vector::new(-5.0, 0.5, 0.0)),
            (Vector::new(30.0, -4.0, 2.0), Vector::new(3.0, 0.0, 1.0)),
            (Vector::new(10.0, 0.0, 0.0), Vector::new(-1.0, 0.0, 0.0)),
        ] {
            for other in [10.0 / 3.0, 0.0] {
                let plain = pair_half_space(dp, dv, 15.0, 10.0 / 3.0, other, 1.0);
                let robust = robust_pair_half_space(dp, dv, 15.0, 10.0 / 3.0, other, 1.0, &Margins::NONE);
                assert!((plain.0.offset - robust.0.offset).abs() <= 1e-12 * plain.0.offset.abs().max(1.0));
                assert_eq!((plain.0.normal, plain.1), (robust.0.normal, robust.1));
            }
        }
    }

    /// Each margin only tightens: a larger E_p, E_v or δ never admits an acceleration the
    /// smaller one refused (the offset of −Δpᵀ aᵢ ≤ b never grows).
    #[test]
    fn margins_tighten_the_half_space() {
        let (dp, dv) = (Vector::new(40.0, 3.0, 0.0), Vector::new(-8.0, 1.0, 0.0));
        let alpha = 10.0 / 3.0;
        let base = Margins { position: 1.0, closing: 0.5, disturbance: 0.5 };
        let offset = |m: Margins| robust_pair_half_space(dp, dv, 15.0, alpha, alpha, 1.0, &m).0.offset;
        let b0 = offset(base);
        for more in [
            Margins { position: 2.0, ..base },
            Margins { closing: 1.5, ..base },
            Margins { disturbance: 1.5, ..base },
        ] {
            assert!(offset(more) <= b0, "{more:?}: {} > {b0}", offset(more));
        }
    }

    #[test]
    fn the_margins_grow_with_the_age_of_the_information() {
        let wind = WindParams { x: 3.0, gust: 1.0, ..WindParams::default() };
        let u = Uncertainty::new(0.5, 0.2, 0.1, 10.0, &wind);
        let (young, old) = (u.pair(0.0), u.pair(0.3));
        assert!(old.position > young.position && old.closing > young.closing);
        assert_eq!(young.disturbance, old.disturbance);
        // A partner that reports its exact state with no lag: no margin but the wind's.
        let calm = Uncertainty::new(0.0, 0.0, 0.0, 10.0, &WindParams::default());
        assert!(calm.is_none() && calm.pair(0.0).is_none() && calm.surface().is_none());
    }
}
