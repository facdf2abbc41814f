//! The passing field takes each drone's radius (docs/method.md §3; `control/passing.rs`,
//! "Body sizes"): margins hold between the surfaces, and giving every drone the default
//! radius is the same field to the bit as giving none.

use fsapio_core::control::apf::{ApfParams, DroneState, FieldLimits};
use fsapio_core::control::field::apf_acceleration;
use fsapio_core::control::passing::{drone_range, pair_shift, parked_range, shifted_separation};
use fsapio_core::world::neighbors::NeighborLists;
use fsapio_core::world::obstacles::{Obstacle, ObstacleField};
use fsapio_core::Vector;

/// Drone 0's passing-field command, both drones parked (targets stopped) or flying.
fn field(
    positions: &[Vector],
    targets: &[Vector],
    radii: &[f64],
    velocities: &[Vector],
    obstacles: &ObstacleField,
) -> Vector {
    let params = ApfParams::default();
    let lists = NeighborLists::brute_force(positions, 300.0, None);
    let stopped = vec![Vector::zeros(); positions.len()];
    apf_acceleration(
        &DroneState {
            index: 0,
            positions,
            velocities,
            targets,
            target_velocities: &stopped,
            limits: FieldLimits::default(),
            radii,
            velocity: velocities[0],
            target: targets[0],
            target_velocity: Vector::zeros(),
        },
        lists.of(0),
        obstacles,
        &params,
        params.fixed_gains(),
    )
}

#[test]
fn drones_of_the_default_size_are_unchanged_to_the_bit() {
    assert_eq!(pair_shift(1.0, 1.0, 1.0), 0.0);
    assert_eq!(shifted_separation(15.0, 0.0, 1.0), 15.0);
    for (closing, margin, gap) in [(0.0_f64, 5.0_f64, 10.0_f64), (7.0, 4.0, 9.0), (3.0, 15.0, 40.0)] {
        let hold = 0.59;
        if margin / hold <= gap.max(margin) {
            assert_eq!(
                parked_range(closing, margin, gap, hold, 5.0),
                drone_range(closing, margin, hold, 5.0)
            );
        }
    }
    // The same field whether the radii are given (all r_body) or not.
    let field_obstacles = ObstacleField::new(vec![Obstacle::cylinder(40.0, 0.0, 5.0, 200.0).unwrap()]);
    let positions = [Vector::new(0.0, 0.0, 50.0), Vector::new(9.0, 3.0, 50.0), Vector::new(-6.0, 8.0, 50.0)];
    let targets = [Vector::new(30.0, 0.0, 50.0), Vector::new(5.0, 3.0, 50.0), Vector::new(-7.0, 2.0, 50.0)];
    let velocities = [Vector::new(3.0, 0.5, 0.0), Vector::new(-2.0, 0.0, 0.0), Vector::zeros()];
    let a = field(&positions, &targets, &[], &velocities, &field_obstacles);
    let b = field(&positions, &targets, &[1.0, 1.0, 1.0], &velocities, &field_obstacles);
    assert_eq!(a, b);
}

#[test]
fn two_large_drones_park_on_goals_one_body_gap_apart_and_are_held_off_contact() {
    // Radii 6 m, goals 15 m apart: a 3 m gap between the parked bodies.
    let (r, none) = ([6.0, 6.0], ObstacleField::new(vec![]));
    let targets = [Vector::new(0.0, 0.0, 50.0), Vector::new(15.0, 0.0, 50.0)];
    let rest = [Vector::zeros(); 2];
    // On their goals: no force at all.
    assert_eq!(field(&targets, &targets, &r, &rest, &none), Vector::zeros());
    // Half a metre from contact, at rest: held apart with more than the authority.
    let near = [Vector::new(2.5, 0.0, 50.0), Vector::new(15.0, 0.0, 50.0)];
    let push = field(&near, &targets, &r, &rest, &none);
    assert!(push.x < -30.0, "held off contact: {push:?}");
    // The radius-blind field (every drone r_body) held that pair at its default margin
    // and pushed far less there.
    let blind = field(&near, &targets, &[], &rest, &none);
    assert!(blind.x > push.x + 20.0, "{blind:?} against {push:?}");
}

#[test]
fn a_large_drone_keeps_the_obstacle_margin_from_its_surface() {
    // A cylinder of radius 5 m at the origin; drone of radius 6 m at rest, 12 m from the
    // surface, target beyond the cylinder's far side (the field pulls it in).
    let field_obstacles = ObstacleField::new(vec![Obstacle::cylinder(0.0, 0.0, 5.0, 200.0).unwrap()]);
    let p = [Vector::new(17.0, 0.0, 50.0)];
    let t = [Vector::new(-60.0, 0.0, 50.0)];
    let big = field(&p, &t, &[6.0], &[Vector::zeros()], &field_obstacles);
    let small = field(&p, &t, &[1.0], &[Vector::zeros()], &field_obstacles);
    // 12 m of clearance is 7 m in gap coordinates: inside the 10 m margin's hold.
    assert!(big.x > 0.0, "the big drone is pushed out: {big:?}");
    assert!(small.x < big.x, "the small one less: {small:?} against {big:?}");
}
