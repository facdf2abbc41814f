//! Unit tests of the neighbour search (a child module: they reach its private helpers).

use super::grid::{Grid, CELL_MARGIN};
use super::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_swarm(n: usize, side: f64, seed: u64) -> Vec<Vector> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            Vector::new(
                rng.random_range(-side..side),
                rng.random_range(-side..side),
                rng.random_range(-side..side),
            )
        })
        .collect()
}

#[test]
fn grid_equals_brute_force_on_random_swarms() {
    for (n, side, seed) in [(100, 500.0, 1), (500, 2000.0, 2), (3000, 3000.0, 3)] {
        let p = random_swarm(n, side, seed);
        for cap in [None, Some(1), Some(5)] {
            assert_eq!(
                NeighborLists::build(&p, 300.0, cap),
                NeighborLists::brute_force(&p, 300.0, cap),
                "n={n} cap={cap:?}"
            );
        }
    }
}

fn total(lists: &NeighborLists) -> u64 {
    (0..lists.len()).map(|i| lists.of(i).len() as u64).sum()
}

#[test]
fn a_limit_refuses_exactly_the_builds_beyond_it_and_changes_nothing_below() {
    // Grid (500, 3000 drones) and brute-force (40) paths, with and without a cap:
    // at the exact total the build goes through and equals the unchecked one; one
    // entry less and it is refused with that total, the lists left empty.
    for (n, side, seed) in [(40, 300.0, 5), (500, 800.0, 6), (3000, 3000.0, 7)] {
        let p = random_swarm(n, side, seed);
        for cap in [None, Some(3)] {
            let reference = NeighborLists::build(&p, 300.0, cap);
            let entries = total(&reference);
            assert!(entries > 0, "n={n}: a swarm with neighbours");
            let mut lists = NeighborLists::default();
            assert_eq!(lists.rebuild_within(&p, 300.0, cap, Some(entries as usize)), Ok(()));
            assert_eq!(lists, reference, "n={n} cap={cap:?}");
            assert_eq!(lists.rebuild_within(&p, 300.0, cap, Some(entries as usize - 1)), Err(entries));
            assert!(lists.is_empty());
            // and a refused value rebuilds normally afterwards
            assert_eq!(lists.rebuild_within(&p, 300.0, cap, None), Ok(()));
            assert_eq!(lists, reference);
        }
    }
}

#[test]
fn a_packed_swarm_counts_every_pair_and_a_cap_bounds_it() {
    // 2 000 drones in a 100 m box, R = 300 m: every pair a neighbour.
    let (n, p) = (2000u64, random_swarm(2000, 50.0, 8));
    let mut lists = NeighborLists::default();
    assert_eq!(lists.rebuild_within(&p, 300.0, None, Some(1000)), Err(n * (n - 1)));
    assert_eq!(lists.rebuild_within(&p, 300.0, Some(10), Some(1000)), Err(n * 10));
    assert_eq!(lists.rebuild_within(&p, 300.0, Some(10), Some(20_000)), Ok(()));
    assert_eq!(total(&lists), n * 10);
}

#[test]
fn the_cell_bound_is_never_below_the_exact_count() {
    for (n, side, seed) in [(100, 200.0, 9), (1000, 1500.0, 10), (5000, 4000.0, 11)] {
        let p = random_swarm(n, side, seed);
        let cell = 300.0 * (1.0 + CELL_MARGIN);
        let (mut keyed, mut order, mut sorted, mut cells) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let par = crate::parallel::Parallelism::of_swarm(n);
        Grid::sort(&p, cell, &mut keyed, &mut order, &mut sorted, &mut cells, par);
        let grid = Grid { order: &order, sorted: &sorted, cells: &cells };
        for cap in [None, Some(2)] {
            let exact = total(&NeighborLists::build(&p, 300.0, cap));
            assert_eq!(grid.entries(300.0, cap), exact, "n={n} cap={cap:?}");
            assert!(grid.entry_bound(cap) >= exact, "n={n} cap={cap:?}");
        }
    }
}

#[test]
fn rebuilding_in_place_equals_a_fresh_build() {
    // One value rebuilt over swarms that move, change size, and drop below the
    // brute-force size and back: the lists (and their storage order) are a fresh
    // build's each time, whatever the previous order and buffers held.
    let mut lists = NeighborLists::default();
    for (n, side, seed) in
        [(3000, 3000.0, 1), (3000, 3000.0, 2), (40, 300.0, 3), (2500, 2000.0, 4), (2500, 2000.0, 4)]
    {
        let mut p = random_swarm(n, side, seed);
        for step in 0..3 {
            for (k, q) in p.iter_mut().enumerate() {
                q.x += (k % 7) as f64 * step as f64;
            }
            for cap in [None, Some(4)] {
                lists.rebuild(&p, 300.0, cap);
                let fresh = NeighborLists::build(&p, 300.0, cap);
                assert_eq!(lists, fresh, "n={n} step={step} cap={cap:?}");
                assert_eq!(lists.locality_order(), fresh.locality_order());
                for s in 0..n {
                    assert_eq!(lists.stored(s), fresh.stored(s));
                }
            }
        }
    }
}

#[test]
fn a_drone_exactly_at_the_radius_is_a_neighbour() {
    // 100 drones on a line spaced exactly R apart (integers: exact in floating point).
    let p: Vec<Vector> = (0..100).map(|i| Vector::new(300.0 * i as f64, 0.0, 0.0)).collect();
    let lists = NeighborLists::build(&p, 300.0, None);
    assert_eq!(lists, NeighborLists::brute_force(&p, 300.0, None));
    assert_eq!(lists.of(0).len(), 1);
    assert_eq!(lists.of(50).iter().map(|nb| nb.index).collect::<Vec<_>>(), vec![49, 51]);
}

#[test]
fn the_cap_keeps_the_nearest_and_breaks_ties_by_index() {
    // Drone 0 at the origin; 1 and 2 tie at 10 m, 3 at 5 m, 4 at 20 m.
    let p = [
        Vector::zeros(),
        Vector::new(10.0, 0.0, 0.0),
        Vector::new(-10.0, 0.0, 0.0),
        Vector::new(0.0, 5.0, 0.0),
        Vector::new(0.0, 0.0, 20.0),
    ];
    let lists = NeighborLists::build(&p, 300.0, Some(2));
    assert_eq!(lists.of(0).iter().map(|nb| nb.index).collect::<Vec<_>>(), vec![1, 3]);
}

#[test]
fn far_flung_coordinates_fall_back_to_brute_force() {
    let mut p = random_swarm(200, 500.0, 7);
    p.push(Vector::new(1e300, 0.0, 0.0));
    p.push(Vector::new(-1e300, 0.0, 0.0));
    let lists = NeighborLists::build(&p, 300.0, None);
    assert_eq!(lists, NeighborLists::brute_force(&p, 300.0, None));
    assert!(lists.of(200).is_empty() && lists.of(201).is_empty());
}

#[test]
fn restricted_complete_lists_are_the_lists_of_their_own_build() {
    // Grid (3000, 2500 drones: parallel and serial) and brute-force (40) paths; the
    // restriction must give every drone the members and order of a build within the
    // smaller radius, capped or not.
    for (n, side, seed) in [(3000, 3000.0, 21), (2500, 2000.0, 22), (40, 300.0, 23)] {
        let p = random_swarm(n, side, seed);
        let wide = NeighborLists::build(&p, 450.0, None);
        assert!(wide.complete_within(450.0) && wide.complete_within(300.0) && !wide.complete_within(451.0));
        let mut out = NeighborLists::default();
        for cap in [None, Some(1), Some(5)] {
            wide.restrict_into(300.0, cap, &mut out);
            assert_eq!(out, NeighborLists::build(&p, 300.0, cap), "n={n} cap={cap:?}");
            assert_eq!(out.locality_order(), wide.locality_order());
            for i in 0..n {
                assert_eq!(out.slot(i), wide.slot(i));
            }
        }
        // A list the cap cut is not complete; one it did not cut still is.
        let capped = NeighborLists::build(&p, 300.0, Some(1));
        let cut = (0..n).any(|i| NeighborLists::build(&p, 300.0, None).of(i).len() > 1);
        assert_eq!(capped.complete_within(300.0), !cut, "n={n}");
        assert!(NeighborLists::build(&p, 300.0, Some(n)).complete_within(300.0));
    }
    assert!(!NeighborLists::default().complete_within(1.0));
}

/// Every kind of build carries each entry's distance, the root of its squared one, in
/// the order of the entries (grid, brute force, restricted, mapped, rebuilt in place).
#[test]
fn every_list_carries_the_roots_of_its_squared_distances() {
    let check = |lists: &NeighborLists, what: &str| {
        for i in 0..lists.len() {
            let roots: Vec<u64> = lists.of(i).iter().map(|nb| nb.distance_squared.sqrt().to_bits()).collect();
            let carried: Vec<u64> = lists.distances_of(i).iter().map(|d| d.to_bits()).collect();
            assert_eq!(roots, carried, "{what}: drone {i}");
        }
    };
    let p = random_swarm(3000, 3000.0, 4);
    let mut lists = NeighborLists::build(&p, 400.0, None);
    check(&lists, "grid");
    check(&NeighborLists::brute_force(&p[..200], 400.0, Some(3)), "brute force");
    let mut restricted = NeighborLists::default();
    lists.restrict_into(300.0, Some(4), &mut restricted);
    check(&restricted, "restricted");
    let mut mapped = NeighborLists::default();
    lists.mapped_into(&mut mapped, p.len(), |_, e| (e % 3 != 0).then_some(e as f64 * 0.5));
    check(&mapped, "mapped");
    let q = random_swarm(3000, 2000.0, 5);
    lists.rebuild(&q, 300.0, Some(6));
    check(&lists, "rebuilt");
}
