//! Contacts and their entries (docs/method.md §6): which pairs are in collision or in conflict
//! at one step, and which of them entered it — the events the run metrics count
//! (`collisions`, `conflicts`, in [`crate::metrics::run`]) and the recorded-run
//! functions of [`crate::metrics::proximity`] list. Both go through this module, so a
//! figure marks by construction the events the metrics count.
//!
//! A pair is a drone pair (i, j), keyed `(i, j)` with i < j, or a drone i and the
//! obstacle k, keyed `(i, N + k)`; one sorted set holds both kinds. With r the drones'
//! body radii (m), d_ij the separation and c_ik the signed clearance (m):
//!
//! - collision: d_ij < r_i + r_j, or c_ik < r_i;
//! - conflict: d_ij < `conflict_distance`, or c_ik < `obstacle_conflict_distance`;
//! - an *entry* at step t: the pair is in at t and was not at the step before (a rising
//!   edge); at the first step seen every pair already in enters.
//!
//! The tests are strict: a pair at exactly the threshold is not in.

use crate::math::Vector;
use crate::parallel::Parallelism;
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use rayon::prelude::*;
use std::ops::Range;

/// A pair's key: `(i, j)`, i < j, for drones; `(i, N + k)` for drone i and obstacle k.
pub type PairKey = (usize, usize);

/// A pair in contact at one step: its key and its separation or clearance, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The pair (see [`PairKey`]).
    pub pair: PairKey,
    /// Drone–drone separation or drone–obstacle signed clearance, m.
    pub distance: f64,
}

/// The thresholds that put a pair in collision or conflict (see the module docs).
#[derive(Debug, Clone, Copy)]
pub struct ContactRule<'a> {
    /// Body radius of every drone, m (one per drone).
    pub radii: &'a [f64],
    /// Drone–drone conflict distance, m.
    pub conflict_distance: f64,
    /// Drone–obstacle conflict clearance, m.
    pub obstacle_conflict_distance: f64,
}

impl ContactRule<'_> {
    /// `(collision, conflict)` of drones i and j at separation `d` (m).
    pub fn drones(&self, i: usize, j: usize, d: f64) -> (bool, bool) {
        (d < self.radii[i] + self.radii[j], d < self.conflict_distance)
    }

    /// `(collision, conflict)` of drone i at signed clearance `c` (m) from an obstacle.
    pub fn obstacle(&self, i: usize, c: f64) -> (bool, bool) {
        (c < self.radii[i], c < self.obstacle_conflict_distance)
    }

    /// The largest separation at which a drone pair can be in contact, m:
    /// max(`conflict_distance`, 2 max r).
    pub fn drone_reach(&self) -> f64 {
        let largest = self.radii.iter().copied().fold(0.0, f64::max);
        self.conflict_distance.max(2.0 * largest)
    }

    /// The largest clearance at which a drone and an obstacle can be in contact, m:
    /// max(`obstacle_conflict_distance`, max r).
    pub fn obstacle_reach(&self) -> f64 {
        let largest = self.radii.iter().copied().fold(0.0, f64::max);
        self.obstacle_conflict_distance.max(largest)
    }
}

/// The contacts of one step, over some drones: the pairs in collision and in conflict
/// (unsorted, a drone pair possibly twice) and the smallest separation and clearance
/// seen.
#[derive(Debug, Clone, Default)]
struct ScanPart {
    min_separation: f64,
    min_clearance: f64,
    collisions: Vec<Contact>,
    conflicts: Vec<Contact>,
    geometry: Geometry,
}

/// The horizontal and vertical geometry of a step's drone pairs (docs/method.md §7):
/// the pairs over each other (horizontal distance below r_i + r_j, whatever their
/// altitudes), the least horizontal distance, and the least vertical distance among the
/// pairs over each other.
#[derive(Debug, Clone, Default)]
pub struct Geometry {
    /// Pairs whose horizontal distance is below r_i + r_j (distance: the horizontal one).
    pub overlapping: Vec<Contact>,
    /// Least horizontal distance of a pair, m (inf if none).
    pub min_horizontal: f64,
    /// Least vertical distance of a pair in `overlapping`, m (inf if none).
    pub min_vertical: f64,
}

impl Geometry {
    fn clear(&mut self) {
        self.overlapping.clear();
        self.min_horizontal = f64::INFINITY;
        self.min_vertical = f64::INFINITY;
    }
}

impl ScanPart {
    /// Scans the drones in `slots` of the neighbour lists (their storage order, which
    /// keeps the lists' reads in cache; the results do not depend on the order): every
    /// stored neighbour, and every obstacle within `obstacle_range` (m). A neighbour at
    /// `reach` ([`ContactRule::drone_reach`]) or beyond is in no contact and is not
    /// tested (most neighbours within the perception radius are: their radii stay
    /// unread). Replaces what the part held (its buffers are reused).
    fn scan(&mut self, step: &StepGeometry<'_>, slots: Range<usize>, rule: &ContactRule<'_>, reach: f64) {
        let n = step.positions.len();
        self.min_separation = f64::INFINITY;
        self.min_clearance = f64::INFINITY;
        self.collisions.clear();
        self.conflicts.clear();
        self.geometry.clear();
        let order = step.neighbors.locality_order();
        // A pair can be over another only within the reach (≥ r_i + r_j): beyond
        // √(1 + 10⁻⁹) reach its horizontal distance is not rooted. The least horizontal
        // distance is the root of the least square (the root is monotone).
        let near_squared = reach * reach * (1.0 + 1e-9);
        let mut min_horizontal_squared = f64::INFINITY;
        for s in slots {
            let i = order[s];
            let p = step.positions[i];
            let (neighbours, distances) = (step.neighbors.stored(s).0, step.neighbors.stored_distances(s));
            for (nb, &d) in neighbours.iter().zip(distances) {
                self.min_separation = self.min_separation.min(d);
                let delta = step.positions[nb.index] - p;
                let horizontal_squared = delta.x * delta.x + delta.y * delta.y;
                min_horizontal_squared = min_horizontal_squared.min(horizontal_squared);
                if horizontal_squared <= near_squared {
                    let horizontal = horizontal_squared.sqrt();
                    if horizontal < rule.radii[i] + rule.radii[nb.index] {
                        let pair = (i.min(nb.index), i.max(nb.index));
                        self.geometry.overlapping.push(Contact { pair, distance: horizontal });
                        self.geometry.min_vertical = self.geometry.min_vertical.min(delta.z.abs());
                    }
                }
                if d >= reach {
                    continue;
                }
                let (collision, conflict) = rule.drones(i, nb.index, d);
                let contact = Contact { pair: (i.min(nb.index), i.max(nb.index)), distance: d };
                if collision {
                    self.collisions.push(contact);
                }
                if conflict {
                    self.conflicts.push(contact);
                }
            }
            step.obstacles.for_each_within(&step.positions[i], step.obstacle_range, |k, proximity| {
                let c = proximity.clearance;
                self.min_clearance = self.min_clearance.min(c);
                let (collision, conflict) = rule.obstacle(i, c);
                let contact = Contact { pair: (i, n + k), distance: c };
                if collision {
                    self.collisions.push(contact);
                }
                if conflict {
                    self.conflicts.push(contact);
                }
            });
        }
        self.geometry.min_horizontal = min_horizontal_squared.sqrt();
    }
}

/// What a step's contacts are found in: the drones' positions (m), their neighbour
/// lists (the drone pairs looked at), the obstacles, and the clearance (m) up to which
/// obstacles are looked at.
#[derive(Debug, Clone, Copy)]
pub struct StepGeometry<'a> {
    /// Positions, m.
    pub positions: &'a [Vector],
    /// The drone pairs to test: every stored neighbour.
    pub neighbors: &'a NeighborLists,
    /// The obstacles.
    pub obstacles: &'a ObstacleField,
    /// Obstacles with a clearance up to this (m) are tested.
    pub obstacle_range: f64,
}

/// One step's contacts (see [`Self::scan`]), with reusable working memory.
#[derive(Debug, Clone, Default)]
pub struct StepContacts {
    parts: Vec<ScanPart>,
    /// Pairs in collision (unsorted, possibly repeated; [`PairSet::advance`] sorts them).
    pub collisions: Vec<Contact>,
    /// Pairs in conflict (the same).
    pub conflicts: Vec<Contact>,
    /// Smallest separation among the neighbours seen, m (inf if none).
    pub min_separation: f64,
    /// Smallest clearance among the obstacles seen, m (inf if none).
    pub min_clearance: f64,
    /// The step's horizontal and vertical pair geometry.
    pub geometry: Geometry,
}

impl StepContacts {
    /// Finds the step's contacts under `rule`. Big swarms
    /// ([`Parallelism::of_swarm`]) scan chunks of drones in parallel; the pair sets
    /// (once sorted) and minima are the same as the serial pass's.
    pub fn scan(&mut self, step: &StepGeometry<'_>, rule: &ContactRule<'_>) {
        let n = step.positions.len();
        let reach = rule.drone_reach();
        let parts = &mut self.parts;
        let par = Parallelism::of_swarm(n);
        let chunk = match par {
            Parallelism::Rayon => n.div_ceil(4 * rayon::current_num_threads()).max(1),
            Parallelism::Serial => n.max(1),
        };
        parts.resize_with(n.div_ceil(chunk).max(1), ScanPart::default);
        par.for_each(parts.par_iter_mut().enumerate(), |(c, part)| {
            part.scan(step, c * chunk..((c + 1) * chunk).min(n), rule, reach)
        });
        self.min_separation = f64::INFINITY;
        self.min_clearance = f64::INFINITY;
        self.collisions.clear();
        self.conflicts.clear();
        self.geometry.clear();
        for part in parts.iter() {
            self.min_separation = self.min_separation.min(part.min_separation);
            self.min_clearance = self.min_clearance.min(part.min_clearance);
            self.collisions.extend_from_slice(&part.collisions);
            self.conflicts.extend_from_slice(&part.conflicts);
            let geometry = &mut self.geometry;
            geometry.min_horizontal = geometry.min_horizontal.min(part.geometry.min_horizontal);
            geometry.min_vertical = geometry.min_vertical.min(part.geometry.min_vertical);
            geometry.overlapping.extend_from_slice(&part.geometry.overlapping);
        }
    }
}

/// The pairs in one state (collision, or conflict) at the last step seen, sorted by key.
#[derive(Debug, Clone, Default)]
pub struct PairSet {
    inside: Vec<Contact>,
}

impl PairSet {
    /// The pairs in at the last step, sorted by key.
    pub fn pairs(&self) -> &[Contact] {
        &self.inside
    }

    /// Moves to the next step: `current` holds its pairs (any order, a pair possibly
    /// repeated with the same distance); `entries` receives, sorted by key, those that
    /// were not in at the step before (the rising edges). `current` is sorted,
    /// deduplicated and becomes the set; the caller gets the old set's buffer back in
    /// `current` to refill.
    pub fn advance(&mut self, current: &mut Vec<Contact>, entries: &mut Vec<Contact>) {
        // A set: any sort gives the same sorted, deduplicated vector (a repeated pair
        // carries the same distance, |p_j − p_i| being symmetric). Big sets are sorted
        // and compared in parallel (the rule of [`Parallelism::of_swarm`], by pairs).
        Parallelism::of_swarm(current.len()).sort_unstable_by_key(current, |c| c.pair);
        current.dedup_by_key(|c| c.pair);
        let previous = &self.inside;
        let entered = |c: &Contact| previous.binary_search_by_key(&c.pair, |p| p.pair).is_err();
        entries.clear();
        match Parallelism::of_swarm(current.len()) {
            Parallelism::Rayon => entries.par_extend(current.par_iter().filter(|c| entered(c)).copied()),
            Parallelism::Serial => entries.extend(current.iter().filter(|c| entered(c)).copied()),
        }
        std::mem::swap(&mut self.inside, current);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_entered_twice_counts_twice() {
        let mut set = PairSet::default();
        let contact = |pair| Contact { pair, distance: 1.0 };
        // Pairs with a second member ≥ n = 10 are drone–obstacle pairs.
        let steps =
            [vec![(0, 1)], vec![(0, 1)], vec![], vec![(0, 1), (0, 1), (4, 12)], vec![(4, 12), (2, 3)]];
        let mut entries = Vec::new();
        let found: Vec<Vec<PairKey>> = steps
            .into_iter()
            .map(|pairs| {
                let mut now: Vec<Contact> = pairs.into_iter().map(contact).collect();
                set.advance(&mut now, &mut entries);
                entries.iter().map(|c| c.pair).collect()
            })
            .collect();
        assert_eq!(found, vec![vec![(0, 1)], vec![], vec![], vec![(0, 1), (4, 12)], vec![(2, 3)]]);
        let inside: Vec<PairKey> = set.pairs().iter().map(|c| c.pair).collect();
        assert_eq!(inside, vec![(2, 3), (4, 12)]);
    }

    #[test]
    fn the_rule_is_strict_and_adds_the_radii() {
        let radii = [1.0, 2.0];
        let rule = ContactRule { radii: &radii, conflict_distance: 15.0, obstacle_conflict_distance: 10.0 };
        assert_eq!(rule.drones(0, 1, 3.0), (false, true));
        assert_eq!(rule.drones(0, 1, 2.999), (true, true));
        assert_eq!(rule.drones(0, 1, 15.0), (false, false));
        assert_eq!(rule.obstacle(1, 2.0), (false, true));
        assert_eq!(rule.obstacle(1, -5.0), (true, true));
        assert_eq!(rule.obstacle(0, 10.0), (false, false));
        assert_eq!((rule.drone_reach(), rule.obstacle_reach()), (15.0, 10.0));
    }
}
