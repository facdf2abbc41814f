//! Collisions and SwarmLab's `safety` with mixed body radii, against an O(N²)
//! brute force on the same positions: a pair collides closer than r_i + r_j, a drone
//! and a cylinder at a clearance below r_i.

use fsapio_core::metrics::run::{MetricsAccumulator, StepObservation};
use fsapio_core::metrics::swarm::{safety, safety_of_bodies};
use fsapio_core::world::separation::Separation;
use fsapio_core::{
    compute_indicators, IndicatorParams, NeighborLists, Obstacle, ObstacleField, Vector, Zone,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeSet;

/// A cylinder standing on z = 0: (center x, center y, radius, height), m.
const CYLINDER: (f64, f64, f64, f64) = (30.0, 30.0, 6.0, 100.0);

/// The clearance of a point at 0 ≤ z ≤ height outside the cylinder: ρ − R.
fn clearance(p: &Vector) -> f64 {
    let (cx, cy, r, _) = CYLINDER;
    ((p.x - cx).powi(2) + (p.y - cy).powi(2)).sqrt() - r
}

/// Random walks of `n` drones in a 60 m box at z = 50 m, kept out of the cylinder.
fn walks(n: usize, steps: usize, seed: u64) -> Vec<Vec<Vector>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut p: Vec<Vector> =
        (0..n).map(|_| Vector::new(rng.random_range(0.0..60.0), rng.random_range(0.0..60.0), 50.0)).collect();
    let mut out = Vec::new();
    for _ in 0..steps {
        for q in &mut p {
            let step = Vector::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0), 0.0);
            let moved = *q + step;
            if clearance(&moved) > 0.01 && (0.0..60.0).contains(&moved.x) && (0.0..60.0).contains(&moved.y) {
                *q = moved;
            }
        }
        out.push(p.clone());
    }
    out
}

/// The accumulator's metrics over the walks.
fn accumulated(
    walk: &[Vec<Vector>],
    radii: &[f64],
    field: &ObstacleField,
) -> std::collections::BTreeMap<String, f64> {
    let params = IndicatorParams::default();
    let finals = walk.last().unwrap().clone();
    let mut acc = MetricsAccumulator::new(
        Separation::default(),
        params.perception_radius,
        finals.clone(),
        radii.to_vec(),
    );
    let v = vec![Vector::x(); radii.len()];
    for (t, p) in walk.iter().enumerate() {
        let lists = NeighborLists::build(p, params.perception_radius, None);
        let ind = compute_indicators(p, &v, &params).unwrap();
        let scores = vec![0.5; p.len()];
        let zones = vec![Zone::Alert; p.len()];
        acc.observe(&StepObservation {
            time: t as f64,
            positions: p,
            velocities: &v,
            targets: &finals,
            neighbors: &lists,
            obstacles: field,
            indicators: &ind,
            scores: &scores,
            zones: &zones,
            complete_lists: None,
        });
    }
    acc.finish()
}

/// Brute force: (collision entries, mean of SwarmLab's safety over steps 0, 10, 20, …).
fn brute_force(walk: &[Vec<Vector>], radii: &[f64]) -> (usize, f64) {
    let n = radii.len();
    let mut previous = BTreeSet::new();
    let (mut entries, mut safety_sum, mut samples) = (0, 0.0, 0);
    for (t, p) in walk.iter().enumerate() {
        let mut now = BTreeSet::new();
        let mut colliding_pairs = 0;
        for i in 0..n {
            for j in i + 1..n {
                if (p[i] - p[j]).norm() < radii[i] + radii[j] {
                    now.insert((i, j));
                    colliding_pairs += 1;
                }
            }
            if clearance(&p[i]) < radii[i] {
                now.insert((i, n));
            }
        }
        entries += now.difference(&previous).count();
        previous = now;
        if t % 10 == 0 {
            safety_sum += 1.0 - colliding_pairs as f64 / (n * (n - 1) / 2) as f64;
            samples += 1;
        }
    }
    (entries, safety_sum / samples as f64)
}

#[test]
fn collisions_and_safety_with_mixed_radii_match_a_brute_force() {
    let (cx, cy, r, h) = CYLINDER;
    let field = ObstacleField::new(vec![Obstacle::cylinder(cx, cy, r, h).unwrap()]);
    for seed in 0..4 {
        let n = 25;
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let radii: Vec<f64> = (0..n).map(|_| rng.random_range(0.5..8.0)).collect();
        let walk = walks(n, 60, seed);
        let (entries, safety_mean) = brute_force(&walk, &radii);
        let m = accumulated(&walk, &radii, &field);
        assert!(entries > 10, "seed {seed}: a test with few collisions tests little ({entries})");
        assert_eq!(m["collisions"], entries as f64, "seed {seed}");
        assert!((m["safety"] - safety_mean).abs() < 1e-12, "seed {seed}: {} vs {safety_mean}", m["safety"]);
        // The same drones, all of the smallest size, collide less: the radii are used.
        let small = vec![0.5; n];
        let (fewer, _) = brute_force(&walk, &small);
        assert_eq!(accumulated(&walk, &small, &field)["collisions"], fewer as f64);
        assert!(fewer < entries);
    }
}

#[test]
fn swarm_safety_of_bodies_is_the_brute_force_and_uniform_radii_give_the_scalar_metric() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let p: Vec<Vector> = (0..300)
        .map(|_| {
            Vector::new(
                rng.random_range(0.0..100.0),
                rng.random_range(0.0..100.0),
                rng.random_range(0.0..10.0),
            )
        })
        .collect();
    let radii: Vec<f64> = (0..300).map(|_| rng.random_range(0.5..4.0)).collect();
    let colliding = (0..p.len())
        .flat_map(|i| (i + 1..p.len()).map(move |j| (i, j)))
        .filter(|&(i, j)| (p[i] - p[j]).norm() < radii[i] + radii[j])
        .count();
    assert!(colliding > 0);
    let expected = 1.0 - colliding as f64 / (300.0 * 299.0 / 2.0);
    assert!((safety_of_bodies(&p, &radii) - expected).abs() < 1e-15);
    for r in [0.5, 1.0, 2.5, 3.0] {
        assert_eq!(safety_of_bodies(&p, &vec![r; 300]).to_bits(), safety(&p, 2.0 * r).to_bits());
    }
}
