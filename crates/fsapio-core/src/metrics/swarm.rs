//! SwarmLab's swarm metrics of one snapshot (Soria, Schiano & Floreano, "SwarmLab: a
//! Matlab drone swarm simulator", IROS 2020; docs/method.md §6), reported for comparability:
//!
//! | metric | formula | range |
//! |--------|---------|-------|
//! | [`order`] | `1/(M(M−1)) Σ_{i≠j} v_i·v_j/(|v_i||v_j|)` over the M moving drones | [−1/(M−1), 1] |
//! | [`safety`] | `1 − #{pairs with d_ij < d_c} / (N(N−1)/2)` (d_c = r_i + r_j in [`safety_of_bodies`]) | [0, 1] |
//! | [`union`] | `1 − (n_components − 1)/(N − 1)` of the neighbour graph | [0, 1] |
//! | [`algebraic_connectivity`] | `λ₂(L)/N`, L the unweighted graph Laplacian | [0, 1] |
//!
//! Larger is better for all four. The graph of [`union`] and
//! [`algebraic_connectivity`] is the neighbour relation made symmetric: i and j are
//! linked when either lists the other, which only matters for capped lists.

use crate::math::Vector;
use crate::world::neighbors::NeighborLists;
use faer::{Mat, Side};

/// Mean pairwise alignment of the headings `u_i = v_i/|v_i|` (velocities in m/s):
/// `1/(M(M−1)) Σ_{i≠j} u_i·u_j`, computed in O(N) as `(|Σ u|² − Σ |u|²) / (M(M−1))`.
///
/// A drone with zero (or non-finite) speed has no heading: it is left out, and M
/// counts the others. With fewer than two moving drones the swarm is trivially
/// aligned and the order is 1. The result is clamped to [−1, 1] against rounding.
pub fn order(velocities: &[Vector]) -> f64 {
    let mut sum = Vector::zeros();
    let mut sum_of_squares = 0.0;
    let mut moving = 0usize;
    for v in velocities {
        let speed = v.norm();
        if speed > 0.0 && speed.is_finite() {
            let heading = v / speed;
            sum += heading;
            sum_of_squares += heading.norm_squared();
            moving += 1;
        }
    }
    if moving < 2 {
        return 1.0;
    }
    let m = moving as f64;
    ((sum.norm_squared() - sum_of_squares) / (m * (m - 1.0))).clamp(-1.0, 1.0)
}

/// `1 − (number of pairs closer than collision_distance) / (N(N−1)/2)` for positions
/// in m; 1 for N < 2.
///
/// "Closer" is strict: a pair at exactly `collision_distance` does not collide (the
/// neighbour lists include equality, so it is filtered out). The pairs come from
/// [`NeighborLists::build`] with radius `collision_distance`, so the cost is
/// O(N log N + N k). `collision_distance` should be finite and > 0; a non-positive or
/// NaN one admits no collision and gives 1.
pub fn safety(positions: &[Vector], collision_distance: f64) -> f64 {
    safety_in(positions, collision_distance, &mut NeighborLists::default())
}

/// [`safety`] with the pairs' lists rebuilt in `lists` (a simulation's metrics keep
/// one between samples, so that sampling allocates nothing).
pub fn safety_in(positions: &[Vector], collision_distance: f64, lists: &mut NeighborLists) -> f64 {
    let n = positions.len();
    if n < 2 || collision_distance.is_nan() || collision_distance <= 0.0 {
        return 1.0;
    }
    lists.rebuild(positions, collision_distance, None);
    let limit = collision_distance * collision_distance;
    let colliding: usize = (0..n)
        .map(|i| lists.of(i).iter().filter(|nb| nb.index > i && nb.distance_squared < limit).count())
        .sum();
    let pairs = n as f64 * (n as f64 - 1.0) / 2.0;
    1.0 - colliding as f64 / pairs
}

/// [`safety`] for drones of body radii `radii` (m, one per drone): a pair collides
/// closer than `r_i + r_j`. With every radius r it is `safety(positions, 2 r)` exactly
/// (`r + r = 2 r` in floating point, and the same lists are searched).
pub fn safety_of_bodies(positions: &[Vector], radii: &[f64]) -> f64 {
    let max_radius = radii.iter().copied().fold(0.0, f64::max);
    safety_of_bodies_in(positions, radii, max_radius, &mut NeighborLists::default())
}

/// [`safety_of_bodies`] with the pairs' lists rebuilt in `lists`, `max_radius` the
/// largest of `radii` (the pairs are searched within `2 max_radius`).
pub fn safety_of_bodies_in(
    positions: &[Vector],
    radii: &[f64],
    max_radius: f64,
    lists: &mut NeighborLists,
) -> f64 {
    let n = positions.len();
    let reach = 2.0 * max_radius;
    if n < 2 || reach.is_nan() || reach <= 0.0 {
        return 1.0;
    }
    assert_eq!(radii.len(), n, "one radius per drone");
    lists.rebuild(positions, reach, None);
    safety_of_bodies_among(lists, radii)
}

/// [`safety_of_bodies`] with the pairs read from `lists`, lists of the same positions
/// that hold every pair within at least `2 max r` (the largest contact distance:
/// [`NeighborLists::complete_within`]), such as a simulation's own: the same count, and
/// so the same value, as a search of its own.
pub fn safety_of_bodies_among(lists: &NeighborLists, radii: &[f64]) -> f64 {
    let n = lists.len();
    if n < 2 {
        return 1.0;
    }
    assert_eq!(radii.len(), n, "one radius per drone");
    let colliding: usize = (0..n)
        .map(|i| {
            lists
                .of(i)
                .iter()
                .filter(|nb| {
                    let contact = radii[i] + radii[nb.index];
                    nb.index > i && nb.distance_squared < contact * contact
                })
                .count()
        })
        .sum();
    let pairs = n as f64 * (n as f64 - 1.0) / 2.0;
    1.0 - colliding as f64 / pairs
}

/// `1 − (n_components − 1)/(N − 1)` of the symmetrised neighbour graph: 1 when it is
/// connected, 0 when every drone is isolated; 1 for N ≤ 1. Union-find with path
/// halving and union by size: O(N + E α(N)).
pub fn union(lists: &NeighborLists) -> f64 {
    union_in(lists, &mut Vec::new(), &mut Vec::new())
}

/// [`union`] with the union-find arrays in `parent` and `size` (overwritten; kept by a
/// simulation's metrics between samples).
pub fn union_in(lists: &NeighborLists, parent: &mut Vec<usize>, size: &mut Vec<usize>) -> f64 {
    let n = lists.len();
    if n <= 1 {
        return 1.0;
    }
    parent.clear();
    parent.extend(0..n);
    size.clear();
    size.resize(n, 1);
    let mut components = n;
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for nb in lists.of(i) {
            let (mut a, mut b) = (root(parent, i), root(parent, nb.index));
            if a != b {
                if size[a] < size[b] {
                    std::mem::swap(&mut a, &mut b);
                }
                parent[b] = a;
                size[a] += size[b];
                components -= 1;
            }
        }
    }
    1.0 - (components - 1) as f64 / (n - 1) as f64
}

/// The algebraic connectivity λ₂/N: the second-smallest eigenvalue of the unweighted
/// Laplacian `L = D − A` of the symmetrised neighbour graph, divided by N. It is 0
/// exactly when the graph is disconnected and 1 for the complete graph (λ₂(K_N) = N);
/// 0 for N ≤ 1.
///
/// Dense: L is an N×N matrix decomposed by faer's self-adjoint eigensolver, so the
/// cost is O(N³) time and O(N²) memory — meant for N ≲ 2 000. Returns NaN if the
/// eigensolver fails (never seen: L is finite and symmetric).
pub fn algebraic_connectivity(lists: &NeighborLists) -> f64 {
    let n = lists.len();
    if n <= 1 {
        return 0.0;
    }
    let mut adjacency = vec![false; n * n];
    for i in 0..n {
        for nb in lists.of(i) {
            adjacency[i * n + nb.index] = true;
            adjacency[nb.index * n + i] = true;
        }
    }
    let degree: Vec<f64> =
        (0..n).map(|i| adjacency[i * n..(i + 1) * n].iter().filter(|&&a| a).count() as f64).collect();
    let laplacian = Mat::from_fn(n, n, |i, j| {
        if i == j {
            degree[i]
        } else if adjacency[i * n + j] {
            -1.0
        } else {
            0.0
        }
    });
    // Eigenvalues only (no eigenvectors: a 500-drone run spent 5× its steps' time in
    // the full decomposition).
    match laplacian.self_adjoint_eigenvalues(Side::Lower) {
        // Ascending eigenvalues; λ₁ = 0. Rounding can push λ₂ of a disconnected graph
        // just below 0: clamp.
        Ok(eigenvalues) => eigenvalues[1].max(0.0) / n as f64,
        Err(_) => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::PI;

    fn line(n: usize, spacing: f64) -> Vec<Vector> {
        (0..n).map(|i| Vector::new(spacing * i as f64, 0.0, 0.0)).collect()
    }

    #[test]
    fn order_of_simple_flights() {
        let v = Vector::new(3.0, -4.0, 1.0);
        assert!((order(&[v; 7]) - 1.0).abs() < 1e-12);
        assert_eq!(order(&[v, -2.0 * v]), -1.0);
        // Three headings at 120° in a plane: Σu = 0, so order = −3/(3·2) = −1/2.
        let fan: Vec<Vector> = (0..3)
            .map(|k| Vector::new((2.0 * PI * k as f64 / 3.0).cos(), (2.0 * PI * k as f64 / 3.0).sin(), 0.0))
            .collect();
        assert!((order(&fan) + 0.5).abs() < 1e-12);
        // Hovering drones have no heading and are left out.
        assert_eq!(order(&[v, Vector::zeros(), -v]), -1.0);
        assert_eq!(order(&[v, Vector::zeros()]), 1.0);
        assert_eq!(order(&[]), 1.0);
    }

    #[test]
    fn order_equals_the_pairwise_mean() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let v: Vec<Vector> = (0..300)
            .map(|_| {
                Vector::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(0.0..1.0),
                )
            })
            .collect();
        let mut total = 0.0;
        for i in 0..v.len() {
            for j in 0..v.len() {
                if i != j {
                    total += v[i].dot(&v[j]) / (v[i].norm() * v[j].norm());
                }
            }
        }
        let n = v.len() as f64;
        assert!((order(&v) - total / (n * (n - 1.0))).abs() < 1e-12);
    }

    #[test]
    fn safety_counts_strictly_closer_pairs() {
        assert_eq!(safety(&[Vector::zeros()], 2.0), 1.0);
        // Pairs (0,1) at 1 m and (1,2) at exactly 2 m: only the first collides.
        let p = [Vector::zeros(), Vector::new(1.0, 0.0, 0.0), Vector::new(3.0, 0.0, 0.0)];
        assert!((safety(&p, 2.0) - (1.0 - 1.0 / 3.0)).abs() < 1e-15);
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let p: Vec<Vector> = (0..400)
            .map(|_| {
                Vector::new(
                    rng.random_range(0.0..100.0),
                    rng.random_range(0.0..100.0),
                    rng.random_range(0.0..10.0),
                )
            })
            .collect();
        let colliding = (0..p.len())
            .flat_map(|i| (i + 1..p.len()).map(move |j| (i, j)))
            .filter(|&(i, j)| (p[i] - p[j]).norm() < 5.0)
            .count();
        assert!(colliding > 0);
        assert!((safety(&p, 5.0) - (1.0 - colliding as f64 / (400.0 * 399.0 / 2.0))).abs() < 1e-15);
    }

    #[test]
    fn union_counts_components() {
        assert_eq!(union(&NeighborLists::build(&line(50, 10.0), 10.0, None)), 1.0);
        assert_eq!(union(&NeighborLists::build(&line(50, 10.0), 5.0, None)), 0.0);
        // Two clusters of 5, 1 km apart: 1 − 1/9.
        let mut p = line(5, 1.0);
        p.extend(line(5, 1.0).iter().map(|q| q + Vector::new(1000.0, 0.0, 0.0)));
        assert!((union(&NeighborLists::build(&p, 2.0, None)) - (1.0 - 1.0 / 9.0)).abs() < 1e-15);
        assert_eq!(union(&NeighborLists::default()), 1.0);
    }

    #[test]
    fn algebraic_connectivity_of_known_graphs() {
        for n in [2usize, 5, 20, 100] {
            let tolerance = 1e-12 * n as f64;
            // Complete graph: every drone within reach of every other, λ₂ = N.
            let complete = NeighborLists::build(&line(n, 1.0), 1000.0, None);
            assert!((algebraic_connectivity(&complete) - 1.0).abs() < tolerance, "K_{n}");
            // Path: λ₂ = 2(1 − cos(π/N)).
            let path = NeighborLists::build(&line(n, 1.0), 1.0, None);
            let expected = 2.0 * (1.0 - (PI / n as f64).cos()) / n as f64;
            assert!((algebraic_connectivity(&path) - expected).abs() < tolerance, "P_{n}");
            // Isolated drones: disconnected, λ₂ = 0.
            let isolated = NeighborLists::build(&line(n, 1.0), 0.5, None);
            assert!(algebraic_connectivity(&isolated).abs() < tolerance, "isolated {n}");
        }
        // Capped lists are symmetrised: a line capped to 1 neighbour is still the path.
        let capped = NeighborLists::build(&line(10, 1.0), 1.0, Some(1));
        let expected = 2.0 * (1.0 - (PI / 10.0).cos()) / 10.0;
        assert!((algebraic_connectivity(&capped) - expected).abs() < 1e-12);
        assert_eq!(algebraic_connectivity(&NeighborLists::default()), 0.0);
    }
}
