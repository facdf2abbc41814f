//! The drones' dynamics: a double integrator stepped every Δt, each commanded
//! acceleration clipped to a_max and each velocity to v_max (docs/method.md §3 "Limits"):
//!
//! ```text
//! a ← a·min(1, a_max/|a|),   v ← clip(v + a Δt, v_max),   p ← p + v Δt
//! ```
//!
//! ([`step_drone`], [`integrate`]; semi-implicit Euler: the position moves with the
//! new velocity), and its prediction over a horizon H under one held command
//! ([`predict`], the look-ahead's model).
//!
//! The world beyond that (docs/method.md §7), each off by default, in [`step_in_world`]:
//! planar flight (`sim.planar`: no vertical acceleration or velocity, every drone at its
//! start altitude), a first-order actuator lag (`sim.actuator_lag` τ: the delivered
//! acceleration follows the clipped command, `a_d ← a_d + (a − a_d)(1 − e^{−Δt/τ})`, the
//! exact discretisation of `τ ȧ_d = a − a_d` for a command held over the step), and a
//! disturbance acceleration (the wind, [`crate::world::wind`]) added to what the drone
//! delivers.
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
/// to `a_max` and every velocity to `v_max`, and in planar flight keeps both horizontal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Speed limit v_max, m/s (paper: 15).
    pub v_max: f64,
    /// Acceleration limit a_max, m/s² (paper: 10).
    pub a_max: f64,
    /// Planar flight (`sim.planar`): accelerations and velocities are horizontal.
    pub planar: bool,
}

impl Default for Limits {
    fn default() -> Self {
        Self { v_max: 15.0, a_max: 10.0, planar: false }
    }
}

impl Limits {
    /// `a` as the drone can fly it: its horizontal part in planar flight, else `a`.
    #[inline]
    pub fn in_plane(&self, a: Vector) -> Vector {
        if self.planar {
            horizontal(a)
        } else {
            a
        }
    }
}

/// The horizontal part of `v` (z set to 0).
#[inline]
pub fn horizontal(v: Vector) -> Vector {
    Vector::new(v.x, v.y, 0.0)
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
    /// Planar flight (`sim.planar`, default false): every drone holds its start
    /// altitude; controllers, the safety filter and the integrator work in the
    /// horizontal plane (docs/method.md §7).
    pub planar: bool,
    /// Actuator time constant τ, s (`sim.actuator_lag`, default 0: the command is
    /// delivered at once).
    pub actuator_lag: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        let Limits { v_max, a_max, planar } = Limits::default();
        Self { dt: 0.05, duration: 200.0, v_max, a_max, planar, actuator_lag: 0.0 }
    }
}

impl SimParams {
    /// The dynamic limits a controller's commands are clipped to.
    pub fn limits(&self) -> Limits {
        Limits { v_max: self.v_max, a_max: self.a_max, planar: self.planar }
    }

    /// True when the integrator is the plain double integrator of the module docs: no
    /// planar flight, no actuator lag.
    pub fn is_plain(&self) -> bool {
        !self.planar && self.actuator_lag == 0.0
    }

    /// The lag's share per step, `1 − e^{−Δt/τ}` (1 without a lag).
    pub fn lag_share(&self) -> f64 {
        if self.actuator_lag > 0.0 {
            -(-self.dt / self.actuator_lag).exp_m1()
        } else {
            1.0
        }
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

/// One step Δt of drone (`p`, `v`) in the world of docs/method.md §7: the command `a`
/// (m/s²) clipped to a_max, delivered through the actuator lag into `delivered` (its
/// state, m/s²; with no lag it becomes the clipped command), plus the `disturbance`
/// (m/s²); in planar flight the vertical parts are dropped, so `p.z` stays put.
/// `lag_share` is [`SimParams::lag_share`]. Without lag, disturbance or planar flight
/// this is [`step_drone`]'s arithmetic.
#[inline]
pub fn step_in_world(
    p: &mut Vector,
    v: &mut Vector,
    delivered: &mut Vector,
    a: &Vector,
    disturbance: Vector,
    sim: &SimParams,
    lag_share: f64,
) {
    let a = clip_norm(*a, sim.a_max);
    *delivered = if sim.actuator_lag > 0.0 { *delivered + (a - *delivered) * lag_share } else { a };
    let total = *delivered + disturbance;
    let limits = sim.limits();
    *v = limits.in_plane(clip_norm(*v + limits.in_plane(total) * sim.dt, sim.v_max));
    *p += *v * sim.dt;
}

/// [`step_in_world`] for every drone: drone i under `accelerations[i]` with its
/// `delivered[i]` and `disturbances[i]` (none: 0), as `par` says (each drone on its own).
pub fn integrate_in_world(
    positions: &mut [Vector],
    velocities: &mut [Vector],
    delivered: &mut [Vector],
    accelerations: &[Vector],
    disturbances: Option<&[Vector]>,
    sim: &SimParams,
    par: Parallelism,
) {
    let share = sim.lag_share();
    let drones = positions.par_iter_mut().zip(velocities.par_iter_mut()).zip(delivered.par_iter_mut());
    par.for_each(drones.zip(accelerations.par_iter()).enumerate(), |(i, (((p, v), d), a))| {
        let disturbance = disturbances.map_or(Vector::zeros(), |all| all[i]);
        step_in_world(p, v, d, a, disturbance, sim, share)
    });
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
/// In planar flight the command's horizontal part is held.
pub fn predict(p: Vector, v: Vector, a: &Vector, horizon: f64, limits: Limits) -> (Vector, Vector) {
    let a = clip_norm(limits.in_plane(*a), limits.a_max);
    let v_end = clip_norm(v + a * horizon, limits.v_max);
    (p + (v + v_end) * (0.5 * horizon), v_end)
}
