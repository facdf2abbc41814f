//! Metrics on hand-built trajectories whose answers are known.

use fsapio_core::metrics::run::{MetricsAccumulator, StepObservation};
use fsapio_core::world::separation::Separation;
use fsapio_core::{compute_indicators, IndicatorParams, NeighborLists, ObstacleField, Vector, Zone};

/// Feeds (time, positions, velocities) steps to an accumulator; targets = final positions.
fn run(
    steps: &[(f64, Vec<Vector>, Vec<Vector>)],
    obstacles: &ObstacleField,
) -> std::collections::BTreeMap<String, f64> {
    let params = IndicatorParams::default();
    let finals = steps.last().unwrap().1.clone();
    let mut acc = MetricsAccumulator::new(
        Separation::default(),
        params.perception_radius,
        finals.clone(),
        vec![Separation::default().body_radius; finals.len()],
    );
    for (time, p, v) in steps {
        let lists = NeighborLists::build(p, params.perception_radius, None);
        let ind = compute_indicators(p, v, &params).unwrap();
        let scores = vec![0.5; p.len()];
        let zones = vec![Zone::Alert; p.len()];
        acc.observe(&StepObservation {
            time: *time,
            positions: p,
            velocities: v,
            targets: &finals,
            neighbors: &lists,
            obstacles,
            indicators: &ind,
            scores: &scores,
            zones: &zones,
            complete_lists: None,
        });
    }
    acc.finish()
}

#[test]
fn a_pair_that_enters_conflict_twice_counts_two_conflicts() {
    // Two drones on the x axis; separations 50, 10, 12, 40, 14, 30 m (conflict < 15 m).
    let separations = [50.0, 10.0, 12.0, 40.0, 14.0, 30.0];
    let steps: Vec<_> = separations
        .iter()
        .enumerate()
        .map(|(k, &d)| {
            (k as f64, vec![Vector::zeros(), Vector::new(d, 0.0, 0.0)], vec![Vector::x(), Vector::x()])
        })
        .collect();
    let m = run(&steps, &ObstacleField::default());
    assert_eq!(m["conflicts"], 2.0);
    assert_eq!(m["drone_conflicts"], 2.0);
    assert_eq!(m["collisions"], 0.0);
    assert_eq!(m["min_separation"], 10.0);
    // Drone 1 flew 40 + 2 + 28 + 26 + 16 = 112 m, drone 0 none: mean 56 m.
    assert!((m["path_length"] - 56.0).abs() < 1e-12);
    // Parallel flight: SwarmLab's order is 1; the swarm is one component.
    assert_eq!(m["order"], 1.0);
    assert_eq!(m["union"], 1.0);
}

#[test]
fn obstacle_conflicts_collisions_and_arrival() {
    let field = ObstacleField::new(vec![fsapio_core::Obstacle::cylinder(0.0, 0.0, 10.0, 100.0).unwrap()]);
    // One drone passing the cylinder: clearances 30, 5 (conflict < 10), 0.5 (collision < 1), 50.
    let xs = [40.0, 15.0, 10.5, 60.0];
    let steps: Vec<_> = xs
        .iter()
        .enumerate()
        .map(|(k, &x)| (k as f64, vec![Vector::new(x, 0.0, 50.0)], vec![Vector::zeros()]))
        .collect();
    let m = run(&steps, &field);
    assert_eq!(m["obstacle_conflicts"], 1.0);
    assert_eq!(m["collisions"], 1.0);
    assert!((m["min_obstacle_clearance"] - 0.5).abs() < 1e-9);
    // The target is the final position (x = 60 m), first within 10 m at the last step, t = 3 s.
    assert_eq!(m["arrival_time"], 3.0);
    assert_eq!(m["arrived_fraction"], 1.0);
}
