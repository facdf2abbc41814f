//! Deadlock resolution under the safety filter: the right-hand rule.
//!
//! A barrier filter can hold a drone in an equilibrium short of its goal: its nominal
//! command pushes toward the goal, the constraint of a neighbour (or a surface) in the way
//! cancels the push, and the drone comes to rest with the filter active. Wang, Ames and
//! Egerstedt (IEEE T-RO 33(3), 2017), who give the barrier of [`crate::filter::barrier`],
//! note such deadlocks and resolve them by perturbing the nominal command; Grover, Liu and
//! Sycara (*Deadlock analysis and resolution for multi-robot systems*, WAFR 2020) show that
//! they are exactly the states where the nominal command is opposed by the normals of the
//! active constraints, and resolve them by turning the nominal command along the
//! constraint's tangent; Zhou, Wang, Bandyopadhyay and Schwager (*Fast, on-line collision
//! avoidance for dynamic vehicles using buffered Voronoi cells*, IEEE RA-L 2(2), 2017) fix
//! the tangent's sense once for all robots, the **right-hand rule**, so that two robots
//! blocking each other turn in opposite senses and pass.
//!
//! # Detection (no memory)
//! Drone i is **deadlocked** when, with the filter on,
//! 1. it has not arrived: `|x_g − p| > metrics.arrival_tolerance`;
//! 2. it makes no progress toward the target: `v·ê_g ≤ v_s`, ê_g the unit vector to the
//!    target, v_s = 0.5 m/s (the stall speed of the `stalled` metric);
//! 3. the filter takes the progress away: the nominal command â pushes toward the target
//!    (`â·ê_g > 0`) and the filtered one Π(â) (the QP of [`crate::filter::solver`] on the
//!    drone's constraints) does not (`Π(â)·ê_g ≤ ε |â|`, ε = 0.05);
//! 4. the target is not inside the blocking partner's separation (|x_g − p_j| ≥ D_s): such
//!    a goal cannot be reached while the partner stays, and no turn makes it reachable
//!    ([`crate::filter::unreachable_goals`] reports it at the start).
//!
//! The three conditions hold at an equilibrium and persist for as long as nothing
//! changes, so "no progress over a window" needs no window here: the drone's velocity
//! is the memory (a drone that was moving toward its goal a moment ago still is). No
//! state is carried between steps, so a saved simulation resumes exactly.
//!
//! # Resolution
//! The blocking constraint is the active half-space at Π(â) whose normal n̂ is most
//! opposed to the goal (largest n̂·ê_g; for a partner, n̂ points from i to it). The
//! nominal command gets a tangential push to the right of the blocker, in the horizontal
//! plane:
//!
//! ```text
//! t̂ = normalise(n̂ × ẑ)   (n̂ ∦ ẑ; else normalise(n̂ × x̂))
//! â' = â + |â| t̂
//! ```
//!
//! the same handedness as the fields' pair swirl (ẑ × away = n̂ × ẑ), so the field and
//! the rule turn the same way. Two drones blocking each other head-on both turn right
//! and pass; a drone behind a parked one goes round it. The filter still projects â',
//! so the guarantee is untouched: the rule changes only what the filter is asked for.
//! It never leaves the horizontal plane, so it works in planar flight.

use crate::control::controller::StepContext;
use crate::filter::{solve, HalfSpace};
use crate::math::Vector;

/// v_s, m/s: below this goal-ward speed a drone makes no progress (the `stalled`
/// metric's stall speed).
pub const STALL_SPEED: f64 = 0.5;

/// ε: the filtered command's goal-ward share of |â| below which the filter has taken
/// the progress away.
pub const NO_PROGRESS: f64 = 0.05;

/// The unit normal of the constraint that blocks drone `i` (module docs), when it is
/// deadlocked under `nominal` with the filter half-spaces `constraints`; `None` otherwise.
/// `separations` gives, per constraint, the partner's position and D_s (`None` for a
/// surface), for condition 4.
pub fn blocking_normal(
    ctx: &StepContext<'_>,
    i: usize,
    nominal: &Vector,
    constraints: &[HalfSpace],
    partners: &[Option<(Vector, f64)>],
) -> Option<Vector> {
    let p = ctx.positions[i];
    let to_target = ctx.targets[i] - p;
    let distance = to_target.norm();
    if distance <= ctx.separation.arrival_tolerance || constraints.is_empty() {
        return None;
    }
    let e = to_target / distance;
    let magnitude = nominal.norm();
    if ctx.velocities[i].dot(&e) > STALL_SPEED || nominal.dot(&e) <= 0.0 || magnitude == 0.0 {
        return None;
    }
    let filtered = solve(*nominal, constraints, ctx.limits.a_max).point;
    if filtered.dot(&e) > NO_PROGRESS * magnitude {
        return None;
    }
    // The active constraint most opposed to the goal.
    let slack = 1e-6 * ctx.limits.a_max.max(1.0);
    let mut best: Option<(f64, Vector, usize)> = None;
    for (k, h) in constraints.iter().enumerate() {
        let len = h.normal.norm();
        if len == 0.0 || h.violation(&filtered) < -slack {
            continue;
        }
        let n = h.normal / len;
        let opposed = n.dot(&e);
        if best.is_none_or(|(b, _, _)| opposed > b) {
            best = Some((opposed, n, k));
        }
    }
    let (_, normal, k) = best?;
    if let Some(Some((partner, separation))) = partners.get(k) {
        if (ctx.targets[i] - partner).norm() < *separation {
            return None;
        }
    }
    Some(normal)
}

/// â' = â + |â| t̂ with t̂ the right-hand tangent of `normal` (module docs).
pub fn right_hand_detour(nominal: &Vector, normal: &Vector) -> Vector {
    let mut tangent = normal.cross(&Vector::z());
    if tangent.norm_squared() < 1e-12 {
        tangent = normal.cross(&Vector::x());
    }
    nominal + tangent.normalize() * nominal.norm()
}
