//! Barrat's weighted clustering coefficient with weights `w_ij = 1/d_ij`.
//!
//! ```text
//! c_i = 1 / (s_i (k_i − 1)) · Σ_{j ≠ h ∈ N_i, h ∈ N_j} (w_ij + w_ih) / 2
//! ```
//! over ordered pairs (j, h), with `s_i = Σ_{j∈N_i} w_ij` and `k_i = |N_i|`; 0 when
//! k_i < 2. This is Barrat et al. (PNAS 2004) and python-igraph's
//! `transitivity_local_undirected(weights=w, mode="zero")`.
//!
//! Departure from the paper: it writes the normaliser as a "clustering factor" and
//! the numerator as `w_ij + w_jk`; docs/method.md §1 fixes both to Barrat's definition.
//!
//! With a neighbour cap the relation may be asymmetric; "h ∈ N_j" then means h is in
//! j's capped list.
//!
//! # Algorithm
//! The members of N_i are marked in a per-thread array indexed by drone slot or index
//! (the mark is h's position in i's list, so it also finds w_ih, computed once per
//! member); then every h of every neighbour j's list is looked up in O(1): O(Σ_j k_j)
//! per drone, with no data-dependent branch: before j's list is walked the k_i + 1
//! possible terms are tabled by mark (+0.0 for a non-member and for j itself), so a
//! lookup is a load and an add. The terms are added in the order of increasing h within
//! each j — the order of a merge of the two sorted lists — so the sum is the same to the
//! last bit as the textbook merge, [`barrat_clustering_merge`], kept as the reference
//! (profile of a 100 000-drone crossing: the merge's unpredictable branches made the
//! clustering a third of the step).

use crate::world::neighbors::{Neighbor, NeighborLists};
use std::cell::RefCell;

/// Per-thread scratch: `marks[h]` = 1 + h's position in the current drone's list (0
/// for a drone not in it; all zero between calls), `weights[1 + a]` = w of member a
/// (`weights[0] = 0`), `terms` the terms of one neighbour j by mark. It grows to the largest drone index seen and is then reused, so
/// a simulation allocates nothing here after its first step.
#[derive(Default)]
struct Scratch {
    marks: Vec<u32>,
    weights: Vec<f64>,
    terms: Vec<f64>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// The clustering coefficient of drone `i`. `weight(d²)` maps a squared distance to
/// the edge weight (1/d with the distance floor); `strength` is s_i. The members are
/// marked by slot (see [`NeighborLists`]'s layout), so the marks read while walking
/// the neighbours' lists are as close together in memory as the lists themselves.
pub fn barrat_clustering(lists: &NeighborLists, i: usize, strength: f64, weight: impl Fn(f64) -> f64) -> f64 {
    barrat_clustering_in_slot(lists, lists.slot(i), strength, weight)
}

/// [`barrat_clustering`] of the drone stored in slot `s` of `lists`.
pub fn barrat_clustering_in_slot(
    lists: &NeighborLists,
    s: usize,
    strength: f64,
    weight: impl Fn(f64) -> f64,
) -> f64 {
    let own = lists.stored(s).0;
    barrat_clustering_in_slot_weighted(lists, s, strength, |a| weight(own[a].distance_squared))
}

/// [`barrat_clustering_in_slot`] with the weight of each member of the drone's list
/// given by its position a in the list (`weight_of(a)` = w_ij of the a-th member): for
/// a caller that has the weights at hand (the indicators compute them alongside).
pub fn barrat_clustering_in_slot_weighted(
    lists: &NeighborLists,
    s: usize,
    strength: f64,
    weight_of: impl Fn(usize) -> f64,
) -> f64 {
    let (own, own_slots) = lists.stored(s);
    marked(
        own,
        |a| own_slots[a] as usize,
        |a| {
            let their_slots = lists.stored(own_slots[a] as usize).1;
            their_slots.iter().map(|&s| s as usize)
        },
        strength,
        weight_of,
    )
}

/// [`barrat_clustering`] from drone i's own list and a way to get any neighbour j's
/// list (both sorted by index). Only the members of j's list that are also in i's are
/// read, so j's list may leave i out. The members are marked by index.
pub fn barrat_clustering_of<'l>(
    own: &[Neighbor],
    list_of: impl Fn(usize) -> &'l [Neighbor],
    strength: f64,
    weight: impl Fn(f64) -> f64,
) -> f64 {
    marked(
        own,
        |a| own[a].index,
        |a| list_of(own[a].index).iter().map(|nb| nb.index),
        strength,
        |a| weight(own[a].distance_squared),
    )
}

/// The marked-array algorithm of the module docs. `key(a)` is the mark key (index or
/// slot) of member a of `own`; `members_of(a)` yields the key of every drone in the
/// list of member a, in index order; `weight_of(a)` is w of member a.
fn marked<I: Iterator<Item = usize>>(
    own: &[Neighbor],
    key: impl Fn(usize) -> usize,
    members_of: impl Fn(usize) -> I,
    strength: f64,
    weight_of: impl Fn(usize) -> f64,
) -> f64 {
    let k = own.len();
    if k < 2 || strength <= 0.0 {
        return 0.0;
    }
    SCRATCH.with(|scratch| {
        let Scratch { marks, weights, terms } = &mut *scratch.borrow_mut();
        let largest = (0..k).map(&key).max().unwrap_or(0);
        if marks.len() <= largest {
            marks.resize(largest + 1, 0);
        }
        weights.clear();
        weights.push(0.0);
        for a in 0..k {
            marks[key(a)] = u32::try_from(a + 1).expect("a neighbour list shorter than 2^32");
            weights.push(weight_of(a));
        }
        let marks_read: &[u32] = marks;
        let mut numerator = 0.0;
        terms.clear();
        terms.resize(k + 1, 0.0);
        for a in 0..k {
            // The term of every mark for this j: terms[b] = (w_ij + w_ih)/2 for the
            // member h at position b − 1 of i's list, +0.0 for a non-member (mark 0) and
            // for j itself (mark a + 1: h ≠ j), so each lookup adds its own term (+0.0
            // leaves the non-negative sum unchanged to the bit) with no branch.
            let w_ij = weights[a + 1];
            for (term, &w_ih) in terms[1..].iter_mut().zip(&weights[1..]) {
                *term = 0.5 * (w_ij + w_ih);
            }
            terms[a + 1] = 0.0;
            let terms: &[f64] = terms;
            for h_key in members_of(a) {
                let mark = marks_read.get(h_key).copied().unwrap_or(0) as usize;
                numerator += terms[mark];
            }
        }
        for a in 0..k {
            marks[key(a)] = 0;
        }
        numerator / (strength * (k as f64 - 1.0))
    })
}

/// The same coefficient by merging the two sorted lists for every j: the textbook
/// algorithm, kept as the reference both marked variants are tested against
/// (`tests/integration/safety/clustering.rs`, bit for bit).
pub fn barrat_clustering_merge<'l>(
    own: &[Neighbor],
    list_of: impl Fn(usize) -> &'l [Neighbor],
    strength: f64,
    weight: impl Fn(f64) -> f64,
) -> f64 {
    let k = own.len();
    if k < 2 || strength <= 0.0 {
        return 0.0;
    }
    let mut numerator = 0.0;
    for nb_j in own {
        let w_ij = weight(nb_j.distance_squared);
        let theirs = list_of(nb_j.index);
        let (mut a, mut b) = (0, 0);
        while a < own.len() && b < theirs.len() {
            let (h_own, h_theirs) = (own[a].index, theirs[b].index);
            if h_own < h_theirs {
                a += 1;
            } else if h_theirs < h_own {
                b += 1;
            } else {
                if h_own != nb_j.index {
                    numerator += 0.5 * (w_ij + weight(own[a].distance_squared));
                }
                a += 1;
                b += 1;
            }
        }
    }
    numerator / (strength * (k as f64 - 1.0))
}
