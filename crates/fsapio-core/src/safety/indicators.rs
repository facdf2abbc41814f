//! The eight per-drone safety indicators of docs/method.md §1 (one snapshot).
//!
//! With `N_i = { j ≠ i : d_ij ≤ R }`, `d_ij = |p_i − p_j|` in metres and
//! `d̂ = max(d, MIN_DISTANCE)` (the distance floor):
//!
//! | # | name | formula | unit |
//! |---|------|---------|------|
//! | 1 | `approach_rate` | `max_j (v_i − v_j)·(p_j − p_i)/d_ij` | m/s |
//! | 2 | `potential_energy` | `Σ_j (1/d̂ − 1/R)^τ` | m^−τ |
//! | 3 | `repulsive_force` | `|Σ_{d<d0} k_r (1/d̂ − 1/d0)(1/d̂²) (p_i − p_j)/d|` | k_r·m⁻³ |
//! | 4 | `max_repulsive_force` | `max_{d<d0} k_r (1/d̂ − 1/d0)/d̂²` | k_r·m⁻³ |
//! | 5 | `degree` | `|N_i|` | – |
//! | 6 | `weighted_degree` | `s_i = Σ_j 1/d̂` | m⁻¹ |
//! | 7 | `strength` | `s_i / N` | m⁻¹ |
//! | 8 | `clustering` | Barrat, `w = 1/d̂` ([`crate::safety::clustering`]) | – |
//!
//! Every indicator is 0 for a drone with no neighbour. Larger means more dangerous.
//!
//! # Departures from the paper (docs/method.md §1)
//! * approach rate: the signed closing speed (> 0 closing, < 0 opening), not the
//!   paper's "acute angle" form, which makes receding drones look like approaching ones;
//! * repulsion: the sum is cut at d0 (beyond d0 the Khatib term changes sign);
//! * clustering: Barrat's normaliser `s_i (k_i − 1)` and numerator `w_ij + w_ih`.
//!
//! # Degenerate geometry
//! Distances below [`MIN_DISTANCE`] are floored in every `1/d`. The unit direction of
//! two coincident drones is taken as the zero vector: they add to the scalar
//! indicators (at the floor) but not to the direction of the repulsion sum nor to the
//! approach rate. The power in the potential energy is applied to
//! `max(0, 1/d̂ − 1/R)` so that a radius below the floor cannot produce NaN.
//!
//! # The neighbour cap
//! With `max_neighbors = k`, N_i is the k nearest members (see
//! [`crate::world::neighbors`]); then `degree ≤ k`, the sums (2, 3, 6, 7) and maxima (1, 4)
//! run over the kept neighbours only — they under-estimate the uncapped values in a
//! dense swarm, by design — and clustering counts a triangle (i, j, h) when h is in
//! both i's and j's capped lists.

use crate::error::{require_non_negative, require_positive, FsapioError, Result};
use crate::limits::{too_many_neighbors, MAX_NEIGHBOR_ENTRIES};
use crate::math::{Vector, COORDINATE_LIMIT, MIN_DISTANCE};
use crate::matrix::RowMajor;
use crate::parallel::Parallelism;
use crate::safety::closest_approach::{closest_approach_of_least, pair_closest_approach_squared, ColumnSet};
use crate::safety::clustering::{barrat_clustering, barrat_clustering_in_slot_weighted};
use crate::world::neighbors::NeighborLists;
use rayon::prelude::*;

/// The indicator names in column order (a public contract: `fsapio.INDICATOR_NAMES`).
pub const INDICATOR_NAMES: [&str; 8] = [
    "approach_rate",
    "potential_energy",
    "repulsive_force",
    "max_repulsive_force",
    "degree",
    "weighted_degree",
    "strength",
    "clustering",
];

/// The largest exponent τ of the potential energy accepted: each term `(1/d̂ − 1/R)^τ`
/// is at most `10^τ` (at the 0.1 m floor), so τ ≤ 100 keeps every potential — and its
/// square in the PCA's variances — finite (five coincident drones with τ = 2688
/// overflow to inf: `fuzz/seeds/indicators/regression_large_tau`). The paper uses
/// τ = 2 and states no bound.
pub const MAX_TAU: f64 = 100.0;

/// Parameters of the indicators, with the paper's values as defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndicatorParams {
    /// Perception radius R in m (default 300).
    pub perception_radius: f64,
    /// Exponent τ of the local potential energy (default 2).
    pub tau: f64,
    /// Repulsion coefficient k_r (default 15).
    pub k_r: f64,
    /// Repulsion range d0 in m (default 200).
    pub d0: f64,
    /// Keep only the nearest `max_neighbors` neighbours (default: no cap).
    pub max_neighbors: Option<usize>,
    /// The columns of an indicator row beyond these eight (`safety.columns`, default
    /// the closest-approach columns: [`crate::safety::closest_approach`]).
    pub columns: ColumnSet,
    /// T of the closest-approach columns, s (`safety.approach_horizon`, default 3 s, the
    /// danger label's T_c).
    pub approach_horizon: f64,
}

impl Default for IndicatorParams {
    fn default() -> Self {
        Self {
            perception_radius: 300.0,
            tau: 2.0,
            k_r: 15.0,
            d0: 200.0,
            max_neighbors: None,
            columns: ColumnSet::default(),
            approach_horizon: 3.0,
        }
    }
}

impl IndicatorParams {
    /// Checks every parameter: R, τ, T finite and > 0; τ ≤ [`MAX_TAU`]; d0 finite and >
    /// [`MIN_DISTANCE`]; k_r finite and ≥ 0; R, k_r, d0, T at most [`COORDINATE_LIMIT`];
    /// cap ≥ 1.
    ///
    /// d0 must exceed the 0.1 m distance floor: with d0 ≤ d̂ the Khatib factor
    /// `1/d̂ − 1/d0` of a pair inside the range is ≤ 0 (repulsion turned attraction), and
    /// for a subnormal d0 `1/d0` overflows (the case kept as
    /// `fuzz/seeds/indicators/regression_subnormal_d0`).
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [
            ("perception_radius", self.perception_radius),
            ("tau", self.tau),
            ("k_r", self.k_r),
            ("d0", self.d0),
            ("approach_horizon", self.approach_horizon),
        ] {
            crate::error::require_within_limit(name, value)?;
        }
        require_positive("perception_radius", self.perception_radius)?;
        require_positive("approach_horizon", self.approach_horizon)?;
        require_positive("tau", self.tau)?;
        if self.tau > MAX_TAU {
            return Err(FsapioError::OutOfRange {
                name: "tau",
                value: self.tau,
                requirement: "at most 100 (10^τ, the potential at the 0.1 m floor, must stay finite)",
            });
        }
        require_non_negative("k_r", self.k_r)?;
        crate::error::require_repulsion_range("d0", self.d0)?;
        if self.max_neighbors == Some(0) {
            return Err(FsapioError::Invalid {
                name: "max_neighbors",
                problem: "must be at least 1 (or None for no cap)".into(),
            });
        }
        Ok(())
    }
}

/// The indicators of one snapshot: one column per name, plus formation-level values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Indicators {
    /// Closing speed to the fastest-approaching neighbour, m/s.
    pub approach_rate: Vec<f64>,
    /// Local potential energy E_i.
    pub potential_energy: Vec<f64>,
    /// Magnitude of the summed repulsion within d0.
    pub repulsive_force: Vec<f64>,
    /// Largest single repulsion term within d0.
    pub max_repulsive_force: Vec<f64>,
    /// Number of neighbours k_i (as a float, for the indicator matrix).
    pub degree: Vec<f64>,
    /// s_i = Σ 1/d̂, m⁻¹.
    pub weighted_degree: Vec<f64>,
    /// s_i / N (the paper's "average strength"), m⁻¹.
    pub strength: Vec<f64>,
    /// Barrat weighted clustering.
    pub clustering: Vec<f64>,
    /// `max_i E_i` (0 for an empty swarm). Not a PCA column: constant across drones.
    pub max_potential_energy: f64,
    /// `mean_i c_i` (0 for an empty swarm). Not a PCA column: constant across drones.
    pub mean_clustering: f64,
}

impl Indicators {
    /// Number of drones.
    pub fn len(&self) -> usize {
        self.approach_rate.len()
    }

    /// True for an empty swarm.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column of indicator `k` (in [`INDICATOR_NAMES`] order).
    pub fn column(&self, k: usize) -> &[f64] {
        match k {
            0 => &self.approach_rate,
            1 => &self.potential_energy,
            2 => &self.repulsive_force,
            3 => &self.max_repulsive_force,
            4 => &self.degree,
            5 => &self.weighted_degree,
            6 => &self.strength,
            7 => &self.clustering,
            _ => panic!("indicator column {k} out of range 0..8"),
        }
    }

    /// The N×8 indicator matrix, rows = drones, columns in [`INDICATOR_NAMES`] order.
    pub fn matrix(&self) -> RowMajor {
        let n = self.len();
        let mut data = Vec::with_capacity(n * INDICATOR_NAMES.len());
        for i in 0..n {
            data.extend((0..INDICATOR_NAMES.len()).map(|k| self.column(k)[i]));
        }
        RowMajor { data, rows: n, cols: INDICATOR_NAMES.len() }
    }

    /// Fills the columns from rows computed in slot order (`rows[s]` is drone
    /// `order[s]`'s), reusing their memory. With `par` parallel the columns are filled
    /// one per task; the formation-level values are then reduced in index order.
    fn fill_from_ordered_rows(&mut self, order: &[usize], rows: &[([f64; 8], f64)], par: Parallelism) {
        let n = rows.len();
        let mut columns = [
            &mut self.approach_rate,
            &mut self.potential_energy,
            &mut self.repulsive_force,
            &mut self.max_repulsive_force,
            &mut self.degree,
            &mut self.weighted_degree,
            &mut self.strength,
            &mut self.clustering,
        ];
        let fill = |(k, column): (usize, &mut &mut Vec<f64>)| {
            column.resize(n, 0.0);
            for (&i, (row, _)) in order.iter().zip(rows) {
                column[i] = row[k];
            }
        };
        par.for_each(columns.par_iter_mut().enumerate(), fill);
        self.max_potential_energy = self.potential_energy.iter().copied().fold(0.0, f64::max);
        self.mean_clustering = if n > 0 { self.clustering.iter().sum::<f64>() / n as f64 } else { 0.0 };
    }
}

/// Working memory of [`indicators_into`], kept between snapshots by the simulator:
/// every drone's position and velocity in the neighbour lists' slot order (so that the
/// reads of every neighbour's state stay in cache: 6% of a 100 000-drone crossing
/// step, measured), and the rows in that order, each with its drone's
/// `closest_approach` column when the parameters ask for it (else 0: computed here,
/// where the neighbours' states are at hand, for [`crate::safety::rows`]).
#[derive(Debug, Clone, Default)]
pub struct IndicatorBuffers {
    states: Vec<(Vector, Vector)>,
    rows: Vec<([f64; 8], f64)>,
}

impl IndicatorBuffers {
    /// The eight indicators and the `closest_approach` column of the drone in slot `s`
    /// of the lists the last [`indicators_into`] read.
    pub(crate) fn ordered_row(&self, s: usize) -> &([f64; 8], f64) {
        &self.rows[s]
    }
}

/// Fails at the first coordinate of `vectors` that is non-finite or beyond
/// ±[`COORDINATE_LIMIT`].
pub(crate) fn require_bounded_vectors(name: &'static str, vectors: &[Vector]) -> Result<()> {
    for (row, v) in vectors.iter().enumerate() {
        if let Some(column) = v.iter().position(|x| !x.is_finite()) {
            return Err(FsapioError::NonFinite { name, row, column, value: v[column] });
        }
        if let Some(column) = v.iter().position(|x| x.abs() > COORDINATE_LIMIT) {
            return Err(FsapioError::TooLarge {
                name,
                row,
                column,
                value: v[column],
                limit: COORDINATE_LIMIT,
            });
        }
    }
    Ok(())
}

/// Computes the indicators of every drone. `positions` (m) and `velocities` (m/s)
/// must have the same length, be finite and within ±[`COORDINATE_LIMIT`].
pub fn compute_indicators(
    positions: &[Vector],
    velocities: &[Vector],
    params: &IndicatorParams,
) -> Result<Indicators> {
    params.validate()?;
    if velocities.len() != positions.len() {
        return Err(FsapioError::Shape {
            name: "velocities",
            found: format!("({}, 3)", velocities.len()),
            expected: format!("({}, 3) to match positions", positions.len()),
        });
    }
    require_bounded_vectors("positions", positions)?;
    require_bounded_vectors("velocities", velocities)?;
    let mut lists = NeighborLists::default();
    lists
        .rebuild_within(positions, params.perception_radius, params.max_neighbors, Some(MAX_NEIGHBOR_ENTRIES))
        .map_err(|entries| {
            too_many_neighbors(
                "perception_radius",
                positions.len(),
                params.perception_radius,
                entries,
                "give max_neighbors to keep only the k nearest (at most N·k entries), or a smaller perception_radius",
            )
        })?;
    Ok(indicators_from_neighbors(positions, velocities, &lists, params))
}

/// The indicators from precomputed neighbour lists (inputs already validated).
pub fn indicators_from_neighbors(
    positions: &[Vector],
    velocities: &[Vector],
    lists: &NeighborLists,
    params: &IndicatorParams,
) -> Indicators {
    let mut out = Indicators::default();
    let par = Parallelism::of_swarm(positions.len());
    indicators_into(positions, velocities, lists, params, &mut IndicatorBuffers::default(), &mut out, par);
    out
}

/// [`indicators_from_neighbors`] into `out`, reusing its memory and `buffers`'; the
/// rows are computed as `par` says (each on its own: the same values either way).
pub fn indicators_into(
    positions: &[Vector],
    velocities: &[Vector],
    lists: &NeighborLists,
    params: &IndicatorParams,
    buffers: &mut IndicatorBuffers,
    out: &mut Indicators,
    par: Parallelism,
) {
    let n = positions.len();
    // Each row depends only on its drone, so any visiting order gives the same rows;
    // the lists' slot order keeps the neighbours' states and lists in cache.
    let order = lists.locality_order();
    let IndicatorBuffers { states, rows } = buffers;
    states.clear();
    states.extend(order.iter().map(|&i| (positions[i], velocities[i])));
    let states: &[(Vector, Vector)] = states;
    let row = |s: usize| stored_row(states, lists, params, s, n);
    par.map_collect((0..n).into_par_iter(), row, rows);
    out.fill_from_ordered_rows(order, rows, par);
}

/// [`drone_row`] of the drone in slot `s`, its neighbours' states read from `states`
/// (slot order): the same arithmetic on the same values; and, when `params` asks for
/// the closest-approach columns, its `closest_approach` (as
/// [`crate::safety::closest_approach::closest_approach`], to the bit), else 0.
fn stored_row(
    states: &[(Vector, Vector)],
    lists: &NeighborLists,
    params: &IndicatorParams,
    s: usize,
    n_total: usize,
) -> ([f64; 8], f64) {
    let (neighbours, slots) = lists.stored(s);
    let approach = params.columns == ColumnSet::ClosestApproach;
    let radius = params.perception_radius;
    if neighbours.is_empty() {
        let column = if approach { closest_approach_of_least(f64::INFINITY, radius) } else { 0.0 };
        return ([0.0; 8], column);
    }
    let distances = lists.stored_distances(s);
    let (p, v) = states[s];
    let mut row = DroneRow::new(params);
    // The weights w_ij = 1/d̂ of the row, reused by the clustering (up to a list of
    // WEIGHTS_KEPT; a longer one has its weights recomputed, to the same bits).
    let mut weights = [0.0; WEIGHTS_KEPT];
    let mut least = f64::INFINITY;
    for (a, (&t, &d)) in slots.iter().zip(distances).enumerate() {
        let (q, w) = states[t as usize];
        let inverse = row.add_at(p - q, v - w, d);
        if let Some(kept) = weights.get_mut(a) {
            *kept = inverse;
        }
        if approach {
            least = least.min(pair_closest_approach_squared(&p, &v, &q, &w, params.approach_horizon));
        }
    }
    let clustering = if neighbours.len() <= WEIGHTS_KEPT {
        barrat_clustering_in_slot_weighted(lists, s, row.weighted_degree, |a| weights[a])
    } else {
        barrat_clustering_in_slot_weighted(lists, s, row.weighted_degree, |a| {
            1.0 / distances[a].max(MIN_DISTANCE)
        })
    };
    let column = if approach { closest_approach_of_least(least, radius) } else { 0.0 };
    (row.finish(clustering, n_total), column)
}

/// The longest list whose weights [`stored_row`] keeps on the stack for the clustering.
const WEIGHTS_KEPT: usize = 32;

/// The edge weight w = 1/d̂ from a squared distance.
pub fn weight(distance_squared: f64) -> f64 {
    1.0 / distance_squared.sqrt().max(MIN_DISTANCE)
}

/// The eight indicators of drone `i` (one row of [`Indicators::matrix`]); `n_total` is
/// the swarm size N used by `strength` (it may exceed `positions.len()` when the
/// positions are a local neighbourhood, as in the look-ahead of the optimisers).
pub fn drone_row(
    positions: &[Vector],
    velocities: &[Vector],
    lists: &NeighborLists,
    params: &IndicatorParams,
    i: usize,
    n_total: usize,
) -> [f64; 8] {
    let neighbours = lists.of(i);
    if neighbours.is_empty() {
        return [0.0; 8];
    }
    let mut row = DroneRow::new(params);
    for nb in neighbours {
        row.add(
            positions[i] - positions[nb.index],
            velocities[i] - velocities[nb.index],
            nb.distance_squared,
        );
    }
    let clustering = barrat_clustering(lists, i, row.weighted_degree, weight);
    row.finish(clustering, n_total)
}

/// The per-neighbour sums and maxima of one drone's row (every indicator but the
/// clustering), accumulated neighbour by neighbour so that the look-ahead of the
/// optimisers shares the arithmetic of [`drone_row`].
#[derive(Debug, Clone)]
pub struct DroneRow {
    tau: f64,
    k_r: f64,
    d0: f64,
    inverse_radius: f64,
    inverse_d0: f64,
    approach_rate: f64,
    potential_energy: f64,
    repulsion: Vector,
    max_repulsion: f64,
    degree: usize,
    /// s_i = Σ 1/d̂ so far, m⁻¹.
    pub weighted_degree: f64,
}

impl DroneRow {
    /// An empty row for the given parameters.
    pub fn new(params: &IndicatorParams) -> Self {
        Self {
            tau: params.tau,
            k_r: params.k_r,
            d0: params.d0,
            inverse_radius: 1.0 / params.perception_radius,
            inverse_d0: 1.0 / params.d0,
            approach_rate: f64::NEG_INFINITY,
            potential_energy: 0.0,
            repulsion: Vector::zeros(),
            max_repulsion: 0.0,
            degree: 0,
            weighted_degree: 0.0,
        }
    }

    /// Adds neighbour j: `offset = p_i − p_j`, `relative_velocity = v_i − v_j`,
    /// `distance_squared = |p_i − p_j|²`. Returns the edge weight w_ij = 1/max(d, 0.1 m)
    /// ([`weight`]), for a caller that sums the clustering numerator alongside.
    pub fn add(&mut self, offset: Vector, relative_velocity: Vector, distance_squared: f64) -> f64 {
        self.add_at(offset, relative_velocity, distance_squared.sqrt())
    }

    /// [`Self::add`] given the distance `d = √|p_i − p_j|²` (m) instead of its square
    /// (the neighbour lists carry it: [`NeighborLists::stored_distances`]).
    #[inline]
    pub fn add_at(&mut self, offset: Vector, relative_velocity: Vector, d: f64) -> f64 {
        let inverse = 1.0 / d.max(MIN_DISTANCE);
        // Unit vector from j to i; zero for coincident drones.
        let away = if d > 0.0 { offset / d } else { Vector::zeros() };
        self.approach_rate = self.approach_rate.max(relative_velocity.dot(&-away));
        let excess = (inverse - self.inverse_radius).max(0.0);
        // τ = 2 (the paper's) as a product: pow() costs ~10% of a step.
        self.potential_energy += if self.tau == 2.0 { excess * excess } else { excess.powf(self.tau) };
        if d < self.d0 {
            let magnitude = self.k_r * (inverse - self.inverse_d0) * inverse * inverse;
            self.repulsion += away * magnitude;
            self.max_repulsion = self.max_repulsion.max(magnitude);
        }
        self.weighted_degree += inverse;
        self.degree += 1;
        inverse
    }

    /// The eight indicators, given the clustering and the swarm size N.
    pub fn finish(&self, clustering: f64, n_total: usize) -> [f64; 8] {
        RowSums {
            approach_rate: self.approach_rate,
            potential_energy: self.potential_energy,
            repulsion: self.repulsion,
            max_repulsion: self.max_repulsion,
            degree: self.degree,
            weighted_degree: self.weighted_degree,
        }
        .finish(clustering, n_total)
    }
}

/// The sums and maxima of one drone's row over its neighbours, as [`DroneRow::add`]
/// accumulates them (also filled by the look-ahead's lanes).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowSums {
    pub(crate) approach_rate: f64,
    pub(crate) potential_energy: f64,
    pub(crate) repulsion: Vector,
    pub(crate) max_repulsion: f64,
    pub(crate) degree: usize,
    pub(crate) weighted_degree: f64,
}

impl RowSums {
    /// No neighbour yet.
    pub(crate) fn new() -> Self {
        Self {
            approach_rate: f64::NEG_INFINITY,
            potential_energy: 0.0,
            repulsion: Vector::zeros(),
            max_repulsion: 0.0,
            degree: 0,
            weighted_degree: 0.0,
        }
    }

    /// s_i = Σ 1/d̂ so far, m⁻¹.
    pub(crate) fn weighted_degree(&self) -> f64 {
        self.weighted_degree
    }

    /// The eight indicators (docs/method.md §1), given the clustering and the swarm size
    /// N; all 0 without a neighbour.
    pub(crate) fn finish(&self, clustering: f64, n_total: usize) -> [f64; 8] {
        if self.degree == 0 {
            return [0.0; 8];
        }
        [
            self.approach_rate,
            self.potential_energy,
            self.repulsion.norm(),
            self.max_repulsion,
            self.degree as f64,
            self.weighted_degree,
            self.weighted_degree / n_total as f64,
            clustering,
        ]
    }
}
