//! The swarm as its drones perceive it (docs/method.md §7): what the controllers see and
//! the safety assessment each drone computes when the information is imperfect
//! (`sense.*`, `comms.*`).
//!
//! # The perceived swarm
//! The controllers read per-drone slices ([`crate::control::controller::StepContext`]):
//! positions, velocities, targets, and each drone's neighbour list, whose members index
//! those slices. Under imperfect information the slices have N + E rows: first every
//! drone's estimate of itself, then, for every entry e of the true neighbour lists
//! (within R, capped as the indicators ask; E entries in all), the belief of that list's
//! drone about that neighbour ([`crate::world::perception::Perception::observe`]), and
//! drone i's list points at its beliefs (row N + e, at the perceived distance from its
//! own estimate; an unseen neighbour is left out). So a controller that reads
//! `positions[nb.index]` for a neighbour of i reads what i believes, with no change to
//! the controller; the targets' rows repeat the neighbours' true targets (the plans the
//! drones share), and `PerceivedSwarm::drone_of` gives the drone a row describes.
//!
//! # The perceived assessment
//! Each drone's indicator row is computed from its own beliefs: its own estimate and its
//! beliefs about its neighbours (the eight columns of docs/method.md §1 over them, the
//! obstacle columns at its own estimate, the closest-approach columns over the same
//! beliefs). Barrat's clustering needs to know which of its neighbours are neighbours
//! of each other: drone i decides that from its beliefs, h
//! neighbour of j when ‖p̃_j − p̃_h‖ ≤ R (uncapped, among i's perceived neighbours).
//! The row is scored in the frozen frame and zoned: those are the scores and zones the
//! controllers act on. The recorded scores and zones, the danger labels and every
//! metric stay those of the true state, so the assessment is scored as it would run on
//! a real drone (the `perceived_*` metrics of [`crate::metrics::perception`] compare the
//! two).

use crate::math::Vector;
use crate::parallel::Parallelism;
use crate::safety::indicators::{DroneRow, IndicatorParams};
use crate::safety::model::SafetyModel;
use crate::safety::rows::fill_row_tail;
use crate::safety::zones::{Zone, ZoneThresholds};
use crate::world::neighbors::NeighborLists;
use crate::world::obstacles::ObstacleField;
use crate::world::perception::{Belief, Perception};
use rayon::prelude::*;

/// The perceived swarm of one step (module docs), with its buffers.
#[derive(Debug, Clone, Default)]
pub(crate) struct PerceivedSwarm {
    /// N own estimates, then one belief per entry of the true lists, m.
    pub(crate) positions: Vec<Vector>,
    /// The same rows' velocities, m/s.
    pub(crate) velocities: Vec<Vector>,
    /// The same rows' targets (the drone's own, then each neighbour's), m.
    pub(crate) targets: Vec<Vector>,
    /// The same rows' target velocities, m/s.
    pub(crate) target_velocities: Vec<Vector>,
    /// The same rows' ages of information, s (0 for the own estimates).
    pub(crate) ages: Vec<f64>,
    /// The drone each row describes.
    pub(crate) drone_of: Vec<usize>,
    /// Each drone's perceived neighbours (members: rows N + e).
    pub(crate) lists: NeighborLists,
    /// The perceived indicator rows (N × M), their scores and zones.
    pub(crate) rows: Vec<f64>,
    pub(crate) scores: Vec<f64>,
    pub(crate) zones: Vec<Zone>,
    /// Entries of the true lists whose drone has no belief about that neighbour.
    pub(crate) unseen: usize,
    /// The least perceived separation of the step (own estimate to belief), m (∞ if none).
    pub(crate) min_separation: f64,
    /// The beliefs drawn, per entry of the lists they were drawn for (the filter's
    /// complete lists when `shared`, else the true lists), and every drone's own.
    beliefs: Vec<Option<Belief>>,
    own: Vec<Belief>,
    shared: bool,
    /// Per entry of the true lists: its entry in the lists the beliefs were drawn for.
    at: Vec<usize>,
    owners: Vec<u32>,
}

/// What the perceived assessment scores in.
#[derive(Clone, Copy)]
pub(crate) struct Frame<'a> {
    pub(crate) field: &'a ObstacleField,
    pub(crate) params: &'a IndicatorParams,
    pub(crate) model: &'a SafetyModel,
    pub(crate) thresholds: &'a ZoneThresholds,
}

impl PerceivedSwarm {
    /// The perceived swarm of the state (`positions`, `velocities`) with targets
    /// (`targets`, `target_velocities`), whose true neighbour lists are `truth`, as
    /// `perception` says; then the perceived assessment in `frame`. `complete`: lists of
    /// the state that hold every pair within their radius (the ones the safety filter
    /// will read, [`crate::simulation::engine::Simulation::complete_neighbor_lists`]):
    /// when they reach R they hold every entry of `truth`, and the beliefs are drawn once
    /// for their entries and shared with the filter ([`Self::known`]).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn update(
        &mut self,
        perception: &Perception,
        truth: &NeighborLists,
        complete: Option<&NeighborLists>,
        (positions, velocities): (&[Vector], &[Vector]),
        (targets, target_velocities): (&[Vector], &[Vector]),
        frame: Frame<'_>,
    ) {
        let n = positions.len();
        let par = Parallelism::of_swarm(n);
        let radius = frame.params.perception_radius;
        let source = complete.filter(|lists| lists.complete_within(radius));
        self.shared = source.is_some();
        let source = source.unwrap_or(truth);
        source.owners_into(&mut self.owners);
        let (entries, owners) = (source.entries(), &self.owners);
        let belief = |e: usize| {
            let (i, j) = (owners[e] as usize, entries[e].index);
            perception.observe(i, j, positions[j], velocities[j])
        };
        par.map_collect((0..entries.len()).into_par_iter(), belief, &mut self.beliefs);
        let own = |i: usize| perception.own(i, positions[i], velocities[i]);
        par.map_collect((0..n).into_par_iter(), own, &mut self.own);
        // Where each entry of the true lists is in the source's (the same lists, or a
        // superset sorted the same way: a merge per drone).
        self.at.clear();
        if self.shared && !std::ptr::eq(source, truth) {
            self.at.resize(truth.entries().len(), 0);
            for i in 0..n {
                let (from, to) = (truth.entry_range(i), source.entry_range(i));
                let wide = &entries[to.clone()];
                let mut k = 0;
                for (e, nb) in truth.entries()[from.clone()].iter().enumerate() {
                    while wide[k].index != nb.index {
                        k += 1;
                    }
                    self.at[from.start + e] = to.start + k;
                }
            }
        } else {
            self.at.extend(0..truth.entries().len());
        }
        let true_entries = truth.entries();
        let rows = n + true_entries.len();
        self.positions.resize(rows, Vector::zeros());
        self.velocities.resize(rows, Vector::zeros());
        self.ages.resize(rows, 0.0);
        let (own_p, seen_p) = self.positions.split_at_mut(n);
        let (own_v, seen_v) = self.velocities.split_at_mut(n);
        let (own_a, seen_a) = self.ages.split_at_mut(n);
        for (i, b) in self.own.iter().enumerate() {
            (own_p[i], own_v[i], own_a[i]) = (b.position, b.velocity, 0.0);
        }
        // Unseen entries keep the truth in their rows: no list points at them.
        let (beliefs, at) = (&self.beliefs, &self.at);
        let seen = seen_p.par_iter_mut().zip(seen_v.par_iter_mut()).zip(seen_a.par_iter_mut()).enumerate();
        par.for_each(seen, |(e, ((p, v), a))| {
            let j = true_entries[e].index;
            (*p, *v, *a) = beliefs[at[e]]
                .map_or((positions[j], velocities[j], 0.0), |b| (b.position, b.velocity, b.age));
        });
        self.drone_of.clear();
        self.drone_of.extend(0..n);
        self.drone_of.extend(true_entries.iter().map(|nb| nb.index));
        self.targets.clear();
        self.targets.extend_from_slice(targets);
        self.targets.extend(true_entries.iter().map(|nb| targets[nb.index]));
        self.target_velocities.clear();
        self.target_velocities.extend_from_slice(target_velocities);
        self.target_velocities.extend(true_entries.iter().map(|nb| target_velocities[nb.index]));
        let p = &self.positions;
        truth.mapped_into(&mut self.lists, n, |i, e| {
            beliefs[at[e]].map(|b| (b.position - p[i]).norm_squared())
        });
        self.unseen = at.iter().filter(|&&k| beliefs[k].is_none()).count();
        self.min_separation =
            self.lists.entries().iter().map(|nb| nb.distance_squared).fold(f64::INFINITY, f64::min).sqrt();
        self.assess(frame, par);
    }

    /// The beliefs drawn for the lists the safety filter reads, when they were (the
    /// lists `complete` of [`Self::update`]): every drone's own, and per entry of those
    /// lists (`None`: unseen).
    pub(crate) fn known(&self) -> Option<(&[Belief], &[Option<Belief>])> {
        self.shared.then_some((&self.own, &self.beliefs))
    }

    /// The perceived assessment (module docs).
    fn assess(&mut self, frame: Frame<'_>, par: Parallelism) {
        let Frame { field, params, model, thresholds } = frame;
        let n = self.lists.len();
        let m = model.n_features;
        let (positions, velocities, lists) = (&self.positions, &self.velocities, &self.lists);
        let radius_squared = params.perception_radius * params.perception_radius;
        let row_of = |(i, row): (usize, &mut [f64])| {
            let (p, v) = (positions[i], velocities[i]);
            let list = lists.of(i);
            let mut drone = DroneRow::new(params);
            let mut numerator = 0.0;
            for (k, nb) in list.iter().enumerate() {
                let w = drone.add(p - positions[nb.index], v - velocities[nb.index], nb.distance_squared);
                // Barrat's numerator over ordered pairs (j, h) of i's list with h a
                // perceived neighbour of j: Σ_j w_ij |{h : ‖p̃_j − p̃_h‖ ≤ R}| (the
                // relation is symmetric).
                let q = positions[nb.index];
                let linked = list
                    .iter()
                    .enumerate()
                    .filter(|&(h, other)| {
                        h != k && (positions[other.index] - q).norm_squared() <= radius_squared
                    })
                    .count();
                numerator += w * linked as f64;
            }
            let k = list.len();
            let clustering = if k < 2 || drone.weighted_degree <= 0.0 {
                0.0
            } else {
                numerator / (drone.weighted_degree * (k as f64 - 1.0))
            };
            let base = drone.finish(clustering, n);
            row[..base.len()].copy_from_slice(&base);
            if m > base.len() {
                // the obstacle and closest-approach columns, over the perceived neighbours
                let neighbours = list.iter().map(|nb| (positions[nb.index], velocities[nb.index]));
                fill_row_tail(&mut row[base.len()..], (&p, &v), neighbours, field, params);
            }
        };
        self.rows.resize(n * m, 0.0);
        par.for_each(self.rows.par_chunks_exact_mut(m).enumerate(), row_of);
        self.scores.resize(n, 0.0);
        self.zones.resize(n, Zone::Safe);
        let score = |scratch: &mut Vec<f64>, (row, (s, z)): (&[f64], (&mut f64, &mut Zone))| {
            *s = model.score_row_with(row, scratch);
            *z = thresholds.classify(*s);
        };
        par.for_each_init(
            self.rows.par_chunks_exact(m).zip(self.scores.par_iter_mut().zip(self.zones.par_iter_mut())),
            || vec![0.0; m],
            score,
        );
    }
}
