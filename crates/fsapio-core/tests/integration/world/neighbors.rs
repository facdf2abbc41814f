//! Property tests of the neighbour search (public API of `fsapio_core` only): the grid
//! `NeighborLists::build` equals `brute_force` and the definition, also with drones
//! exactly at distance R, coincident drones, and caps with ties.

use fsapio_core::{NeighborLists, Vector};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::Index;

/// Cases per property: the given number in release mode, a 32nd in a debug build.
const fn cases(release: u32) -> u32 {
    if cfg!(debug_assertions) {
        release / 32
    } else {
        release
    }
}

fn point(half: f64) -> impl Strategy<Value = Vector> {
    (-half..half, -half..half, -half..half).prop_map(|(x, y, z)| Vector::new(x, y, z))
}

/// The definition: `j ≠ i` with `d² ≤ R²`, the `cap` nearest by (d², index), by index.
fn naive_lists(p: &[Vector], radius: f64, cap: Option<usize>) -> Vec<Vec<usize>> {
    (0..p.len())
        .map(|i| {
            let d2 = |j: usize| (p[j] - p[i]).norm_squared();
            let mut list: Vec<usize> = (0..p.len()).filter(|&j| j != i && d2(j) <= radius * radius).collect();
            if let Some(k) = cap {
                list.sort_by(|&a, &b| d2(a).total_cmp(&d2(b)).then(a.cmp(&b)));
                list.truncate(k);
                list.sort_unstable();
            }
            list
        })
        .collect()
}

fn check_neighbours(p: &[Vector], radius: f64, cap: Option<usize>) -> Result<(), TestCaseError> {
    let grid = NeighborLists::build(p, radius, cap);
    let brute = NeighborLists::brute_force(p, radius, cap);
    prop_assert_eq!(&grid, &brute);
    prop_assert_eq!(grid.len(), p.len());
    for (i, want) in naive_lists(p, radius, cap).iter().enumerate() {
        let got: Vec<usize> = grid.of(i).iter().map(|nb| nb.index).collect();
        prop_assert_eq!(&got, want, "drone {}", i);
        for nb in grid.of(i) {
            prop_assert_eq!(nb.distance_squared, (p[nb.index] - p[i]).norm_squared());
        }
    }
    Ok(())
}

fn cap() -> impl Strategy<Value = Option<usize>> {
    prop_oneof![Just(None), (1usize..10).prop_map(Some)]
}

/// More than 64 drones (the grid's threshold) on an integer lattice, where distances
/// are exact: many lie on cell boundaries (multiples of R), several pairs sit exactly
/// R apart along an axis, and some drones coincide (d = 0; ties for the cap).
fn lattice_swarm() -> impl Strategy<Value = (Vec<Vector>, f64)> {
    (65usize..300, 20i64..400, 1i64..6).prop_flat_map(|(n, radius, cells)| {
        let half = radius * cells;
        let coordinate = prop_oneof![
            3 => -half..=half,
            1 => (-cells..=cells).prop_map(move |c| c * radius),
        ];
        let lattice_point = (coordinate.clone(), coordinate.clone(), coordinate)
            .prop_map(|(x, y, z)| Vector::new(x as f64, y as f64, z as f64));
        let at_radius = vec((any::<Index>(), 0usize..3, any::<bool>()), 1..20);
        let coincident = vec(any::<Index>(), 0..5);
        (vec(lattice_point, n), at_radius, coincident).prop_map(move |(mut p, at_radius, coincident)| {
            let r = radius as f64;
            for (index, axis, negative) in at_radius {
                let mut q = p[index.index(p.len())];
                q[axis] += if negative { -r } else { r };
                p.push(q);
            }
            for index in coincident {
                p.push(p[index.index(p.len())]);
            }
            (p, r)
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(512)))]

    #[test]
    fn grid_equals_brute_force_on_lattice_swarms((p, radius) in lattice_swarm(), cap in cap()) {
        check_neighbours(&p, radius, cap)?;
        // The construction put at least one pair exactly R apart.
        let lists = NeighborLists::build(&p, radius, None);
        let at_radius =
            (0..p.len()).any(|i| lists.of(i).iter().any(|nb| nb.distance_squared == radius * radius));
        prop_assert!(at_radius);
    }

    #[test]
    fn grid_equals_brute_force_on_random_swarms(
        n in 65usize..500,
        side in 100.0..3000.0f64,
        centre in point(1e4),
        radius in 50.0..400.0f64,
        cap in cap(),
        seed_points in vec(point(1.0), 500),
    ) {
        let p: Vec<Vector> = seed_points[..n].iter().map(|u| centre + u * side).collect();
        check_neighbours(&p, radius, cap)?;
    }
}

/// A planar swarm of `n` drones on an integer lattice (exact distances) with `extra`
/// drones placed exactly R from another along x or y and some coincident pairs.
fn planar_lattice(n: usize, radius: i64, seed: u64) -> Vec<Vector> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let side = radius * (n as f64).sqrt() as i64 / 2;
    let mut p: Vec<Vector> = (0..n)
        .map(|_| Vector::new(rng.random_range(0..side) as f64, rng.random_range(0..side) as f64, 60.0))
        .collect();
    for k in 0..n / 20 {
        let q = p[rng.random_range(0..p.len())];
        let step = if k % 2 == 0 {
            Vector::new(radius as f64, 0.0, 0.0)
        } else {
            Vector::new(0.0, radius as f64, 0.0)
        };
        p.push(q + step);
        p.push(q);
    }
    p
}

/// Above the parallel threshold (2 048 drones), with drones at exactly R, coincident
/// drones and caps with ties: the grid equals the definition.
#[test]
fn grid_equals_the_definition_on_big_planar_swarms() {
    for (n, radius, seed) in [(3000, 60, 1), (5000, 300, 2)] {
        let p = planar_lattice(n, radius, seed);
        for cap in [None, Some(1), Some(10)] {
            check_neighbours(&p, radius as f64, cap).unwrap();
        }
    }
}

/// The lists do not depend on the number of threads.
#[test]
fn one_and_two_threads_give_identical_lists() {
    let p = planar_lattice(20_000, 60, 3);
    let build = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| NeighborLists::build(&p, 60.0, Some(10)))
    };
    assert_eq!(build(1), build(2));
}
