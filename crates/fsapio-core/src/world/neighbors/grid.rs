//! The uniform grid of the neighbour search (see the parent module's docs): drones
//! bucketed by cell, the 27 cells around each looked up in key order.

use super::segments::{is_neighbor, Candidate, Segments};
use crate::math::Vector;
use crate::parallel::Parallelism;
use rayon::prelude::*;

/// Relative enlargement of the grid cell over R (see the parent module's docs).
pub(super) const CELL_MARGIN: f64 = 1e-6;
/// Largest |coordinate| / cell for which the grid is exact.
pub(super) const GRID_MAX_CELLS: f64 = 1e9;

pub(super) type CellKey = [i64; 3];

/// The (x, y) offsets of the nine cell columns around a cell, in key order.
const COLUMN_OFFSETS: [(i64, i64); 9] =
    [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 0), (0, 1), (1, -1), (1, 0), (1, 1)];

/// Drones bucketed by grid cell: `order` holds the drone indices sorted by cell key
/// (the slot order of the lists), `sorted` their positions in that order (so a cell's
/// candidates are read from contiguous memory, not gathered from random drone
/// indices), `cells` each occupied cell's key and range in `order`, sorted by key.
pub(super) struct Grid<'b> {
    pub(super) order: &'b [usize],
    pub(super) sorted: &'b [Vector],
    pub(super) cells: &'b [(CellKey, usize, usize)],
}

impl Grid<'_> {
    /// Fills the grid's arrays for `positions` (the buffers are overwritten).
    pub(super) fn sort(
        positions: &[Vector],
        cell: f64,
        keyed: &mut Vec<(CellKey, usize)>,
        order: &mut Vec<usize>,
        sorted: &mut Vec<Vector>,
        cells: &mut Vec<(CellKey, usize, usize)>,
        par: Parallelism,
    ) {
        let inverse_cell = 1.0 / cell;
        keyed.clear();
        if order.len() == positions.len() {
            // Rebuilt lists: start from the previous order, which drones moving less than
            // a cell per step leave almost sorted (pdqsort then takes little more than a
            // pass: the sort was 5% of a 100 000-drone step).
            keyed.extend(order.iter().map(|&i| (cell_of(&positions[i], inverse_cell), i)));
        } else {
            keyed.extend(positions.iter().enumerate().map(|(i, p)| (cell_of(p, inverse_cell), i)));
        }
        // The (key, index) pairs are distinct, so every sort gives the same order.
        par.sort_unstable_by_key(keyed, |&pair| pair);
        cells.clear();
        let mut start = 0;
        while start < keyed.len() {
            let key = keyed[start].0;
            let mut end = start + 1;
            while end < keyed.len() && keyed[end].0 == key {
                end += 1;
            }
            cells.push((key, start, end));
            start = end;
        }
        order.clear();
        order.extend(keyed.iter().map(|&(_, i)| i));
        sorted.clear();
        sorted.extend(order.iter().map(|&i| positions[i]));
    }

    /// The range in `order` of the cells `[x, y, z − 1..=z + 1]`, if any is occupied.
    /// Keys sort lexicographically, so these three cells — and their drones — are
    /// contiguous (9 lookups per cell instead of 27; a planar swarm leaves two of every
    /// three empty). `cursor` is where the search starts: an index into `cells` at or
    /// before the first of them, moved forward to it. The caller visits cells in key
    /// order, so each of its nine cursors only ever moves forward — O(1) amortised per
    /// lookup instead of a binary search (which was 40% of the query at 100 000 drones).
    fn column_range(&self, [x, y, z]: CellKey, cursor: &mut usize) -> Option<(usize, usize)> {
        let (first, last) = ([x, y, z - 1], [x, y, z + 1]);
        while *cursor < self.cells.len() && self.cells[*cursor].0 < first {
            *cursor += 1;
        }
        let mut end = *cursor;
        while end < self.cells.len() && self.cells[end].0 <= last {
            end += 1;
        }
        (end > *cursor).then(|| (self.cells[*cursor].1, self.cells[end - 1].2))
    }

    /// The ranges in `order` of the occupied cells around `cell` (itself included),
    /// into `around`; `cursors` as for [`Self::column_range`].
    fn around(&self, [cx, cy, cz]: CellKey, cursors: &mut [usize; 9], around: &mut Vec<(usize, usize)>) {
        around.clear();
        for (cursor, (dx, dy)) in cursors.iter_mut().zip(COLUMN_OFFSETS) {
            let column = [cx + dx, cy + dy, cz];
            if *cursor == usize::MAX {
                *cursor = self.cells.partition_point(|(k, _, _)| *k < [column[0], column[1], cz - 1]);
            }
            around.extend(self.column_range(column, cursor));
        }
    }

    /// An upper bound of Σᵢ |Nᵢ| in O(cells): each drone's candidates (the drones of
    /// the 27 cells around its own, less itself), at most `max_neighbors`.
    pub(super) fn entry_bound(&self, max_neighbors: Option<usize>) -> u64 {
        let cap = max_neighbors.unwrap_or(usize::MAX);
        let (mut cursors, mut around) = ([usize::MAX; 9], Vec::new());
        let mut bound = 0u64;
        for &(key, start, end) in self.cells {
            self.around(key, &mut cursors, &mut around);
            let candidates: usize = around.iter().map(|&(a, b)| b - a).sum();
            let each = (candidates - 1).min(cap) as u64;
            bound = bound.saturating_add(each.saturating_mul((end - start) as u64));
        }
        bound
    }

    /// Σᵢ |Nᵢ| exactly (each list counted at most `max_neighbors`): the distance tests
    /// of [`Self::query_cells`], nothing stored. Cells in parallel.
    pub(super) fn entries(&self, radius: f64, max_neighbors: Option<usize>) -> u64 {
        let cap = max_neighbors.unwrap_or(usize::MAX);
        let radius_squared = radius * radius;
        let chunk = self.cells.len().div_ceil(4 * rayon::current_num_threads()).max(1);
        self.cells
            .par_chunks(chunk)
            .map(|cells| {
                let (mut cursors, mut around) = ([usize::MAX; 9], Vec::new());
                let mut total = 0u64;
                for &(key, start, end) in cells {
                    self.around(key, &mut cursors, &mut around);
                    for (&i, &p) in self.order[start..end].iter().zip(&self.sorted[start..end]) {
                        let mut members = 0usize;
                        for &(a, b) in &around {
                            for (&j, q) in self.order[a..b].iter().zip(&self.sorted[a..b]) {
                                members +=
                                    usize::from(is_neighbor(i, j, (q - p).norm_squared(), radius_squared));
                            }
                        }
                        total += members.min(cap) as u64;
                    }
                }
                total
            })
            .sum()
    }

    /// The lists of every drone in `cells`: the 27 cells around each cell are looked
    /// up once for all its drones. Candidates come in cell order, not index order;
    /// [`finish_slice`] orders them, so the lists do not depend on it. A candidate's
    /// place in `order` is its slot.
    pub(super) fn query_cells(
        &self,
        cells: &[(CellKey, usize, usize)],
        radius: f64,
        max_neighbors: Option<usize>,
        out: &mut Segments,
    ) {
        out.clear();
        // Locals, not fields of `out`, in the hot loop (the compiler reloads a field's
        // pointer after every store through `out`).
        let mut list = std::mem::take(&mut out.list);
        let mut around = std::mem::take(&mut out.around);
        let radius_squared = radius * radius;
        let mut cursors = [usize::MAX; 9];
        for &([cx, cy, cz], start, end) in cells {
            around.clear();
            for (cursor, (dx, dy)) in cursors.iter_mut().zip(COLUMN_OFFSETS) {
                let column = [cx + dx, cy + dy, cz];
                if *cursor == usize::MAX {
                    // First cell of this batch: start from a binary search.
                    *cursor = self.cells.partition_point(|(k, _, _)| *k < [column[0], column[1], cz - 1]);
                }
                around.extend(self.column_range(column, cursor));
            }
            // Every candidate is written and the length advances by the test's outcome:
            // no branch on it (in a dense swarm about half the candidates pass, so a
            // branch would mispredict at random).
            let candidates: usize = around.iter().map(|&(a, b)| b - a).sum();
            list.resize(candidates, Candidate::default());
            for (&i, &p) in self.order[start..end].iter().zip(&self.sorted[start..end]) {
                let mut len = 0;
                for &(a, b) in &around {
                    for (s, (&j, q)) in (a..b).zip(self.order[a..b].iter().zip(&self.sorted[a..b])) {
                        let d2 = (q - p).norm_squared();
                        list[len] = Candidate { index: j as u32, slot: s as u32, distance_squared: d2 };
                        len += usize::from(is_neighbor(i, j, d2, radius_squared));
                    }
                }
                out.push(&mut list[..len], max_neighbors);
            }
        }
        out.list = list;
        out.around = around;
    }
}

fn cell_of(p: &Vector, inverse_cell: f64) -> CellKey {
    // Coordinates are below GRID_MAX_CELLS cells here, so the casts are exact floors.
    [
        (p.x * inverse_cell).floor() as i64,
        (p.y * inverse_cell).floor() as i64,
        (p.z * inverse_cell).floor() as i64,
    ]
}
