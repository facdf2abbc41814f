//! The one threshold at which per-drone work switches to rayon, and the helper that
//! runs a per-drone function serially or in parallel with the same results.

use crate::math::Vector;
use rayon::prelude::*;
use std::cell::Cell;

/// Above this many drones a controller's per-drone work runs in parallel; the
/// simulator's per-step passes and the metrics use the same threshold. Measured
/// (`examples/swarm_step.rs`, fsa-apf, 2 threads, every stage switched together, best of
/// 3): parallel is 12% slower than serial at 1 000 drones (crossing 1.04 vs 0.93 ms,
/// circle 0.80 vs 0.70 ms), as fast at 2 000 and 17–27% faster at 4 000.
pub const PARALLEL_MIN: usize = 2048;

/// Runs `per_drone` for every drone and writes its result to `out[i]`. Above
/// [`PARALLEL_MIN`] drones the calls run in parallel and visit the drones in `order`
/// (the neighbour lists' `locality_order`, in `world/neighbors.rs`, where every drone's list and
/// its neighbours' data are close in memory: in index order the list reads missed the
/// cache and were half of the APF's time at 100 000 drones). `per_drone` must depend on
/// its drone only, so the results are the same in any order and on any number of
/// threads.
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
    if out.len() >= PARALLEL_MIN {
        debug_assert_eq!(order.len(), out.len());
        let mut in_order = IN_ORDER.with(Cell::take);
        order.par_iter().map(|&i| per_drone(i)).collect_into_vec(&mut in_order);
        for (&i, a) in order.iter().zip(&in_order) {
            out[i] = *a;
        }
        IN_ORDER.with(|buffer| buffer.set(in_order));
    } else {
        out.iter_mut().enumerate().for_each(|(i, a)| *a = per_drone(i));
    }
}

thread_local! {
    /// The buffer of [`for_each_drone`].
    static IN_ORDER: Cell<Vec<Vector>> = const { Cell::new(Vec::new()) };
}
