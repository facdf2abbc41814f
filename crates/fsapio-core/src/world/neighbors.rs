//! Neighbour search: `N_i = { j ≠ i : |p_i − p_j| ≤ R }`, optionally capped to the
//! `max_neighbors` nearest.
//!
//! # Algorithm
//! A uniform grid whose cell edge is R(1 + 10⁻⁶): drones are sorted by cell and
//! every drone scans the 27 cells around its own, so a query costs O(k) for k
//! drones in reach and the whole search O(N log N + N k) instead of O(N²). The
//! 10⁻⁶ margin makes a pair at exactly R always land in adjacent cells despite
//! rounding in `p / cell`. Small swarms (N ≤ 64) and formations whose coordinates
//! exceed 10⁹ cells (where that guarantee fails) use the brute-force scan; both
//! paths apply the same test and give identical lists.
//!
//! # The membership test
//! `j ∈ N_i` iff `d²_ij ≤ R²` and `d²_ij` is finite (a pair whose squared distance
//! overflows f64 is never a neighbour). The test is symmetric, so without a cap
//! `j ∈ N_i ⇔ i ∈ N_j`.
//!
//! # The cap
//! With `max_neighbors = Some(k)` each drone keeps the k nearest members of N_i,
//! ordered by `(d², index)` so ties go to the lower index. The capped relation is
//! no longer symmetric (i may keep j while j drops i), like the topological
//! interaction of ORCA and SwarmLab.
//!
//! # The bound on their size
//! Without a cap a swarm packed closer than R holds N(N − 1) entries: 20 000 drones
//! in a 100 m box, 4·10⁸ entries, 18 GB at the build's peak (44 bytes an entry: the
//! candidate, the stored neighbour, its slot and its distance), an allocation that aborts the
//! process. [`NeighborLists::rebuild_within`] refuses such a build *before allocating*:
//! from the occupied grid cells it bounds the entries from above (each drone's
//! candidates in the 27 cells around it, at most the cap), in O(cells); only when that
//! bound passes the limit does it count them exactly (the distance tests of the build,
//! nothing stored) and, when the count passes too, return it. Under the limit the
//! lists are exactly those of [`NeighborLists::rebuild`].

mod grid;
mod segments;

use crate::math::Vector;
use crate::parallel::Parallelism;
use grid::{CellKey, Grid, CELL_MARGIN, GRID_MAX_CELLS};
use rayon::prelude::*;
use segments::{is_neighbor, slot, Candidate, Segments};

/// Below this many drones the brute-force scan is used.
const BRUTE_FORCE_MAX: usize = 64;

/// One neighbour j of a drone i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbor {
    /// Index j of the neighbour.
    pub index: usize,
    /// Squared distance d²_ij in m².
    pub distance_squared: f64,
}

/// Neighbour lists of every drone; each drone's list is sorted by neighbour index.
///
/// # Layout
/// The lists are stored back to back in the order they were built — cell by cell for
/// the grid — and a drone's place in that order is its *slot*. Spatially close drones
/// thus have their lists close in memory, and [`Self::locality_order`] gives that
/// order: a per-drone pass that follows it finds its data in cache, where index order
/// jumps across the whole array for a swarm whose indices are not spatially sorted
/// (profile: the uncached reads made a 100 000-drone crossing step cost ~1.5× a 1 000-
/// drone one per drone). Every entry also carries its neighbour's slot, so the
/// clustering, which reads the list of every neighbour, walks from list to list without
/// leaving that order, and its distance `d_ij = √d²_ij` (m, the correctly rounded
/// root: [`Self::stored_distances`]), taken once per build for every consumer of the
/// pair (the indicators, the clustering weights, the potential field, the contact
/// metrics) instead of once by each. Two lists compare equal when every drone has the
/// same neighbours, whatever the layout.
///
/// Slots and the indices in the candidate buffers are `u32`: a swarm of more than
/// 2³² drones (terabytes of state) is out of scope.
#[derive(Debug, Clone, Default)]
pub struct NeighborLists {
    /// `offsets[s]..offsets[s + 1]`: the entries of the drone in slot s.
    offsets: Vec<usize>,
    entries: Vec<Neighbor>,
    /// `distances[e]`: `entries[e].distance_squared.sqrt()`, m.
    distances: Vec<f64>,
    /// `slots[e]`: the slot of `entries[e].index`.
    slots: Vec<u32>,
    /// `order[s]`: the drone in slot s.
    order: Vec<usize>,
    /// `slot_of[i]`: the slot of drone i.
    slot_of: Vec<u32>,
    /// The radius the lists were built for, m (0 before a build).
    radius: f64,
    /// True when every list holds every drone within `radius` (no cap cut one).
    complete: bool,
    buffers: BuildBuffers,
}

impl PartialEq for NeighborLists {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && (0..self.len()).all(|i| self.of(i) == other.of(i))
    }
}

/// The build's working memory, kept by [`NeighborLists::rebuild`] so that once the
/// lists of a simulation have reached their size a step allocates nothing here. Not
/// part of the lists' value: a clone starts empty.
#[derive(Debug, Default)]
struct BuildBuffers {
    keyed: Vec<(CellKey, usize)>,
    sorted: Vec<Vector>,
    cells: Vec<(CellKey, usize, usize)>,
    parts: Vec<Segments>,
}

impl Clone for BuildBuffers {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl NeighborLists {
    /// Builds the lists with the grid (or brute force for small or far-flung swarms).
    ///
    /// `radius` must be finite and > 0 (checked by callers); `max_neighbors`, if
    /// given, must be ≥ 1.
    pub fn build(positions: &[Vector], radius: f64, max_neighbors: Option<usize>) -> Self {
        let mut lists = Self::default();
        lists.rebuild(positions, radius, max_neighbors);
        lists
    }

    /// [`Self::build`] in place, reusing this value's memory (the simulator's lists,
    /// rebuilt every step). The lists are the same as a fresh build's.
    pub fn rebuild(&mut self, positions: &[Vector], radius: f64, max_neighbors: Option<usize>) {
        // Without a limit the build never refuses.
        let _ = self.rebuild_within(positions, radius, max_neighbors, None);
    }

    /// [`Self::rebuild`], refused before anything is allocated when the lists would
    /// hold more than `limit` entries in all (Σᵢ |Nᵢ|, capped lists counted capped; see
    /// the module docs): `Err(entries)`, the exact total, and the lists are left empty.
    /// `None` never refuses (and counts nothing).
    pub fn rebuild_within(
        &mut self,
        positions: &[Vector],
        radius: f64,
        max_neighbors: Option<usize>,
        limit: Option<usize>,
    ) -> Result<(), u64> {
        let n = positions.len();
        slot(n); // every index and slot below fits in u32
        let cell = radius * (1.0 + CELL_MARGIN);
        let extent = positions.iter().map(|p| p.amax()).fold(0.0, f64::max);
        let cells = extent / cell;
        let mut buffers = std::mem::take(&mut self.buffers);
        if n <= BRUTE_FORCE_MAX || cells.is_nan() || cells >= GRID_MAX_CELLS {
            if let Some(limit) = limit {
                let each = max_neighbors.unwrap_or(usize::MAX).min(n.saturating_sub(1));
                if n.saturating_mul(each) > limit {
                    let entries = brute_force_entries(positions, radius, max_neighbors);
                    if entries > limit as u64 {
                        self.clear();
                        self.buffers = buffers;
                        return Err(entries);
                    }
                }
            }
            self.brute_force_into(positions, radius, max_neighbors, &mut buffers.parts);
            self.buffers = buffers;
            return Ok(());
        }
        let par = Parallelism::of_swarm(n);
        let BuildBuffers { keyed, sorted, cells, parts } = &mut buffers;
        Grid::sort(positions, cell, keyed, &mut self.order, sorted, cells, par);
        let grid = Grid { order: &self.order, sorted, cells };
        if let Some(limit) = limit {
            if grid.entry_bound(max_neighbors) > limit as u64 {
                let entries = grid.entries(radius, max_neighbors);
                if entries > limit as u64 {
                    self.clear();
                    self.buffers = buffers;
                    return Err(entries);
                }
            }
        }
        // Chunks of cells, in parallel: each drone's list depends on nothing else, so the
        // concatenated lists are the same for any number of chunks and threads.
        let chunk = match par {
            Parallelism::Rayon => cells.len().div_ceil(4 * rayon::current_num_threads()).max(1),
            Parallelism::Serial => cells.len().max(1),
        };
        let used = cells.len().div_ceil(chunk).max(1);
        if parts.len() < used {
            parts.resize_with(used, Segments::default);
        }
        par.for_each(cells.par_chunks(chunk).zip(&mut parts[..used]), |(cells, part)| {
            grid.query_cells(cells, radius, max_neighbors, part)
        });
        self.concatenate(&parts[..used], radius);
        self.buffers = buffers;
        Ok(())
    }

    /// True when these lists hold, for every drone, every other drone within `range`
    /// (m): built for a radius of at least `range` and not cut by a cap. A consumer that
    /// needs the pairs within `range` then reads them here, keeping the entries with
    /// `distance_squared ≤ range²` — the membership test of a build within `range`, so
    /// it sees the same neighbours in the same order as in lists of its own.
    pub fn complete_within(&self, range: f64) -> bool {
        self.complete && self.radius >= range
    }

    /// The lists within `radius` capped to `max_neighbors`, into `out` (its memory
    /// reused), from these lists, which must be [`Self::complete_within`] `radius`:
    /// every drone has the neighbours a build of the same positions with `radius` and
    /// `max_neighbors` gives (the same test, the same cap, each list sorted by index),
    /// stored in this value's order. Serial or parallel by [`Parallelism::of_swarm`],
    /// with the same lists.
    pub fn restrict_into(&self, radius: f64, max_neighbors: Option<usize>, out: &mut NeighborLists) {
        debug_assert!(self.complete_within(radius), "restricted from complete lists");
        let n = self.len();
        let radius_squared = radius * radius;
        let par = Parallelism::of_swarm(n);
        let chunk = match par {
            Parallelism::Rayon => n.div_ceil(4 * rayon::current_num_threads()).max(1),
            Parallelism::Serial => n.max(1),
        };
        let used = n.div_ceil(chunk).max(1);
        let mut parts = std::mem::take(&mut out.buffers.parts);
        if parts.len() < used {
            parts.resize_with(used, Segments::default);
        }
        par.for_each(parts[..used].par_iter_mut().enumerate(), |(c, part)| {
            part.clear();
            let mut list = std::mem::take(&mut part.list);
            for s in c * chunk..((c + 1) * chunk).min(n) {
                let (entries, slots) = self.stored(s);
                list.clear();
                list.extend(
                    entries.iter().zip(slots).filter(|(nb, _)| nb.distance_squared <= radius_squared).map(
                        |(nb, &slot)| Candidate {
                            index: nb.index as u32,
                            slot,
                            distance_squared: nb.distance_squared,
                        },
                    ),
                );
                part.push(&mut list, max_neighbors);
            }
            part.list = list;
        });
        out.order.clone_from(&self.order);
        out.concatenate(&parts[..used], radius);
        out.buffers.parts = parts;
    }

    /// No drones (the state of refused lists).
    fn clear(&mut self) {
        self.radius = 0.0;
        self.complete = false;
        self.offsets.clear();
        self.offsets.push(0);
        self.entries.clear();
        self.distances.clear();
        self.slots.clear();
        self.order.clear();
        self.slot_of.clear();
    }

    /// Concatenates the segments, built within `radius` in the slot order `self.order`
    /// (see the type's layout).
    fn concatenate(&mut self, parts: &[Segments], radius: f64) {
        let n = self.order.len();
        self.radius = radius;
        self.complete = !parts.iter().any(|part| part.truncated);
        self.entries.clear();
        self.distances.clear();
        self.slots.clear();
        self.offsets.clear();
        self.offsets.push(0);
        for part in parts {
            let base = self.entries.len();
            self.entries.extend(
                part.entries
                    .iter()
                    .map(|c| Neighbor { index: c.index as usize, distance_squared: c.distance_squared }),
            );
            self.slots.extend(part.entries.iter().map(|c| c.slot));
            self.offsets.extend(part.ends.iter().map(|&end| base + end));
        }
        debug_assert_eq!(self.offsets.len(), n + 1);
        // The roots, in chunks (in parallel for a big swarm): each entry's on its own.
        self.distances.resize(self.entries.len(), 0.0);
        let chunk = 4096;
        let root = |(d, e): (&mut [f64], &[Neighbor])| {
            for (d, nb) in d.iter_mut().zip(e) {
                *d = nb.distance_squared.sqrt();
            }
        };
        Parallelism::of_swarm(n)
            .for_each(self.distances.par_chunks_mut(chunk).zip(self.entries.par_chunks(chunk)), root);
        self.slot_of.resize(n, 0);
        for (s, &i) in self.order.iter().enumerate() {
            self.slot_of[i] = slot(s);
        }
    }

    /// The O(N²) reference: every pair is tested. Same lists as [`Self::build`].
    pub fn brute_force(positions: &[Vector], radius: f64, max_neighbors: Option<usize>) -> Self {
        let mut lists = Self::default();
        lists.brute_force_into(positions, radius, max_neighbors, &mut Vec::new());
        lists
    }

    fn brute_force_into(
        &mut self,
        positions: &[Vector],
        radius: f64,
        max_neighbors: Option<usize>,
        parts: &mut Vec<Segments>,
    ) {
        slot(positions.len()); // every index below fits in u32
        if parts.is_empty() {
            parts.push(Segments::default());
        }
        let part = &mut parts[0];
        part.clear();
        let mut list = std::mem::take(&mut part.list);
        for i in 0..positions.len() {
            list.clear();
            for j in 0..positions.len() {
                let d2 = (positions[j] - positions[i]).norm_squared();
                if is_neighbor(i, j, d2, radius * radius) {
                    list.push(Candidate { index: j as u32, slot: j as u32, distance_squared: d2 });
                }
            }
            part.push(&mut list, max_neighbors);
        }
        part.list = list;
        self.order.clear();
        self.order.extend(0..positions.len());
        self.concatenate(&parts[..1], radius);
    }

    /// Number of drones.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// True when there are no drones.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The neighbours of drone `i`, sorted by index.
    #[inline]
    pub fn of(&self, i: usize) -> &[Neighbor] {
        self.stored(self.slot_of[i] as usize).0
    }

    /// The slot of drone `i` (its place in [`Self::locality_order`]).
    pub fn slot(&self, i: usize) -> usize {
        self.slot_of[i] as usize
    }

    /// The list stored in slot `s` and the slots of its members.
    #[inline]
    pub fn stored(&self, s: usize) -> (&[Neighbor], &[u32]) {
        let range = self.offsets[s]..self.offsets[s + 1];
        (&self.entries[range.clone()], &self.slots[range])
    }

    /// The distances (m) of the list stored in slot `s`, entry by entry: `√d²`.
    #[inline]
    pub fn stored_distances(&self, s: usize) -> &[f64] {
        &self.distances[self.offsets[s]..self.offsets[s + 1]]
    }

    /// The distances (m) of drone `i`'s neighbours, in the order of [`Self::of`]: `√d²`.
    #[inline]
    pub fn distances_of(&self, i: usize) -> &[f64] {
        self.stored_distances(self.slot_of[i] as usize)
    }

    /// Every drone once, in the order the lists are stored: cell by cell for the grid
    /// (spatially close drones close together), index order for brute force. Per-drone
    /// work whose results do not depend on the visiting order should follow it.
    pub fn locality_order(&self) -> &[usize] {
        &self.order
    }

    /// Every stored entry, list after list in slot order: entry e is the
    /// (e − start)-th neighbour of the drone whose [`Self::entry_range`] holds e.
    pub fn entries(&self) -> &[Neighbor] {
        &self.entries
    }

    /// Where drone `i`'s list is stored in [`Self::entries`].
    pub fn entry_range(&self, i: usize) -> std::ops::Range<usize> {
        let s = self.slot_of[i] as usize;
        self.offsets[s]..self.offsets[s + 1]
    }

    /// `out[e]` ← the drone whose list holds entry e (its memory reused).
    pub fn owners_into(&self, out: &mut Vec<u32>) {
        out.clear();
        out.resize(self.entries.len(), 0);
        for (s, &i) in self.order.iter().enumerate() {
            out[self.offsets[s]..self.offsets[s + 1]].fill(i as u32);
        }
    }

    /// Lists of another layout of the same drones, into `out` (its memory reused): the
    /// same order, each drone i's list holding, for every entry e of its list here for
    /// which `keep(i, e)` gives a squared distance, the neighbour `base + e` at that
    /// distance (docs/method.md §7: the lists of what each drone perceives, whose
    /// members are its beliefs about its neighbours, stored after the N drones). The
    /// slots of the new entries are their drones' slots here; the lists are not
    /// complete within any radius (a belief list is read by its own drone only).
    pub fn mapped_into(
        &self,
        out: &mut NeighborLists,
        base: usize,
        keep: impl Fn(usize, usize) -> Option<f64>,
    ) {
        out.order.clone_from(&self.order);
        out.slot_of.clone_from(&self.slot_of);
        out.offsets.clear();
        out.offsets.push(0);
        out.entries.clear();
        out.distances.clear();
        out.slots.clear();
        for (s, &i) in self.order.iter().enumerate() {
            for e in self.offsets[s]..self.offsets[s + 1] {
                if let Some(distance_squared) = keep(i, e) {
                    out.entries.push(Neighbor { index: base + e, distance_squared });
                    out.distances.push(distance_squared.sqrt());
                    out.slots.push(self.slots[e]);
                }
            }
            out.offsets.push(out.entries.len());
        }
        out.radius = 0.0;
        out.complete = false;
    }

    /// True when `j` is in drone `i`'s (possibly capped) list. O(log k).
    pub fn contains(&self, i: usize, j: usize) -> bool {
        self.of(i).binary_search_by_key(&j, |nb| nb.index).is_ok()
    }
}

/// Σᵢ |Nᵢ| by testing every pair (each list counted at most `max_neighbors`).
fn brute_force_entries(positions: &[Vector], radius: f64, max_neighbors: Option<usize>) -> u64 {
    let cap = max_neighbors.unwrap_or(usize::MAX);
    let count = |i: usize| {
        let p = positions[i];
        let members = (0..positions.len())
            .filter(|&j| is_neighbor(i, j, (positions[j] - p).norm_squared(), radius * radius))
            .count();
        members.min(cap) as u64
    };
    (0..positions.len()).into_par_iter().map(count).sum()
}

#[cfg(test)]
mod tests;
