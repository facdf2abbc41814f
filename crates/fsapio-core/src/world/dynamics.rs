//! The drones' dynamics: a double integrator stepped every Δt, each commanded
//! acceleration clipped to a_max and each velocity to v_max (docs/method.md §1):
//!
//! ```text
//! a ← a·min(1, a_max/|a|),   v ← clip(v + a Δt, v_max),   p ← p + v Δt
//! ```
//!
//! ([`step_drone`], [`integrate`]; semi-implicit Euler: the position moves with the
//! new velocity), and its prediction over a horizon H under one held command
//! ([`predict`], the look-ahead's model).
//!
//! The types sit here, below the safety filter, the controllers and the scenario,
//! because all of them read the same limits: the filter's braking budget and partner
//! ranges, the controllers' [`Limits`], and the scenario's `[sim]` section, which is a
//! [`SimParams`].

use crate::error::{FsapioError, Result};
use crate::math::{clip_norm, Vector};
use crate::parallel::Parallelism;
use rayon::prelude::*;

/// The dynamic limits of the drones: the simulator clips every commanded acceleration
/// to `a_max` and every velocity to `v_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Speed limit v_max, m/s (paper: 15).
    pub v_max: f64,
    /// Acceleration limit a_max, m/s² (paper: 10).
    pub a_max: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { v_max: 15.0, a_max: 10.0 }
    }
}

/// Time stepping and dynamic limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimParams {
    /// Δt, s (paper: 0.05).
    pub dt: f64,
    /// Duration T, s (paper: 200).
    pub duration: f64,
    /// Speed limit v_max, m/s (paper: 15).
    pub v_max: f64,
    /// Acceleration limit a_max, m/s² (paper: 10).
    pub a_max: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        let Limits { v_max, a_max } = Limits::default();
        Self { dt: 0.05, duration: 200.0, v_max, a_max }
    }
}

impl SimParams {
    /// The dynamic limits a controller's commands are clipped to.
    pub fn limits(&self) -> Limits {
        Limits { v_max: self.v_max, a_max: self.a_max }
    }

    /// Checks Δt ≤ T (each value's own range is checked by the parameter table): a run
    /// takes round(T/Δt) steps, so a Δt above T gives at most one step, and beyond 2T
    /// none (a run that reports its arrival time as 0 s). (The scenario checks
    /// round(T/Δt) against the step limit, `Scenario::flight_steps`.)
    pub fn validate(&self) -> Result<()> {
        if self.dt > self.duration {
            return Err(FsapioError::Invalid {
                name: "sim.dt",
                problem: format!(
                    "must be at most sim.duration (a run takes duration/dt steps); got dt = {}, duration = {}",
                    self.dt, self.duration
                ),
            });
        }
        Ok(())
    }
}

/// One step Δt of drone (`p`, `v`) under the command `a` (m/s²): the formula of the
/// module docs.
pub fn step_drone(p: &mut Vector, v: &mut Vector, a: &Vector, sim: &SimParams) {
    let a = clip_norm(*a, sim.a_max);
    *v = clip_norm(*v + a * sim.dt, sim.v_max);
    *p += *v * sim.dt;
}

/// [`step_drone`] for every drone, drone i under `accelerations[i]`, as `par` says:
/// each drone on its own, so the same result serially or in parallel.
pub fn integrate(
    positions: &mut [Vector],
    velocities: &mut [Vector],
    accelerations: &[Vector],
    sim: &SimParams,
    par: Parallelism,
) {
    let drones = positions.par_iter_mut().zip(velocities.par_iter_mut()).zip(accelerations.par_iter());
    par.for_each(drones, |((p, v), a)| step_drone(p, v, a, sim));
}

/// The state (p', v') a drone at (`p`, `v`) reaches after holding the command `a`
/// (m/s²) for `horizon` H seconds, as the look-ahead predicts it (docs/method.md §4):
///
/// ```text
/// a ← a·min(1, a_max/|a|),  v' = clip(v + a H, v_max),  p' = p + ½ (v + v') H
/// ```
///
/// constant acceleration, the speed clip applied at the end of the horizon: the
/// continuous-time limit of H/Δt [`step_drone`]s while the speed stays below v_max.
pub fn predict(p: Vector, v: Vector, a: &Vector, horizon: f64, limits: Limits) -> (Vector, Vector) {
    let a = clip_norm(*a, limits.a_max);
    let v_end = clip_norm(v + a * horizon, limits.v_max);
    (p + (v + v_end) * (0.5 * horizon), v_end)
}
