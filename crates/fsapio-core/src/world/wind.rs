//! Wind (`[wind]`, docs/method.md §7): a constant wind plus seeded gusts, acting on every
//! drone as a disturbance acceleration it must reject.
//!
//! # The model
//! A drone's airframe feels the linear drag `−c (v − w_air)` of the air moving at
//! w_air. The double integrator of [`crate::world::dynamics`] is the drone's motion in
//! calm air (its own drag there is part of what its acceleration command already
//! delivers), so the wind adds, relative to calm air, the disturbance
//!
//! ```text
//! d_i = c (w + g_i)          (m/s²)
//! ```
//!
//! with w = (`wind.x`, `wind.y`, 0) the constant wind (m/s, world axes) and g_i drone
//! i's gust velocity. c = `wind.drag` (1/s) is the linear drag per unit mass: the
//! default 0.5 s⁻¹ is the translational drag of the quadrotor model of Luukkonen
//! ("Modelling and control of quadcopter", Aalto University, 2011: A = 0.25 kg/s for a
//! 0.468 kg airframe, 0.53 s⁻¹).
//!
//! The gusts are a first-order Gauss–Markov process per drone and axis, the usual
//! approximation of the Dryden turbulence model of MIL-F-8785C (a first-order filter
//! of white noise), stepped exactly:
//!
//! ```text
//! g ← φ g + σ_g √(1 − φ²) ξ,    φ = e^{−Δt/T_g},    ξ ~ N(0, I)
//! ```
//!
//! stationary with standard deviation σ_g = `wind.gust` (m/s) per axis and correlation
//! time T_g = `wind.gust_time` (s; default 6 s, the Dryden low-altitude vertical scale
//! L_w = h at the built-in scenarios' altitude of 60 m over their cruise speed of
//! 10 m/s, L/V; the three axes share it, a simplification of Dryden's longer
//! horizontal scales that makes the gusts vary faster, i.e. harder to reject). g starts
//! from its stationary distribution, so the wind is statistically the same at every
//! step; each drone's gusts are independent of the others' (a conservative choice for
//! the pairs: correlated gusts would cancel between neighbours). ξ is drawn
//! counter-based ([`crate::world::noise`]) from the run's seed, the step and the drone.
//!
//! # What the drones know
//! Nothing of the wind itself: neither w nor g enters any controller, which reject the
//! disturbance through feedback (the attraction and damping toward the target). The
//! safety filter knows the wind's *rating* — the bounds c (|w| + z σ_g) on one drone and
//! c z √2 σ_g on a pair's relative acceleration at its stated confidence z — and takes
//! them from its braking budget (docs/method.md §7).

use crate::math::Vector;
use crate::parallel::Parallelism;
use crate::world::noise::{Draw, Stream};
use rayon::prelude::*;

/// The wind (`wind.*`). Default: calm (no wind, no gusts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindParams {
    /// Constant wind along world x, m/s (`wind.x`, default 0).
    pub x: f64,
    /// Constant wind along world y, m/s (`wind.y`, default 0).
    pub y: f64,
    /// Gust standard deviation σ_g per axis, m/s (`wind.gust`, default 0).
    pub gust: f64,
    /// Linear drag per unit mass c, 1/s (`wind.drag`, default 0.5).
    pub drag: f64,
    /// Gust correlation time T_g, s (`wind.gust_time`, default 6).
    pub gust_time: f64,
}

impl Default for WindParams {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0, gust: 0.0, drag: 0.5, gust_time: 6.0 }
    }
}

impl WindParams {
    /// True when the air is calm (no constant wind, no gusts) or has no grip (c = 0).
    pub fn is_calm(&self) -> bool {
        (self.x == 0.0 && self.y == 0.0 && self.gust == 0.0) || self.drag == 0.0
    }

    /// The constant wind w, m/s.
    pub fn wind(&self) -> Vector {
        Vector::new(self.x, self.y, 0.0)
    }

    /// The disturbance bound on one drone along any direction at the normal quantile
    /// `z`: c (|w| + z σ_g), m/s².
    pub fn drone_bound(&self, z: f64) -> f64 {
        if self.is_calm() {
            0.0
        } else {
            self.drag * (self.wind().norm() + z * self.gust)
        }
    }

    /// The bound on the difference of two drones' disturbances along any direction at
    /// the normal quantile `z`: c z √2 σ_g, m/s² (the constant wind cancels).
    pub fn pair_bound(&self, z: f64) -> f64 {
        if self.is_calm() {
            0.0
        } else {
            self.drag * z * std::f64::consts::SQRT_2 * self.gust
        }
    }
}

/// The gust velocity of every drone (m/s), stepped as in the module docs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Gusts {
    velocities: Vec<Vector>,
}

impl Gusts {
    /// The gusts of `n` drones at step 0: drawn from the stationary distribution.
    pub fn new(n: usize, wind: &WindParams, seed: u64) -> Self {
        let velocities = (0..n)
            .map(|i| {
                let z = Draw::new(seed, Stream::Gust, u64::MAX, i as u64, 0).normals6();
                Vector::new(z[0], z[1], z[2]) * wind.gust
            })
            .collect();
        Self { velocities }
    }

    /// Gusts with the given velocities (a restored state's).
    pub fn from_velocities(velocities: Vec<Vector>) -> Self {
        Self { velocities }
    }

    /// The gust velocities, m/s.
    pub fn velocities(&self) -> &[Vector] {
        &self.velocities
    }

    /// Writes every drone's disturbance d_i = c (w + g_i), m/s², into `out`.
    pub fn disturbances(&self, wind: &WindParams, out: &mut Vec<Vector>) {
        let w = wind.wind();
        out.clear();
        out.extend(self.velocities.iter().map(|g| (w + g) * wind.drag));
    }

    /// One step Δt = `dt` from step `step` to the next, each drone on its own (the same
    /// result serially or in parallel).
    pub fn advance(&mut self, wind: &WindParams, seed: u64, step: u64, dt: f64, par: Parallelism) {
        if wind.gust == 0.0 {
            return;
        }
        let phi = (-dt / wind.gust_time).exp();
        let spread = wind.gust * (1.0 - phi * phi).sqrt();
        par.for_each(self.velocities.par_iter_mut().enumerate(), |(i, g)| {
            let z = Draw::new(seed, Stream::Gust, step, i as u64, 0).normals6();
            *g = *g * phi + Vector::new(z[0], z[1], z[2]) * spread;
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stepped process keeps the stationary spread σ_g and has the autocorrelation
    /// e^{−kΔt/T_g} at lag k (pooled over 2 000 drones and 200 steps, within 5 standard
    /// errors).
    #[test]
    fn the_gusts_are_a_stationary_gauss_markov_process() {
        let wind = WindParams { gust: 2.0, gust_time: 1.0, ..WindParams::default() };
        let (n, steps, dt) = (2000, 200, 0.05);
        let mut gusts = Gusts::new(n, &wind, 9);
        let mut series = vec![Vec::new(); n];
        for step in 0..steps {
            for (i, g) in gusts.velocities().iter().enumerate() {
                series[i].push(g.x);
            }
            gusts.advance(&wind, 9, step as u64, dt, Parallelism::Serial);
        }
        let all: Vec<f64> = series.iter().flatten().copied().collect();
        let var = all.iter().map(|g| g * g).sum::<f64>() / all.len() as f64;
        // Correlated samples: n independent series of steps/(2 T_g/Δt) effective samples.
        let effective = n as f64 * steps as f64 * dt / (2.0 * wind.gust_time);
        assert!((var / 4.0 - 1.0).abs() < 5.0 * (2.0 / effective).sqrt(), "variance {var}");
        let lag = 10;
        let cov = series.iter().flat_map(|s| s.windows(lag + 1).map(|w| w[0] * w[lag])).sum::<f64>()
            / (n * (steps - lag)) as f64;
        let expected = (-(lag as f64) * dt / wind.gust_time).exp();
        assert!((cov / var - expected).abs() < 5.0 * (2.0 / effective).sqrt(), "{} vs {expected}", cov / var);
    }
}
