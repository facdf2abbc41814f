//! Whether per-drone work runs serially or on rayon's threads: one value,
//! [`Parallelism`], chosen once from the swarm size ([`Parallelism::of_swarm`]) and
//! passed down to every per-drone pass of a step, and the helpers that run a pass
//! either way with the same results.
//!
//! # The rule
//! A swarm of at least [`PARALLEL_MIN`] drones is [`Parallelism::Rayon`], a smaller one
//! [`Parallelism::Serial`]: the neighbour search, the indicators and their rows, the
//! scores, the controllers, the safety filter, the integrator, the metrics and the
//! observations all switch together: below the threshold rayon's scheduling costs more
//! than a step's per-drone work saves, above it the threads win (the measurements:
//! `benchmarks/DESIGN_CHOICES.md`).
//!
//! # Same results either way
//! Every pass run through these helpers computes each item on its own (a drone's
//! result depends on its inputs only) and writes it to that item's place, or collects
//! the items in their order; reductions (sums) run serially afterwards, in index order.
//! So a pass gives the same bits serially, in parallel, and on any number of threads.
//! The serial form runs on the calling thread without touching rayon's thread pool (a
//! small swarm never starts it).

use crate::math::Vector;
use rayon::iter::plumbing::{Producer, ProducerCallback};
use rayon::prelude::*;
use std::cell::Cell;

/// The swarm size from which per-drone work runs in parallel (see the module docs).
pub const PARALLEL_MIN: usize = 2048;

/// How a per-drone pass runs (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parallelism {
    /// On the calling thread, in item order.
    #[default]
    Serial,
    /// On rayon's threads.
    Rayon,
}

impl Parallelism {
    /// The rule of the module docs: [`Self::Rayon`] for `n` ≥ [`PARALLEL_MIN`] drones.
    pub fn of_swarm(n: usize) -> Self {
        if n >= PARALLEL_MIN {
            Self::Rayon
        } else {
            Self::Serial
        }
    }

    /// True for [`Self::Rayon`].
    pub fn is_parallel(self) -> bool {
        self == Self::Rayon
    }

    /// Calls `op` on every item of `items` (any indexed rayon iterator: slices, zips,
    /// enumerations, maps): in item order on this thread, or in parallel.
    pub fn for_each<I, F>(self, items: I, op: F)
    where
        I: IndexedParallelIterator,
        F: Fn(I::Item) + Sync + Send,
    {
        match self {
            Self::Serial => items.with_producer(ForEach(op)),
            Self::Rayon => items.for_each(op),
        }
    }

    /// [`Self::for_each`] with per-thread working memory made by `init` (once in the
    /// serial form, once per rayon job in the parallel one).
    pub fn for_each_init<I, S, F, G>(self, items: I, init: G, op: F)
    where
        I: IndexedParallelIterator,
        F: Fn(&mut S, I::Item) + Sync + Send,
        G: Fn() -> S + Sync + Send,
    {
        match self {
            Self::Serial => items.with_producer(ForEachInit(init, op)),
            Self::Rayon => items.for_each_init(init, op),
        }
    }

    /// `out` ← `[op(item) for item in items]`, in item order (its memory reused).
    pub fn map_collect<I, T, F>(self, items: I, op: F, out: &mut Vec<T>)
    where
        I: IndexedParallelIterator,
        T: Send,
        F: Fn(I::Item) -> T + Sync + Send,
    {
        match self {
            Self::Serial => {
                out.clear();
                items.with_producer(Extend(out, op));
            }
            Self::Rayon => items.map(op).collect_into_vec(out),
        }
    }

    /// Sorts `items` by `key` (unstable: for keys that are distinct, or items that are
    /// equal when their keys are, any sort gives the same order).
    pub fn sort_unstable_by_key<T, K, F>(self, items: &mut [T], key: F)
    where
        T: Send,
        K: Ord,
        F: Fn(&T) -> K + Sync,
    {
        match self {
            Self::Serial => items.sort_unstable_by_key(key),
            Self::Rayon => items.par_sort_unstable_by_key(key),
        }
    }
}

// The serial forms: each drains the producer as one sequential iterator on the calling
// thread (no split, no thread pool), generic over the producer so that the loop is the
// plain iterator loop.

struct ForEach<F>(F);

impl<T, F: Fn(T)> ProducerCallback<T> for ForEach<F> {
    type Output = ();

    fn callback<P: Producer<Item = T>>(self, producer: P) {
        producer.into_iter().for_each(self.0);
    }
}

struct ForEachInit<G, F>(G, F);

impl<T, S, G: Fn() -> S, F: Fn(&mut S, T)> ProducerCallback<T> for ForEachInit<G, F> {
    type Output = ();

    fn callback<P: Producer<Item = T>>(self, producer: P) {
        let mut state = (self.0)();
        producer.into_iter().for_each(|item| (self.1)(&mut state, item));
    }
}

struct Extend<'a, U, F>(&'a mut Vec<U>, F);

impl<T, U, F: Fn(T) -> U> ProducerCallback<T> for Extend<'_, U, F> {
    type Output = ();

    fn callback<P: Producer<Item = T>>(self, producer: P) {
        self.0.extend(producer.into_iter().map(self.1));
    }
}

/// Runs `per_drone` for every drone and writes its result to `out[i]`, serially or in
/// parallel by [`Parallelism::of_swarm`] of `out.len()`. In parallel the calls visit
/// the drones in `order` (the neighbour lists' `locality_order`, in
/// `world/neighbors.rs`, where every drone's list and its neighbours' data are close in
/// memory: in index order the list reads missed the cache and were half of the APF's
/// time at 100 000 drones). `per_drone` must depend on its drone only, so the results
/// are the same in any order and on any number of threads.
///
/// The results are gathered in a per-thread buffer, taken for the call and put back
/// after it (so a nested call — a thread that steals another simulation's step while it
/// waits — finds it empty and uses its own), then scattered into `out`: a simulation
/// allocates nothing here after its first step.
pub fn for_each_drone(
    out: &mut [Vector],
    order: &[usize],
    per_drone: impl Fn(usize) -> Vector + Sync + Send,
) {
    match Parallelism::of_swarm(out.len()) {
        Parallelism::Rayon => {
            debug_assert_eq!(order.len(), out.len());
            let mut in_order = IN_ORDER.with(Cell::take);
            order.par_iter().map(|&i| per_drone(i)).collect_into_vec(&mut in_order);
            for (&i, a) in order.iter().zip(&in_order) {
                out[i] = *a;
            }
            IN_ORDER.with(|buffer| buffer.set(in_order));
        }
        Parallelism::Serial => out.iter_mut().enumerate().for_each(|(i, a)| *a = per_drone(i)),
    }
}

thread_local! {
    /// The buffer of [`for_each_drone`].
    static IN_ORDER: Cell<Vec<Vector>> = const { Cell::new(Vec::new()) };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms_give_the_same_items_in_the_same_places() {
        let n = 5000;
        let values: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut collected = [Vec::new(), Vec::new()];
        let mut written = [vec![0.0; n], vec![0.0; n]];
        for (k, par) in [Parallelism::Serial, Parallelism::Rayon].into_iter().enumerate() {
            par.map_collect(values.par_iter().enumerate(), |(i, v)| v * i as f64, &mut collected[k]);
            par.for_each_init(
                written[k].par_iter_mut().zip(&values),
                || 2.0,
                |two, (out, v)| *out = *two * v.exp(),
            );
        }
        assert_eq!(collected[0], collected[1]);
        assert_eq!(collected[0].len(), n);
        assert_eq!(written[0], written[1]);
        assert_eq!(written[0][7], 2.0 * values[7].exp());
    }

    #[test]
    fn the_rule() {
        assert_eq!(Parallelism::of_swarm(PARALLEL_MIN - 1), Parallelism::Serial);
        assert_eq!(Parallelism::of_swarm(PARALLEL_MIN), Parallelism::Rayon);
    }
}
