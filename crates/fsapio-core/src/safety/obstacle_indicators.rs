//! The two obstacle indicator columns that follow the eight drone–drone ones
//! (docs/method.md §3), from the clearances of [`crate::world::obstacles`].
//!
//! With `ĉ = max(clearance, MIN_DISTANCE)` (a drone inside an obstacle floors to 0.1 m),
//! R the perception radius, τ, k_r and d0 from [`IndicatorParams`]:
//!
//! | name | formula | unit |
//! |------|---------|------|
//! | `obstacle_potential_energy` | `Σ_{clearance ≤ R} (max(0, 1/ĉ − 1/R))^τ` | m^−τ |
//! | `obstacle_repulsive_force` | `|Σ_{clearance < d0} k_r (1/ĉ − 1/d0)(1/ĉ²) outward|` | k_r·m⁻³ |
//!
//! They mirror `potential_energy` and `repulsive_force` of [`crate::safety::indicators`] with
//! the clearance in place of the drone–drone distance, and are 0 with no obstacle near.

use crate::math::{Vector, MIN_DISTANCE};
use crate::parallel::Parallelism;
use crate::safety::indicators::IndicatorParams;
use crate::world::obstacles::ObstacleField;
use rayon::prelude::*;

/// The obstacle indicator names, in column order after [`crate::safety::indicators::INDICATOR_NAMES`].
pub const OBSTACLE_INDICATOR_NAMES: [&str; 2] = ["obstacle_potential_energy", "obstacle_repulsive_force"];

/// The two obstacle indicator columns ([`OBSTACLE_INDICATOR_NAMES`], formulas in the
/// module docs) for every drone. Inputs are assumed validated: finite positions (m)
/// and `params.validate()`. Serial or parallel by [`Parallelism::of_swarm`], with
/// identical results.
pub fn obstacle_indicators(
    positions: &[Vector],
    field: &ObstacleField,
    params: &IndicatorParams,
) -> (Vec<f64>, Vec<f64>) {
    let mut rows = Vec::new();
    let par = Parallelism::of_swarm(positions.len());
    par.map_collect(positions.par_iter(), |p| obstacle_row(p, field, params), &mut rows);
    rows.into_iter().unzip()
}

/// (obstacle_potential_energy, obstacle_repulsive_force) of one drone at `p`.
/// The two obstacle indicator values of one position (see [`obstacle_indicators`]).
pub fn obstacle_row(p: &Vector, field: &ObstacleField, params: &IndicatorParams) -> (f64, f64) {
    let inverse_radius = 1.0 / params.perception_radius;
    let inverse_d0 = 1.0 / params.d0;
    let mut potential_energy = 0.0;
    let mut repulsion = Vector::zeros();
    field.for_each_within(p, params.perception_radius.max(params.d0), |_, proximity| {
        let inverse = 1.0 / proximity.clearance.max(MIN_DISTANCE);
        if proximity.clearance <= params.perception_radius {
            potential_energy += (inverse - inverse_radius).max(0.0).powf(params.tau);
        }
        if proximity.clearance < params.d0 {
            repulsion += proximity.outward * (params.k_r * (inverse - inverse_d0) * inverse * inverse);
        }
    });
    (potential_energy, repulsion.norm())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::obstacles::Obstacle;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn the_columns_of_a_large_forest_equal_the_rows_drone_by_drone() {
        // 10 000 cylinders over 10 km × 10 km, 3 000 drones: the parallel columns (a
        // local query per drone) must equal each drone's row computed on its own.
        let mut rng = ChaCha8Rng::seed_from_u64(14);
        let forest = (0..10_000)
            .map(|_| {
                let (x, y) = (rng.random_range(-5000.0..5000.0), rng.random_range(-5000.0..5000.0));
                Obstacle::cylinder(x, y, rng.random_range(0.5..10.0), rng.random_range(1.0..100.0)).unwrap()
            })
            .collect();
        let field = ObstacleField::new(forest);
        let positions: Vec<Vector> = (0..3000)
            .map(|_| {
                let (x, y) = (rng.random_range(-5000.0..5000.0), rng.random_range(-5000.0..5000.0));
                Vector::new(x, y, rng.random_range(0.0..120.0))
            })
            .collect();
        let params = IndicatorParams::default();
        let (energy, force) = obstacle_indicators(&positions, &field, &params);
        assert!(energy.iter().filter(|&&e| e > 0.0).count() > 100);
        for (i, p) in positions.iter().enumerate() {
            assert_eq!((energy[i], force[i]), obstacle_row(p, &field, &params));
        }
    }

    #[test]
    fn obstacle_indicators_by_hand() {
        let field = ObstacleField::new(vec![
            Obstacle::cylinder(0.0, 0.0, 10.0, 100.0).unwrap(),
            Obstacle::cylinder(60.0, 0.0, 10.0, 100.0).unwrap(),
        ]);
        let params = IndicatorParams::default(); // R = 300, τ = 2, k_r = 15, d0 = 200
        let positions = [
            Vector::new(30.0, 0.0, 50.0),   // 20 m from both, pushed both ways: no net force
            Vector::new(-20.0, 0.0, 50.0),  // 10 m and 70 m, both pushing −x
            Vector::new(5.0, 0.0, 50.0),    // inside the first (exit +x), 45 m from the second (−x)
            Vector::new(1000.0, 0.0, 50.0), // out of reach
            Vector::new(-20.0, 0.0, 250.0), // above, beyond both top rims
        ];
        let (energy, force) = obstacle_indicators(&positions, &field, &params);
        let e = |c: f64| (1.0 / c.max(MIN_DISTANCE) - 1.0 / 300.0).powi(2);
        let f = |c: f64| 15.0 * (1.0 / c.max(MIN_DISTANCE) - 1.0 / 200.0) / c.max(MIN_DISTANCE).powi(2);
        // Drone 4: the nearest rim points are (−10, 0, 100) and (50, 0, 100).
        let rim = |dx: f64| Vector::new(-dx, 0.0, 150.0);
        let rim_force = |dx: f64| rim(dx).normalize() * f(rim(dx).norm());
        let expected_energy = [
            2.0 * e(20.0),
            e(10.0) + e(70.0),
            e(-5.0) + e(45.0),
            0.0,
            e(rim(10.0).norm()) + e(rim(70.0).norm()),
        ];
        let expected_force =
            [0.0, f(10.0) + f(70.0), f(-5.0) - f(45.0), 0.0, (rim_force(10.0) + rim_force(70.0)).norm()];
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.max(1e-3);
        for i in 0..positions.len() {
            assert!(close(energy[i], expected_energy[i]) && close(force[i], expected_force[i]), "drone {i}");
        }
        let (none_e, none_f) = obstacle_indicators(&positions, &ObstacleField::default(), &params);
        assert!(none_e.iter().chain(&none_f).all(|&x| x == 0.0));
    }
}
