//! Proximity over recorded frames: the entries against a brute-force count over every
//! pair, and against the run metrics fed the same frames.

use fsapio_core::metrics::contacts::ContactRule;
use fsapio_core::metrics::proximity::{close_pairs, contact_entries, min_separation_per_step, Frames};
use fsapio_core::metrics::run::{MetricsAccumulator, StepObservation};
use fsapio_core::world::separation::Separation;
use fsapio_core::{
    compute_indicators, IndicatorParams, NeighborLists, Obstacle, ObstacleField, Vector, Zone,
};

/// A reproducible uniform number in [0, 1) (SplitMix64).
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) as f64 / 2f64.powi(64)
}

/// `steps` frames of `n` drones random-walking in a box of `side` m, step-major.
fn random_walk(seed: u64, steps: usize, n: usize, side: f64) -> Vec<Vector> {
    let mut state = seed;
    let mut now: Vec<Vector> = (0..n)
        .map(|_| Vector::new(uniform(&mut state), uniform(&mut state), uniform(&mut state)) * side)
        .collect();
    let mut out = Vec::with_capacity(steps * n);
    for _ in 0..steps {
        out.extend_from_slice(&now);
        for p in &mut now {
            *p +=
                Vector::new(uniform(&mut state) - 0.5, uniform(&mut state) - 0.5, uniform(&mut state) - 0.5)
                    * 4.0;
        }
    }
    out
}

fn forest(side: f64) -> ObstacleField {
    ObstacleField::new(
        (0..6)
            .map(|k| {
                let x = side * (0.15 + 0.14 * k as f64);
                Obstacle::cylinder(x, side * 0.5, 3.0 + k as f64, side * 0.6).unwrap()
            })
            .collect(),
    )
}

#[test]
fn entries_are_the_rising_edges_of_every_pair_below_its_threshold() {
    // 90 drones: above the brute-force size, so the neighbour grid finds the pairs.
    let (steps, n, side) = (20, 90, 80.0);
    let positions = random_walk(1, steps, n, side);
    let frames = Frames::new(&positions, steps, n).unwrap();
    let radii: Vec<f64> = (0..n).map(|i| 0.5 + (i % 7) as f64 * 0.5).collect();
    let rule = ContactRule { radii: &radii, conflict_distance: 9.0, obstacle_conflict_distance: 6.0 };
    let field = forest(side);
    let found = contact_entries(&frames, &field, &rule).unwrap();

    let mut collisions = Vec::new();
    let mut conflicts = Vec::new();
    let mut before: (Vec<bool>, Vec<bool>) = (vec![false; n * (n + 6)], vec![false; n * (n + 6)]);
    for t in 0..steps {
        let p = frames.frame(t);
        let mut now = (vec![false; n * (n + 6)], vec![false; n * (n + 6)]);
        for i in 0..n {
            for j in i + 1..n {
                let d = (p[j] - p[i]).norm();
                now.0[i * (n + 6) + j] = d < radii[i] + radii[j];
                now.1[i * (n + 6) + j] = d < 9.0;
            }
            for (k, obstacle) in field.obstacles().iter().enumerate() {
                let c = obstacle.proximity(&p[i]).clearance;
                now.0[i * (n + 6) + n + k] = c < radii[i];
                now.1[i * (n + 6) + n + k] = c < 6.0;
            }
        }
        for key in 0..n * (n + 6) {
            let pair = (key / (n + 6), key % (n + 6));
            if now.0[key] && !before.0[key] {
                collisions.push((t, pair));
            }
            if now.1[key] && !before.1[key] {
                conflicts.push((t, pair));
            }
        }
        before = now;
    }
    let keys = |entries: &[fsapio_core::metrics::proximity::Entry]| -> Vec<(usize, (usize, usize))> {
        entries.iter().map(|e| (e.step, e.contact.pair)).collect()
    };
    assert!(!collisions.is_empty() && conflicts.iter().any(|(_, (_, j))| *j >= n));
    assert_eq!(keys(&found.collisions), collisions);
    assert_eq!(keys(&found.conflicts), conflicts);
}

#[test]
fn entries_are_what_the_run_metrics_count() {
    let (steps, n, side) = (30, 120, 100.0);
    let positions = random_walk(2, steps, n, side);
    let frames = Frames::new(&positions, steps, n).unwrap();
    let thresholds = Separation { body_radius: 2.0, ..Separation::default() };
    // Mixed body sizes (1-4 m), as a scenario's radii give the accumulator.
    let radii: Vec<f64> = (0..n).map(|i| 1.0 + (i % 4) as f64).collect();
    let rule = ContactRule {
        radii: &radii,
        conflict_distance: thresholds.conflict_distance,
        obstacle_conflict_distance: thresholds.obstacle_conflict_distance,
    };
    let field = forest(side);
    let found = contact_entries(&frames, &field, &rule).unwrap();

    let params = IndicatorParams::default();
    let last = frames.frame(steps - 1).to_vec();
    let mut metrics =
        MetricsAccumulator::new(thresholds, params.perception_radius, last.clone(), radii.clone());
    let velocities = vec![Vector::x(); n];
    for t in 0..steps {
        let p = frames.frame(t);
        let lists = NeighborLists::build(p, params.perception_radius, None);
        let indicators = compute_indicators(p, &velocities, &params).unwrap();
        metrics.observe(&StepObservation {
            time: t as f64,
            positions: p,
            velocities: &velocities,
            targets: &last,
            neighbors: &lists,
            obstacles: &field,
            indicators: &indicators,
            scores: &vec![0.5; n],
            zones: &vec![Zone::Safe; n],
            complete_lists: None,
        });
    }
    let m = metrics.finish();
    let obstacle_conflicts = found.conflicts.iter().filter(|e| e.contact.pair.1 >= n).count();
    assert!(m["collisions"] > 0.0 && m["obstacle_conflicts"] > 0.0);
    assert_eq!(m["collisions"], found.collisions.len() as f64);
    assert_eq!(m["conflicts"], found.conflicts.len() as f64);
    assert_eq!(m["obstacle_conflicts"], obstacle_conflicts as f64);
}

#[test]
fn close_pairs_and_min_separation_agree_with_every_pair() {
    let (steps, n, side) = (8, 200, 120.0);
    let positions = random_walk(3, steps, n, side);
    let frames = Frames::new(&positions, steps, n).unwrap();
    let pairs = close_pairs(&frames, 7.5).unwrap();
    let mut expected = Vec::new();
    let mut nearest = vec![f64::INFINITY; steps];
    for (t, best) in nearest.iter_mut().enumerate() {
        let p = frames.frame(t);
        for i in 0..n {
            for j in i + 1..n {
                let d = (p[j] - p[i]).norm();
                *best = best.min(d);
                if d < 7.5 {
                    expected.push((t, i, j, d));
                }
            }
        }
    }
    let got: Vec<_> = pairs.iter().map(|p| (p.step, p.i, p.j, p.separation)).collect();
    assert!(!expected.is_empty());
    assert_eq!(got, expected);
    assert_eq!(min_separation_per_step(&frames), nearest);
}

#[test]
fn frames_name_the_bad_coordinate() {
    let mut positions = random_walk(4, 2, 3, 10.0);
    positions[4].y = f64::NAN;
    let message = Frames::new(&positions, 2, 3).unwrap_err().to_string();
    assert!(message.contains("positions[1, 1, 1] = NaN"), "{message}");
    assert!(Frames::new(&positions, 3, 3).unwrap_err().to_string().contains("positions"));
}
