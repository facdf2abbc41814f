//! The pieces every neighbour-list build shares: the candidate neighbours, the
//! membership test, the cap, and the segments the lists are written into.

/// `s` as a stored slot (see the type's layout on the `u32` range); builders call it
/// once with N so that the casts of indices and slots below N are exact.
pub(super) fn slot(s: usize) -> u32 {
    u32::try_from(s).expect("fewer than 2^32 drones")
}

/// The membership test of the parent module's docs, on `d2 = |p_j − p_i|²`, without a branch.
pub(super) fn is_neighbor(i: usize, j: usize, d2: f64, radius_squared: f64) -> bool {
    (i != j) & d2.is_finite() & (d2 <= radius_squared)
}

/// A neighbour while the lists are built: its index, slot and squared distance.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Candidate {
    pub(super) index: u32,
    pub(super) slot: u32,
    pub(super) distance_squared: f64,
}

/// Applies the cap (nearest first, ties to the lower index), orders the kept
/// neighbours by index at the front and returns how many are kept.
pub(super) fn finish_slice(list: &mut [Candidate], max_neighbors: Option<usize>) -> usize {
    let mut kept = list.len();
    if let Some(k) = max_neighbors {
        if list.len() > k {
            // (d², index) as one integer: the bits of a non-negative finite f64 order
            // like its value (every d² here passed the is_finite test; a sum of squares
            // is never −0), so this is the order `(d2.total_cmp, index.cmp)` with one
            // comparison instead of two branches.
            // First by d² alone (one 64-bit comparison): that choice is the one by
            // (d², index) unless a candidate left out ties the k-th kept one, when the
            // selection is redone on the pair.
            list.select_nth_unstable_by_key(k - 1, |c| c.distance_squared.to_bits());
            let kth = list[k - 1].distance_squared.to_bits();
            if list[k..].iter().any(|c| c.distance_squared.to_bits() == kth) {
                let by_distance =
                    |c: &Candidate| (u128::from(c.distance_squared.to_bits()) << 32) | u128::from(c.index);
                list.select_nth_unstable_by_key(k - 1, by_distance);
            }
            kept = k;
        }
    }
    list[..kept].sort_unstable_by_key(|c| c.index);
    kept
}

/// Consecutive lists of some drones: list m ends at `ends[m]` in `entries`;
/// `truncated` when the cap cut one of them; `list` and `around` are the query's
/// working memory.
#[derive(Debug, Default)]
pub(super) struct Segments {
    pub(super) entries: Vec<Candidate>,
    pub(super) ends: Vec<usize>,
    pub(super) truncated: bool,
    pub(super) list: Vec<Candidate>,
    pub(super) around: Vec<(usize, usize)>,
}

impl Segments {
    pub(super) fn clear(&mut self) {
        self.entries.clear();
        self.ends.clear();
        self.truncated = false;
    }

    /// Appends the next drone's list: `list` capped and ordered (it is reordered).
    pub(super) fn push(&mut self, list: &mut [Candidate], max_neighbors: Option<usize>) {
        let kept = finish_slice(list, max_neighbors);
        self.truncated |= kept < list.len();
        self.entries.extend_from_slice(&list[..kept]);
        self.ends.push(self.entries.len());
    }
}
