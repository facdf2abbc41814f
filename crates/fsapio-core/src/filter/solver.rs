//! The per-drone safety QP, solved exactly by an incremental algorithm:
//!
//! ```text
//! a* = argmin ‖a − â‖²   subject to   nₖᵀ a ≤ bₖ (k = 1..m),   ‖a‖ ≤ r
//! ```
//!
//! Three variables, a ball and a few half-spaces: the randomised-incremental scheme that
//! RVO2-3D uses for its velocity programme (van den Berg, Guy, Snape, Lin, Manocha;
//! `linearProgram3` with its fallback `linearProgram4`) solves it exactly in O(m²)
//! worst case, a few hundred flops at m = 10, with no iteration tolerance.
//!
//! Why it is exact: the objective is strictly convex, so when the optimum of the first
//! k − 1 constraints violates constraint k, the optimum of the first k lies on plane k.
//! On that plane the distance to â is, by Pythagoras, the distance to â's projection,
//! so the problem drops to a disc (plane ∩ ball) with lines; the same argument drops it
//! again to a segment of a line, where the optimum is a clamp.
//!
//! When the half-spaces and the ball do not intersect, the command returned minimises
//! the largest violation `max_k (nₖᵀ a − bₖ)/‖nₖ‖` over the ball (each constraint
//! measured as a distance, m/s²): the same incremental scheme on the linear programme
//! `min t s.t. n̂ₖᵀ a − b̂ₖ ≤ t`, where the bisector planes of two constraints keep the
//! active one the worst. Among the minimisers of that programme the point is not unique;
//! the one returned is the one the incremental order reaches.
//!
//! Normals need not be unit (they are normalised here); a zero normal is the constant
//! constraint `0 ≤ b`: ignored when `b ≥ 0`, otherwise it makes the problem infeasible
//! with violation −b and does not move the point.

use crate::math::Vector;

/// One half-space `normalᵀ a ≤ offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace {
    /// Outward normal n (any length > 0).
    pub normal: Vector,
    /// Offset b: the constraint is `nᵀ a ≤ b`.
    pub offset: f64,
}

impl HalfSpace {
    /// How far `a` lies outside, `(nᵀ a − b)/‖n‖` (m/s² for acceleration constraints),
    /// ≤ 0 inside; for a zero normal the constant violation `−b` (≤ 0 when `b ≥ 0`).
    pub fn violation(&self, a: &Vector) -> f64 {
        match unit(self) {
            Some(plane) => plane.violation(a),
            None => -self.offset,
        }
    }
}

/// What [`solve`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// The command a*: the projection when feasible, the least-maximal-violation point otherwise.
    pub point: Vector,
    /// Whether the half-spaces and the ball intersect.
    pub feasible: bool,
    /// `max(0, max_k (nₖᵀ a* − bₖ)/‖nₖ‖)`, m/s² (0 when feasible up to rounding).
    pub max_violation: f64,
}

/// A violation below this (m/s², after normalisation) counts as satisfied: rounding of
/// the projections, far below anything the tests compare (1e-6).
const SLACK: f64 = 1e-10;
/// Two unit normals with `‖n₁ × n₂‖² ≤ PARALLEL` are treated as parallel.
const PARALLEL: f64 = 1e-20;

/// A plane in unit form: `n·a ≤ b`, ‖n‖ = 1.
#[derive(Debug, Clone, Copy)]
struct Plane {
    n: Vector,
    b: f64,
}

impl Plane {
    fn violation(&self, a: &Vector) -> f64 {
        self.n.dot(a) - self.b
    }
}

/// The constraint normalised; `None` for a zero normal.
fn unit(h: &HalfSpace) -> Option<Plane> {
    let len = h.normal.norm();
    (len > 0.0 && len.is_finite()).then(|| Plane { n: h.normal / len, b: h.offset / len })
}

/// Solves the QP. `target` is â, `radius` the ball radius r ≥ 0. Scratch-free: the planes
/// are copied into `scratch`, which is reused across calls to avoid allocation.
pub fn solve_with(target: Vector, half_spaces: &[HalfSpace], radius: f64, scratch: &mut Scratch) -> Solution {
    scratch.planes.clear();
    let mut constant_violation: f64 = 0.0;
    for h in half_spaces {
        match unit(h) {
            Some(plane) => scratch.planes.push(plane),
            None => constant_violation = constant_violation.max(-h.offset),
        }
    }
    let mut point = Vector::zeros();
    let failed = program3(&scratch.planes, radius, target, false, &mut point);
    let mut feasible = constant_violation <= SLACK;
    if failed < scratch.planes.len() {
        feasible = false;
        program4(&scratch.planes, failed, radius, &mut point, &mut scratch.projected);
    }
    let max_violation =
        scratch.planes.iter().map(|p| p.violation(&point)).fold(constant_violation, f64::max).max(0.0);
    Solution { point, feasible, max_violation }
}

/// [`solve_with`] with a fresh scratch (allocates).
pub fn solve(target: Vector, half_spaces: &[HalfSpace], radius: f64) -> Solution {
    solve_with(target, half_spaces, radius, &mut Scratch::default())
}

/// Reusable buffers of [`solve_with`].
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    planes: Vec<Plane>,
    projected: Vec<Plane>,
}

/// The optimum on the line `point + t·dir` (‖dir‖ = 1) lying on plane `on`, subject to
/// planes `0..on` and the ball. `direction`: maximise `targetᵀ a` instead of the distance.
#[allow(clippy::too_many_arguments)] // the line, the problem and the mode, as in RVO2-3D
fn program1(
    planes: &[Plane],
    on: usize,
    line_point: Vector,
    dir: Vector,
    radius: f64,
    target: Vector,
    direction: bool,
    result: &mut Vector,
) -> bool {
    let along = line_point.dot(&dir);
    let disc = along * along + radius * radius - line_point.norm_squared();
    if disc < 0.0 {
        return false; // the line misses the ball
    }
    let root = disc.sqrt();
    let (mut lo, mut hi) = (-along - root, -along + root);
    for plane in &planes[..on] {
        // n·(p + t d) ≤ b  ⇔  t (n·d) ≤ b − n·p
        let num = plane.b - plane.n.dot(&line_point);
        let den = plane.n.dot(&dir);
        if den * den <= PARALLEL {
            if num < -SLACK {
                return false; // the line lies outside this plane
            }
            continue;
        }
        let t = num / den;
        if den > 0.0 {
            hi = hi.min(t);
        } else {
            lo = lo.max(t);
        }
        if lo > hi + SLACK {
            return false;
        }
    }
    if lo > hi {
        let mid = 0.5 * (lo + hi);
        (lo, hi) = (mid, mid);
    }
    let t = if direction {
        if target.dot(&dir) > 0.0 {
            hi
        } else {
            lo
        }
    } else {
        dir.dot(&(target - line_point)).clamp(lo, hi)
    };
    *result = line_point + dir * t;
    true
}

/// The optimum on plane `on` (its boundary), subject to planes `0..on` and the ball.
fn program2(
    planes: &[Plane],
    on: usize,
    radius: f64,
    target: Vector,
    direction: bool,
    result: &mut Vector,
) -> bool {
    let plane = planes[on];
    if plane.b * plane.b > radius * radius {
        // The plane misses the ball. Callers only come here when the current point,
        // inside the ball, violates the plane: then the half-space excludes the ball.
        return false;
    }
    let disc_radius_sq = radius * radius - plane.b * plane.b;
    let centre = plane.n * plane.b;
    if direction {
        let along = target - plane.n * plane.n.dot(&target);
        let len_sq = along.norm_squared();
        *result = if len_sq <= PARALLEL { centre } else { centre + along * (disc_radius_sq / len_sq).sqrt() };
    } else {
        let projected = target - plane.n * plane.violation(&target);
        if projected.norm_squared() > radius * radius {
            let offset = projected - centre;
            let len_sq = offset.norm_squared();
            *result =
                if len_sq <= PARALLEL { centre } else { centre + offset * (disc_radius_sq / len_sq).sqrt() };
        } else {
            *result = projected;
        }
    }
    for i in 0..on {
        let other = planes[i];
        if other.violation(result) > SLACK {
            let cross = other.n.cross(&plane.n);
            let cross_sq = cross.norm_squared();
            if cross_sq <= PARALLEL {
                // n_i·a is constant on this plane and the point on it violates plane i.
                return false;
            }
            let dir = cross / cross_sq.sqrt();
            // A point on both planes: from the disc centre, along the in-plane
            // direction perpendicular to the line.
            let in_plane = dir.cross(&plane.n);
            let line_point = centre + in_plane * ((other.b - other.n.dot(&centre)) / in_plane.dot(&other.n));
            if !program1(planes, i, line_point, dir, radius, target, direction, result) {
                return false;
            }
        }
    }
    true
}

/// Adds the planes one by one; returns the index of the first plane that could not be
/// satisfied together with the earlier ones (`planes.len()` when all could).
/// `direction`: maximise `targetᵀ a` over the ball (target of unit length) instead.
fn program3(planes: &[Plane], radius: f64, target: Vector, direction: bool, result: &mut Vector) -> usize {
    *result = if direction {
        target * radius
    } else if target.norm_squared() > radius * radius {
        target * (radius / target.norm())
    } else {
        target
    };
    for i in 0..planes.len() {
        if planes[i].violation(result) > SLACK {
            let previous = *result;
            if !program2(planes, i, radius, target, direction, result) {
                *result = previous;
                return i;
            }
        }
    }
    planes.len()
}

/// Least maximal violation from plane `begin` on (the earlier ones being satisfiable):
/// for each plane violated more than the current worst, the point is moved as far as
/// possible against its normal while no earlier plane becomes more violated than it
/// (the bisector planes).
fn program4(planes: &[Plane], begin: usize, radius: f64, result: &mut Vector, projected: &mut Vec<Plane>) {
    let mut worst = 0.0;
    for i in begin..planes.len() {
        let pi = planes[i];
        if pi.violation(result) <= worst + SLACK {
            continue;
        }
        projected.clear();
        for pj in &planes[..i] {
            // Violation of j ≤ violation of i:  (n_j − n_i)·a ≤ b_j − b_i.
            let normal = pj.n - pi.n;
            let len = normal.norm();
            if len * len <= PARALLEL {
                continue; // same normal: the two violations differ by a constant
            }
            projected.push(Plane { n: normal / len, b: (pj.b - pi.b) / len });
        }
        let previous = *result;
        if program3(projected, radius, -pi.n, true, result) < projected.len() {
            *result = previous; // only by rounding
        }
        worst = pi.violation(result);
    }
}
