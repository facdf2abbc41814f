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
//! the numerator as `w_ij + w_jk`; SPEC.md §1 fixes both to Barrat's definition.
//!
//! With a neighbour cap the relation may be asymmetric; "h ∈ N_j" then means h is in
//! j's capped list.

use crate::neighbors::{Neighbor, NeighborLists};

/// The clustering coefficient of drone `i`. `weight(d²)` maps a squared distance to
/// the edge weight (1/d with the distance floor); `strength` is s_i.
pub fn barrat_clustering(lists: &NeighborLists, i: usize, strength: f64, weight: impl Fn(f64) -> f64) -> f64 {
    barrat_clustering_of(lists.of(i), |j| lists.of(j), strength, weight)
}

/// [`barrat_clustering`] from drone i's own list and a way to get any neighbour j's
/// list (both sorted by index). Only the members of j's list that are also in i's are
/// read, so j's list may leave i out.
pub fn barrat_clustering_of<'l>(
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
        // Both lists are sorted by index: walk them together to find h ∈ N_i ∩ N_j.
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
