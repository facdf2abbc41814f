//! Property tests of the clustering: the marked-array algorithm, by slot
//! (`barrat_clustering`, the one the indicators use) and by index
//! (`barrat_clustering_of`, the look-ahead's), equals the textbook merge of
//! sorted lists (`barrat_clustering_merge`) to the last bit, on random swarms with and
//! without a neighbour cap (asymmetric lists), coincident drones and tiny swarms; and
//! it leaves no mark behind (a second pass over the same lists gives the same values).

use fsapio_core::safety::clustering::{barrat_clustering, barrat_clustering_merge, barrat_clustering_of};
use fsapio_core::safety::indicators::weight;
use fsapio_core::{NeighborLists, Vector};
use proptest::collection::vec;
use proptest::prelude::*;

/// Cases per property: the given number in release mode, a 32nd in a debug build.
const fn cases(release: u32) -> u32 {
    if cfg!(debug_assertions) {
        release / 32
    } else {
        release
    }
}

/// Positions on a coarse lattice (many coincident drones and exact ties) or anywhere.
fn swarm() -> impl Strategy<Value = Vec<Vector>> {
    prop_oneof![
        vec((0..6i32, 0..6i32, 0..2i32), 0..120).prop_map(|c| c
            .into_iter()
            .map(|(x, y, z)| Vector::new(x.into(), y.into(), z.into()) * 40.0)
            .collect()),
        vec((-300.0..300.0f64, -300.0..300.0f64, -50.0..50.0f64), 0..400)
            .prop_map(|c| c.into_iter().map(|(x, y, z)| Vector::new(x, y, z)).collect()),
    ]
}

fn strength(lists: &NeighborLists, i: usize) -> f64 {
    lists.of(i).iter().map(|nb| weight(nb.distance_squared)).sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(256)))]

    #[test]
    fn marked_lookup_equals_the_merge_bit_for_bit(
        p in swarm(),
        radius in 20.0..200.0f64,
        cap in prop::option::of(1usize..12),
    ) {
        let lists = NeighborLists::build(&p, radius, cap);
        for pass in 0..2 {
            for i in 0..p.len() {
                let s = strength(&lists, i);
                let merged = barrat_clustering_merge(lists.of(i), |j| lists.of(j), s, weight);
                let marked = barrat_clustering(&lists, i, s, weight);
                let by_index = barrat_clustering_of(lists.of(i), |j| lists.of(j), s, weight);
                prop_assert_eq!(marked.to_bits(), merged.to_bits(), "drone {} pass {}", i, pass);
                prop_assert_eq!(by_index.to_bits(), merged.to_bits(), "drone {} pass {}", i, pass);
                prop_assert!((0.0..=1.0 + 1e-12).contains(&marked), "c = {}", marked);
            }
        }
    }
}

#[test]
fn own_list_different_from_the_stored_one() {
    // The look-ahead passes a rescanned own list with the other drones' stored lists,
    // some of which leave i out (a cap): only members of the own list count.
    let p: Vec<Vector> =
        (0..30).map(|k| Vector::new(f64::from(k % 6) * 10.0, f64::from(k / 6) * 10.0, 0.0)).collect();
    let lists = NeighborLists::build(&p, 25.0, Some(8));
    let own = &lists.of(7)[1..];
    let s: f64 = own.iter().map(|nb| weight(nb.distance_squared)).sum();
    let marked = barrat_clustering_of(own, |j| lists.of(j), s, weight);
    let merged = barrat_clustering_merge(own, |j| lists.of(j), s, weight);
    assert_eq!(marked.to_bits(), merged.to_bits());
    assert!(marked > 0.0);
}
