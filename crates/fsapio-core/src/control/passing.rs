//! The default potential field, `apf.field = "passing"`: the paper's terms with
//! ranges that follow from speed and braking distance instead of the fixed d0, so that
//! gaps, forests and goals close together stay passable (docs/method.md §3 "Liveness").
//!
//! The paper's literal field ([`crate::control::apf`], `"paper"`) repels everything within a
//! fixed d0 = 200 m (obstacles) and 40 m (drones), whatever the drone does: a gap
//! narrower than ≈ 2·d0 is a wall, and drones whose goals lie closer than 40 m park
//! short of them. This field keeps the attraction, damping, swirl and the repulsion's
//! shape `k_r (1/ρ − 1)/ρ²` (ρ = d/D) and changes only the range D, per pair and step:
//!
//! * **hold ratio** — the repulsion reaches three times the acceleration authority
//!   where `k_r (1/ρ − 1)/ρ² = 3 a_max`, i.e. at ρ_h, the real root of
//!   `(3 a_max/k_r) ρ³ + ρ − 1 = 0` (0.59 for a_max = 10 m/s², k_r = 15). A range
//!   `D = (m + braking distance)/ρ_h` makes the repulsion at the distance m it is
//!   asked to keep, plus its braking distance, outweigh after the a_max clip the other
//!   terms (attraction plus damping toward a target that may lie inside an obstacle,
//!   the swirl, neighbours pushing from the other side in a crowd); at smaller
//!   multiples of a_max drones grazed the conflict distances (measured:
//!   `benchmarks/DESIGN_CHOICES.md`);
//! * **obstacles** — with c = max(0, −v·n̂) the speed toward the surface (n̂ the
//!   outward normal) and a_b = a_max/2 the braking deceleration (half the authority,
//!   the other half left for steering and attraction):
//!   `D = (m_o + c²/(2 a_b))/ρ_h`, m_o = `metrics.obstacle_conflict_distance`, the
//!   clearance the scenario asks for. A drone flying past or away from a cylinder
//!   (c = 0) feels it only near m_o; one flying at it starts braking where its
//!   braking distance, plus that margin, reaches the surface;
//! * **drones** — with c = max(0, −(v_i − v_j)·n̂_ij) the closing speed of the pair
//!   (both brake, so the relative deceleration is 2 a_b):
//!   `D = (m_ij + c²/(4 a_b))/ρ_h`, where m_ij = s = `metrics.conflict_distance`, the
//!   separation the scenario asks for — except for a pair whose targets have both
//!   stopped (goals reached by their carrots or leaders), which is held no further
//!   apart than half the distance between those targets:
//!   `m_ij = clamp(½ |x_g,i − x_g,j|, 4 r_body, s)`. Two drones whose goals are 10 m
//!   apart are not held 15 m apart, so neither parks short of its goal; drones that
//!   close on each other are still repelled from their braking distance.
//!
//! **Body sizes** (`Scenario(radii=)`, `metrics.body_radius` r_body for drones without
//! their own). Every rule above is stated for two drones of the default size, whose
//! bodies touch at 2 r_body. A pair of radii rᵢ, rⱼ is measured in *gap coordinates*:
//! every centre distance (the pair's, its targets') less `shift = rᵢ + rⱼ − 2 r_body`,
//! and the asked separation s becomes `s' = max(s − shift, min(s, 4 r_body))`, so that
//! the margins hold between the surfaces as they do for default bodies: the parked
//! floor 4 r_body is contact plus one default diameter, s' keeps the centres s apart
//! unless the bodies need more. A drone's clearance to a cylinder is likewise less
//! `rᵢ − r_body`. For a parked pair the static part of the range is capped at the
//! targets' gap (not below m, [`parked_range`]): the field vanishes where both drones
//! sit on their targets, and still holds at contact. Two drones of the default size
//! have a shift of exactly 0, so their field is unchanged to the bit except for that
//! cap, which binds for them only when both are parked on targets closer than
//! 4 r_body/ρ_h (6.8 m at the defaults).
//!
//! Why: with one r_body for every drone, two drones of radii 2–8 m whose goals lie
//! r_i + r_j + 1 m apart were held no further apart than ½ |x_g,i − x_g,j|, less than
//! r_i + r_j, and collided near their goals: most collisions of the dense cases of
//! `benchmarks/FSA_VALUE.md` (finding F1) were of that kind.
//!
//! `apf.d0` and `apf.d0_drone` (the paper field's fixed ranges) are not used. With
//! the defaults (a_max = 10 m/s², s = 15 m, m_o = 10 m, ρ_h = 0.59): a drone flying at
//! a cylinder at 10 m/s is repelled from 34 m, at 15 m/s from 55 m, one flying past it
//! from 17 m; two drones closing head-on at 20 m/s from 59 m, side by side from 25 m
//! (the paper field: 40 m whatever they do); a formation spaced 30 m apart feels no repulsion between its
//! members.
//!
//! The deadlock breaking is the paper field's deterministic swirl (tangential
//! `swirl × |F_rep|`; obstacles: toward the target's side; pairs: fixed handedness).
//! The potential of this field depends on the velocities, so it is not the gradient of
//! a position potential: [`crate::control::apf::apf_potential`] describes the paper field only.

use crate::control::apf::{add_obstacle_push, attraction, repulsion_magnitude, ApfParams, DroneState, Gains};
use crate::math::Vector;
use crate::world::neighbors::Neighbor;
use crate::world::obstacles::ObstacleField;

/// The repulsion at the asked distance, in units of a_max (see the module docs).
pub const HOLD_AUTHORITY: f64 = 3.0;

/// Below this force/k_r the hold ratio is found by Newton's method instead of Cardano's
/// formula (far below any real drone: a_max = 10 m/s², k_r = 15 give 2).
pub const SMALL_HOLD_FORCE: f64 = 1e-4;

/// The hold ratio ρ_h: the real root of `q ρ³ + ρ − 1 = 0`, q = force/k_r, where the
/// repulsion `k_r (1/ρ − 1)/ρ²` equals `force` (Cardano; 1 without repulsion or force).
pub fn hold_ratio(force: f64, k_r: f64) -> f64 {
    if !(force > 0.0 && k_r > 0.0) {
        return 1.0;
    }
    let q = force / k_r;
    if q < SMALL_HOLD_FORCE {
        // Cardano's two cube roots grow like q^(-1/2) and cancel: for q → 0 the sum
        // loses every digit (at q = 7e-100 it is exactly 0, and p³ overflows below
        // ~1e-103). f(ρ) = qρ³ + ρ − 1 is increasing and convex on [0, 1] with f(1) = q > 0,
        // so Newton from ρ = 1 decreases monotonically to the root (error ~q² after one step).
        let mut rho = 1.0;
        for _ in 0..4 {
            rho -= (q * rho * rho * rho + rho - 1.0) / (3.0 * q * rho * rho + 1.0);
        }
        return rho;
    }
    // ρ³ + pρ + r = 0 with p = 1/q, r = −1/q: one real root (the discriminant is > 0).
    let p = k_r / force;
    let r = -p;
    let root = (r * r / 4.0 + p * p * p / 27.0).sqrt();
    (-r / 2.0 + root).cbrt() + (-r / 2.0 - root).cbrt()
}

/// The range of an obstacle's repulsion, m: `(margin + c²/(2 a_b))/ρ_h` for closing
/// speed `closing` (m/s, ≥ 0) and braking deceleration `braking` (m/s²).
pub fn obstacle_range(closing: f64, margin: f64, hold: f64, braking: f64) -> f64 {
    (margin + closing * closing / (2.0 * braking)) / hold
}

/// The range of a neighbour's repulsion, m: `(margin + c²/(4 a_b))/ρ_h` (both drones brake).
pub fn drone_range(closing: f64, margin: f64, hold: f64, braking: f64) -> f64 {
    (margin + closing * closing / (4.0 * braking)) / hold
}

/// The static margin of a pair, m: s, or `clamp(½ |x_g,i − x_g,j|, 4 r_body, s)` when
/// both targets have stopped (in gap coordinates, module docs: the targets' gap and s'
/// for |x_g,i − x_g,j| and s).
pub fn pair_margin(target_distance: f64, both_stopped: bool, separation: f64, body_radius: f64) -> f64 {
    if both_stopped {
        (0.5 * target_distance).min(separation).max(4.0 * body_radius)
    } else {
        separation
    }
}

/// The shift of a pair's gap coordinates, m: `rᵢ + rⱼ − 2 r_body` (module docs, "Body
/// sizes"); exactly 0 for two drones of the default size.
pub fn pair_shift(r_i: f64, r_j: f64, body_radius: f64) -> f64 {
    r_i + r_j - 2.0 * body_radius
}

/// s' of a pair shifted by `shift`, m: `max(s − shift, min(s, 4 r_body))`, the asked
/// centre separation s less the extra body size, but never below the closest hold of
/// the parked rule (4 r_body: contact plus a default body's diameter); exactly s for a
/// shift of 0.
pub fn shifted_separation(separation: f64, shift: f64, body_radius: f64) -> f64 {
    (separation - shift).max(separation.min(4.0 * body_radius))
}

/// The range of a pair whose targets have both stopped, m, in gap coordinates: the range
/// of [`drone_range`] with its static part `m/ρ_h` capped at the targets' gap (but not
/// below m), `min(m/ρ_h, max(g', m)) + c²/(4 a_b ρ_h)`: the field vanishes where both
/// drones sit on their targets, so neither is pushed off, and still holds at contact
/// (there d'/range ≤ 2 r_body/m ≤ ½, a repulsion ≥ 4 k_r). Equal to [`drone_range`], to
/// the bit, whenever the cap does not bind.
pub fn parked_range(closing: f64, margin: f64, target_gap: f64, hold: f64, braking: f64) -> f64 {
    let cap = target_gap.max(margin);
    if margin / hold <= cap {
        drone_range(closing, margin, hold, braking)
    } else {
        cap + closing * closing / (4.0 * braking) / hold
    }
}

/// The passing field's acceleration of one drone (before the a_max clip), m/s².
pub fn passing_acceleration(
    state: &DroneState<'_>,
    neighbours: &[Neighbor],
    obstacles: &ObstacleField,
    params: &ApfParams,
    gains: Gains,
) -> Vector {
    let pairs = neighbours.iter().map(|nb| (nb.index, nb.distance_squared.sqrt()));
    passing_acceleration_at(state, pairs, obstacles, params, gains)
}

/// [`passing_acceleration`] over `(j, d_ij)` pairs, the neighbours' indices and
/// distances (m, `√d²`: what the neighbour lists carry,
/// [`crate::world::neighbors::NeighborLists::distances_of`]). The same bits.
///
/// A neighbour is skipped before its direction is computed when it lies beyond every
/// range its pair can have: `d − shift ≥ (max(s', 4 r_body) + |v_i − v_j|²/(4 a_b))/ρ_h`
/// bounds the range from above (the margin is at most s' or 4 r_body, the closing speed
/// at most the relative speed, a parked pair's range at most the unparked one), with a
/// relative margin of 10⁻⁹ for the rounding of the computed range; there the repulsion
/// is exactly 0 and adds nothing. In a formation most neighbours within R are there.
pub fn passing_acceleration_at(
    state: &DroneState<'_>,
    neighbours: impl IntoIterator<Item = (usize, f64)>,
    obstacles: &ObstacleField,
    params: &ApfParams,
    gains: Gains,
) -> Vector {
    let i = state.index;
    let p = state.positions[i];
    let v = state.velocity;
    let limits = &state.limits;
    let braking = 0.5 * limits.a_max;
    let hold = hold_ratio(HOLD_AUTHORITY * limits.a_max, gains.k_r);
    let mut a = attraction(&(p - state.target), gains.k_a, params.attraction_length);
    a -= (v - state.target_velocity) * gains.k_v;
    let to_target = state.target - p;
    // Gap coordinates (module docs, "Body sizes"): 0 for a drone of the default size.
    let own_shift = state.radius(i) - limits.body_radius;
    let reach = obstacle_range(v.norm(), limits.clearance, hold, braking) + own_shift.max(0.0);
    obstacles.for_each_within(&p, reach, |_, proximity| {
        let closing = (-v.dot(&proximity.outward)).max(0.0);
        let range = obstacle_range(closing, limits.clearance, hold, braking);
        let magnitude = repulsion_magnitude(proximity.clearance - own_shift, range, gains.k_r);
        if magnitude > 0.0 {
            add_obstacle_push(&mut a, proximity.outward, magnitude, &to_target, params.swirl);
        }
    });
    let stopped = state.target_velocity == Vector::zeros();
    let floor = 4.0 * limits.body_radius;
    for (j, d) in neighbours {
        if d <= 0.0 {
            continue;
        }
        let shift = pair_shift(state.radius(i), state.radius(j), limits.body_radius);
        let separation = shifted_separation(limits.separation, shift, limits.body_radius);
        let relative = v - state.velocities[j];
        let reach = drone_range(0.0, separation.max(floor), hold, braking)
            + relative.norm_squared() / (4.0 * braking) / hold;
        if d - shift >= reach * (1.0 + 1e-9) {
            continue;
        }
        let away = (p - state.positions[j]) / d;
        let closing = (-relative.dot(&away)).max(0.0);
        let parked = stopped && state.target_velocities[j] == Vector::zeros();
        // The targets' gap matters only to a parked pair.
        let target_gap = if parked { (state.target - state.targets[j]).norm() - shift } else { 0.0 };
        let margin = pair_margin(target_gap, parked, separation, limits.body_radius);
        let range = if parked {
            parked_range(closing, margin, target_gap, hold, braking)
        } else {
            drone_range(closing, margin, hold, braking)
        };
        let magnitude = repulsion_magnitude(d - shift, range, gains.k_r);
        if magnitude > 0.0 {
            a += away * magnitude;
            if params.swirl > 0.0 {
                // The paper field's fixed handedness: both turn the same way around
                // each other, which breaks the symmetric head-on deadlock.
                a += Vector::z().cross(&away) * (params.swirl * magnitude);
            }
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hold_ratio_is_where_the_repulsion_reaches_the_force() {
        for (force, k_r) in [(10.0, 15.0), (10.0, 26.25), (5.0, 1.0), (0.1, 100.0)] {
            let rho = hold_ratio(force, k_r);
            assert!(rho > 0.0 && rho < 1.0, "{rho}");
            let d0 = 20.0;
            let got = repulsion_magnitude(rho * d0, d0, k_r);
            assert!((got - force).abs() < 1e-9 * force.max(1.0), "{force} {k_r}: {got}");
        }
        assert_eq!(hold_ratio(0.0, 15.0), 1.0);
    }

    /// A force many orders below k_r (a tiny `sim.a_max`): Cardano cancels to 0 there
    /// (a field of infinite range and NaN commands); the root still solves qρ³ + ρ = 1
    /// in (0, 1], on both sides of the switch to Newton.
    #[test]
    fn the_hold_ratio_of_a_tiny_force_is_the_root() {
        for force in [3.2e-98, 1e-300, 1e-12, 1.4e-3, 1.6e-3, 1e-2] {
            let k_r = 15.0;
            let rho = hold_ratio(force, k_r);
            let q = force / k_r;
            assert!(rho > 0.0 && rho <= 1.0, "{force}: {rho}");
            assert!((q * rho * rho * rho + rho - 1.0).abs() < 1e-14, "{force}: {rho}");
        }
    }

    /// `a` plus neighbour j's push as the field adds it without the skip of
    /// [`passing_acceleration_at`] (the terms of its loop, in order), and whether it
    /// pushed.
    fn unskipped(
        state: &DroneState<'_>,
        j: usize,
        d: f64,
        params: &ApfParams,
        gains: Gains,
        mut a: Vector,
    ) -> (Vector, bool) {
        let (i, limits) = (state.index, &state.limits);
        let (p, v) = (state.positions[i], state.velocity);
        let braking = 0.5 * limits.a_max;
        let hold = hold_ratio(HOLD_AUTHORITY * limits.a_max, gains.k_r);
        let away = (p - state.positions[j]) / d;
        let closing = (-(v - state.velocities[j]).dot(&away)).max(0.0);
        let shift = pair_shift(state.radius(i), state.radius(j), limits.body_radius);
        let parked =
            state.target_velocity == Vector::zeros() && state.target_velocities[j] == Vector::zeros();
        let target_gap = (state.target - state.targets[j]).norm() - shift;
        let separation = shifted_separation(limits.separation, shift, limits.body_radius);
        let margin = pair_margin(target_gap, parked, separation, limits.body_radius);
        let range = if parked {
            parked_range(closing, margin, target_gap, hold, braking)
        } else {
            drone_range(closing, margin, hold, braking)
        };
        let magnitude = repulsion_magnitude(d - shift, range, gains.k_r);
        if magnitude > 0.0 {
            a += away * magnitude;
            a += Vector::z().cross(&away) * (params.swirl * magnitude);
        }
        (a, magnitude > 0.0)
    }

    /// Pairs around every range (closing, opening, parked, of other sizes): a skipped
    /// neighbour is one whose push is exactly zero, so the field is the unskipped one.
    #[test]
    fn the_skip_drops_only_neighbours_that_push_nothing() {
        use crate::control::apf::FieldLimits;
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let params = ApfParams::default();
        let (mut pushed, mut silent) = (0, 0);
        for case in 0..4000 {
            let gains = params.adaptive_gains(rng.random_range(0.0..1.0));
            let d = rng.random_range(0.5..80.0);
            let direction = Vector::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 0.0);
            let q = direction.normalize() * d;
            let speed = |rng: &mut rand_chacha::ChaCha8Rng| {
                Vector::new(rng.random_range(-15.0..15.0), rng.random_range(-15.0..15.0), 0.0)
            };
            let (v, w) = (speed(&mut rng), speed(&mut rng));
            let parked = case % 3 == 0;
            let still = |x: Vector| if parked { Vector::zeros() } else { x };
            let positions = [Vector::zeros(), q];
            let velocities = [v, w];
            let targets =
                [Vector::new(5.0, 0.0, 0.0), q + Vector::new(rng.random_range(-9.0..9.0), 0.0, 0.0)];
            let target_velocities = [still(Vector::new(1.0, 0.0, 0.0)), still(Vector::new(0.0, 1.0, 0.0))];
            let radii = [rng.random_range(0.5..3.0), rng.random_range(0.5..3.0)];
            let state = DroneState {
                index: 0,
                positions: &positions,
                velocities: &velocities,
                targets: &targets,
                target_velocities: &target_velocities,
                limits: FieldLimits::default(),
                radii: &radii,
                velocity: v,
                target: targets[0],
                target_velocity: target_velocities[0],
            };
            let d = (positions[0] - q).norm();
            let field = ObstacleField::default();
            let alone = passing_acceleration_at(&state, [], &field, &params, gains);
            let with = passing_acceleration_at(&state, [(1, d)], &field, &params, gains);
            let (expected, push) = unskipped(&state, 1, d, &params, gains, alone);
            assert_eq!(with, expected, "case {case}");
            if push {
                pushed += 1;
            } else {
                silent += 1;
            }
        }
        assert!(pushed > 400 && silent > 400, "{pushed} pushed, {silent} silent");
    }

    #[test]
    fn ranges_follow_the_braking_distance() {
        // v²/(2 a_b): 10 m/s at 5 m/s² brakes in 10 m.
        assert_eq!(obstacle_range(10.0, 10.0, 1.0, 5.0), 20.0);
        assert_eq!(obstacle_range(10.0, 10.0, 0.5, 5.0), 40.0);
        // A pair closing at 20 m/s, each braking at 5 m/s²: 20 m.
        assert_eq!(drone_range(20.0, 15.0, 1.0, 5.0), 35.0);
        assert_eq!(pair_margin(10.0, true, 15.0, 1.0), 5.0);
        assert_eq!(pair_margin(10.0, false, 15.0, 1.0), 15.0);
        assert_eq!(pair_margin(100.0, true, 15.0, 1.0), 15.0);
        assert_eq!(pair_margin(0.0, true, 15.0, 1.0), 4.0);
    }
}
