//! The closest-approach columns (docs/method.md §1 "Closest approach"), selected by
//! `safety.columns` ([`ColumnSet`]): how close drone i will come, at constant
//! velocities over the next T = `safety.approach_horizon` seconds, to another drone and
//! to an obstacle. With `d̂ = max(d, MIN_DISTANCE)` and R the perception radius:
//!
//! | name | formula | unit |
//! |------|---------|------|
//! | `closest_approach` | `ln(R / d̂)`, `d = min(R, min_{j∈N_i} min_{t∈[0,T]} ‖Δp + Δv t‖)` | – |
//! | `obstacle_closest_approach` | `ln(R / ĉ)`, `c = min(R, min_{k=0..K} clearance(p_i + v_i k T/K))` | – |
//!
//! with `Δp = p_j − p_i`, `Δv = v_j − v_i` (the minimum over t is exact: `t* =
//! clamp(−Δp·Δv/‖Δv‖², 0, T)`) and K = [`CLEARANCE_INTERVALS`] (the clearance to the
//! nearest obstacle sampled every T/K along the straight path). A drone with no
//! neighbour (no obstacle within R along its path) scores 0; a larger value means more
//! danger, as for every indicator. Why: the label the zones must flag is a conflict
//! within T_c = 3 s (docs/method.md §2a), and the paper's columns describe the present
//! state only — a pair 40 m apart closing at 20 m/s and a pair 40 m apart flying in
//! parallel look alike in them. The logarithm makes the column's scale that of
//! distance ratios, the same at 5 m as at 50 m, so a frame fitted on one geometry
//! keeps its meaning on another (docs/zones.md measures the choice).

use crate::math::{Vector, MIN_DISTANCE};
use crate::world::obstacles::ObstacleField;

/// The closest-approach column names, in column order after the obstacle columns (the
/// second one only when the world has obstacles).
pub const CLOSEST_APPROACH_NAMES: [&str; 2] = ["closest_approach", "obstacle_closest_approach"];

/// K: the obstacle clearance is sampled at K + 1 points of the path, every T/K.
pub const CLEARANCE_INTERVALS: usize = 12;

/// Which columns an indicator row holds (`safety.columns`): the paper's eight (and the
/// two obstacle columns with obstacles), or those followed by the closest-approach
/// columns of this module.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColumnSet {
    /// The eight indicators of the paper, plus the two obstacle columns with obstacles.
    Paper,
    /// [`ColumnSet::Paper`]'s columns, then `closest_approach` and, with obstacles,
    /// `obstacle_closest_approach`.
    #[default]
    ClosestApproach,
}

crate::error::named_choice!(ColumnSet, "safety.columns", {
    Paper => "paper",
    ClosestApproach => "closest-approach",
});

/// `ln(R / max(d, 0.1 m))` for a distance `d` already clipped at R, at least 0.
fn column_value(d: f64, radius: f64) -> f64 {
    (radius / d.max(MIN_DISTANCE)).ln().max(0.0)
}

/// The least distance, m, between a drone at `p` with velocity `v` and one at `q` with
/// velocity `w` over `[0, horizon]` at constant velocities.
pub fn pair_closest_approach(p: &Vector, v: &Vector, q: &Vector, w: &Vector, horizon: f64) -> f64 {
    pair_closest_approach_squared(p, v, q, w, horizon).sqrt()
}

/// The square of [`pair_closest_approach`], m² (its root is that distance, to the bit).
#[inline]
pub(crate) fn pair_closest_approach_squared(
    p: &Vector,
    v: &Vector,
    q: &Vector,
    w: &Vector,
    horizon: f64,
) -> f64 {
    let dp = q - p;
    let dv = w - v;
    let speed2 = dv.norm_squared();
    let t = if speed2 > 0.0 { (-dp.dot(&dv) / speed2).clamp(0.0, horizon) } else { 0.0 };
    (dp + dv * t).norm_squared()
}

/// `closest_approach` of a drone at `p` with velocity `v` (module docs), its neighbours'
/// positions and velocities given by `neighbours`.
pub fn closest_approach(
    p: &Vector,
    v: &Vector,
    neighbours: impl IntoIterator<Item = (Vector, Vector)>,
    horizon: f64,
    radius: f64,
) -> f64 {
    // The least root is the root of the least square (the correctly rounded root is
    // monotone): one root per drone instead of one per neighbour, the same bits.
    let least = neighbours
        .into_iter()
        .map(|(q, w)| pair_closest_approach_squared(p, v, &q, &w, horizon))
        .fold(f64::INFINITY, f64::min);
    closest_approach_of_least(least, radius)
}

/// `closest_approach` from the least [`pair_closest_approach`] squared over the
/// neighbours (m², +∞ without any): what [`closest_approach`] returns, to the bit.
pub(crate) fn closest_approach_of_least(least_squared: f64, radius: f64) -> f64 {
    column_value(radius.min(least_squared.sqrt()), radius)
}

/// `obstacle_closest_approach` of a drone at `p` with velocity `v` (module docs); 0 for
/// an empty field.
pub fn obstacle_closest_approach(
    p: &Vector,
    v: &Vector,
    field: &ObstacleField,
    horizon: f64,
    radius: f64,
) -> f64 {
    if field.is_empty() {
        return 0.0;
    }
    let step = horizon / CLEARANCE_INTERVALS as f64;
    let c = (0..=CLEARANCE_INTERVALS)
        .filter_map(|k| field.nearest_clearance(&(p + v * (step * k as f64))))
        .map(|(_, proximity)| proximity.clearance)
        .fold(radius, f64::min);
    column_value(c, radius)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::obstacles::Obstacle;

    #[test]
    fn pair_closest_approach_by_hand() {
        let z = Vector::zeros();
        // head-on at 20 m/s closing, 100 m apart with a 10 m lateral offset: they pass at
        // 10 m after 5 s, beyond a 3 s horizon (at t = 3 s: 40 m ahead, 10 m aside)
        let (p, v) = (Vector::new(0.0, 0.0, 0.0), Vector::new(10.0, 0.0, 0.0));
        let (q, w) = (Vector::new(100.0, 10.0, 0.0), Vector::new(-10.0, 0.0, 0.0));
        assert!((pair_closest_approach(&p, &v, &q, &w, 10.0) - 10.0).abs() < 1e-12);
        let at_3 = (40.0f64 * 40.0 + 100.0).sqrt();
        assert!((pair_closest_approach(&p, &v, &q, &w, 3.0) - at_3).abs() < 1e-12);
        // receding: the closest approach is now
        assert!(
            (pair_closest_approach(&p, &(-v), &q, &w, 3.0) - (100.0f64 * 100.0 + 100.0).sqrt()).abs() < 1e-9
        );
        // parallel at the same velocity: the current distance
        assert_eq!(pair_closest_approach(&z, &v, &Vector::new(3.0, 4.0, 0.0), &v, 3.0), 5.0);
    }

    #[test]
    fn closest_approach_takes_the_least_and_clips_at_r() {
        let (p, v) = (Vector::zeros(), Vector::new(10.0, 0.0, 0.0));
        let far = (Vector::new(0.0, 250.0, 0.0), Vector::zeros());
        let near = (Vector::new(30.0, 5.0, 0.0), Vector::zeros()); // passes at 5 m after 3 s
        let value = closest_approach(&p, &v, [far, near], 3.0, 300.0);
        assert!((value - (300.0f64 / 5.0).ln()).abs() < 1e-12);
        assert_eq!(closest_approach(&p, &v, [], 3.0, 300.0), 0.0);
        // coincident drones sit at the floor
        let value = closest_approach(&p, &v, [(p, v)], 3.0, 300.0);
        assert!((value - (300.0f64 / MIN_DISTANCE).ln()).abs() < 1e-12);
    }

    #[test]
    fn obstacle_closest_approach_samples_the_path() {
        let field = ObstacleField::new(vec![Obstacle::cylinder(50.0, 20.0, 10.0, 100.0).unwrap()]);
        let (p, v) = (Vector::new(0.0, 0.0, 50.0), Vector::new(10.0, 0.0, 0.0));
        // over 3 s the path ends at x = 30: nearest point (30, 0), 20√2 − 10 m from the axis
        let expected = (20.0f64 * 2f64.sqrt() - 10.0).min(300.0);
        let value = obstacle_closest_approach(&p, &v, &field, 3.0, 300.0);
        assert!((value - (300.0 / expected).ln()).abs() < 1e-9, "{value}");
        // over 6 s it passes (50, 0) at t = 5 s, a sample: clearance 10 m
        let value = obstacle_closest_approach(&p, &v, &field, 6.0, 300.0);
        assert!((value - 30f64.ln()).abs() < 1e-9, "{value}");
        assert_eq!(obstacle_closest_approach(&p, &v, &ObstacleField::default(), 3.0, 300.0), 0.0);
        // nothing within R along the path
        let far = Vector::new(0.0, 5000.0, 50.0);
        assert_eq!(obstacle_closest_approach(&far, &v, &field, 3.0, 300.0), 0.0);
    }

    #[test]
    fn names_round_trip() {
        for name in ColumnSet::NAMES {
            assert_eq!(name.parse::<ColumnSet>().unwrap().as_str(), name);
        }
        assert!("closest".parse::<ColumnSet>().unwrap_err().to_string().contains("safety.columns"));
    }
}
