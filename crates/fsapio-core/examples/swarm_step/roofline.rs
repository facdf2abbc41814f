//! The roofline of an fsa-apf agent-step: the arithmetic and memory traffic the method
//! needs (counted from the formulas of docs/method.md §1–§3 and §6, not from the code,
//! so that a faster implementation does not lower its own bar), divided by what this
//! core and this build can do (measured here, in the same run), against the measured
//! CPU time of a step.
//!
//! The work of drone i, from the neighbour statistics of the swarm's state (k_i kept
//! neighbours, m_i within R before the cap, Σ_{j∈N_i} k_j entries walked by the
//! clustering, t_i of them in N_i, p_i pairs within d0):
//!
//! | kernel | add/mul-class | √ | ÷ | ln |
//! |---|---|---|---|---|
//! | neighbour search (d² to every drone within R, the cap's selection) | 9 m | | | |
//! | distance and weight `d`, `w = 1/d̂` | 1 k | 1 k | 1 k | |
//! | approach rate | 10 k | | | |
//! | potential energy | 4 k | | | |
//! | repulsion vector and maximum | 14 p | | | |
//! | weighted degree | 1 k | | | |
//! | closest approach (exact pair minimum) | 25 k | | 1 k | |
//! | clustering: membership tests, numerator | Σk_j + 2 t | | | |
//! | the field's repulsion and passing term | 20 k | | | |
//! | metrics (least gap, contacts) | 2 k | | | |
//! | row end (strength, normaliser, `ln(R/d̂)`) | 4 | 1 | 1 | 1 |
//! | score: standardise, project on M' loadings, score map | 2M + 2MM' + 10 | | | |
//! | zone, adaptive gains | 10 | | | |
//! | attraction, damping, speed and acceleration clips | 35 | 2 | 1 | |
//! | integration (velocity, clip, position) | 25 | 1 | 1 | |
//!
//! Memory: the compulsory traffic of a step with perfect reuse — the drone's state read
//! and written (position, velocity: 96 B), its goal (24 B), its score and zone (9 B),
//! and its capped neighbour list written and read once (4 B an entry each way). The
//! neighbours' states and lists are counted once, with their owner.
//!
//! The machine's rates come from loops over small arrays in L1 (add/mul, √, ÷ and ln
//! throughput of this build, vectorised where the compiler can) and a copy of two 64 MiB
//! arrays (bandwidth). The roofline time is max(compute, memory); the ratio
//! measured/roofline says how far the implementation is from what this core could do
//! with this build (a build for the native CPU, with FMA and wider vectors, has higher
//! rates and a lower roofline).

use fsapio_core::math::Vector;
use fsapio_core::world::neighbors::NeighborLists;
use std::hint::black_box;
use std::time::Instant;

/// Mean per-drone neighbour statistics of one state.
#[derive(Debug, Default, Clone, Copy)]
pub struct Neighbourhood {
    /// Kept neighbours k (after the cap).
    pub kept: f64,
    /// Drones within R before the cap, m.
    pub within_range: f64,
    /// Entries walked by the clustering, Σ_{j∈N_i} k_j.
    pub walked: f64,
    /// Walked entries that are in N_i, t.
    pub shared: f64,
    /// Kept pairs closer than d0, p.
    pub within_d0: f64,
}

impl Neighbourhood {
    /// The statistics of `positions` with perception radius `radius`, cap `cap` and
    /// repulsion range `d0`.
    pub fn of(positions: &[Vector], radius: f64, cap: Option<usize>, d0: f64) -> Self {
        let capped = NeighborLists::build(positions, radius, cap);
        let all = NeighborLists::build(positions, radius, None);
        let n = positions.len().max(1) as f64;
        let mut stats = Self::default();
        for i in 0..positions.len() {
            let own = capped.of(i);
            stats.kept += own.len() as f64;
            stats.within_range += all.of(i).len() as f64;
            stats.within_d0 += own.iter().filter(|nb| nb.distance_squared < d0 * d0).count() as f64;
            for nb in own {
                let theirs = capped.of(nb.index);
                stats.walked += theirs.len() as f64;
                stats.shared += theirs.iter().filter(|h| capped.contains(i, h.index)).count() as f64;
            }
        }
        Self {
            kept: stats.kept / n,
            within_range: stats.within_range / n,
            walked: stats.walked / n,
            shared: stats.shared / n,
            within_d0: stats.within_d0 / n,
        }
    }
}

/// Operations and bytes of one agent-step (the table of the module's doc).
#[derive(Debug, Clone, Copy)]
pub struct Work {
    pub add_mul: f64,
    pub sqrt: f64,
    pub div: f64,
    pub ln: f64,
    pub bytes: f64,
}

impl Work {
    /// The work of an fsa-apf agent-step with neighbourhood `h`, `columns` indicator
    /// columns and `components` kept principal components.
    pub fn fsa_apf(h: &Neighbourhood, columns: usize, components: usize) -> Self {
        let (k, m, p) = (h.kept, h.within_range, h.within_d0);
        let (cols, kept) = (columns as f64, components as f64);
        let per_neighbour = 1.0 + 10.0 + 4.0 + 1.0 + 25.0 + 20.0 + 2.0;
        let per_drone = 4.0 + (2.0 * cols + 2.0 * cols * kept + 10.0) + 10.0 + 35.0 + 25.0;
        Self {
            add_mul: 9.0 * m + per_neighbour * k + 14.0 * p + h.walked + 2.0 * h.shared + per_drone,
            sqrt: k + 1.0 + 2.0 + 1.0,
            div: k + k + 1.0 + 1.0 + 1.0,
            ln: 1.0,
            bytes: 96.0 + 24.0 + 9.0 + 8.0 * k,
        }
    }
}

/// What this core does per second with this build (single thread).
#[derive(Debug, Clone, Copy)]
pub struct Machine {
    pub add_mul: f64,
    pub sqrt: f64,
    pub div: f64,
    pub ln: f64,
    /// Bytes per second of a large copy (read + write counted).
    pub bandwidth: f64,
}

/// Operations per second of `body` applied to every element of a 1 024-element array
/// `reps` times; `ops` operations per element.
fn rate(ops: f64, body: impl Fn(&mut [f64; 1024], &[f64; 1024])) -> f64 {
    let x: [f64; 1024] = std::array::from_fn(|i| 1.0 + i as f64 * 1e-3);
    let mut y = x;
    let reps = 20_000;
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let start = Instant::now();
        for _ in 0..reps {
            body(black_box(&mut y), black_box(&x));
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    black_box(&y);
    ops * 1024.0 * reps as f64 / best
}

impl Machine {
    pub fn measure() -> Self {
        let add_mul = rate(2.0, |y, x| y.iter_mut().zip(x).for_each(|(y, x)| *y = *y * 0.999_999 + *x));
        let sqrt = rate(1.0, |y, x| y.iter_mut().zip(x).for_each(|(y, x)| *y = x.sqrt() + *y * 0.0));
        let div = rate(1.0, |y, x| y.iter_mut().zip(x).for_each(|(y, x)| *y = 1.0 / *x + *y * 0.0));
        let ln = rate(1.0, |y, x| y.iter_mut().zip(x).for_each(|(y, x)| *y = x.ln() + *y * 0.0));
        let big = 8 << 20; // 64 MiB of f64
        let source = vec![1.0f64; big];
        let mut target = vec![0.0f64; big];
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let start = Instant::now();
            target.copy_from_slice(black_box(&source));
            best = best.min(start.elapsed().as_secs_f64());
            black_box(&target);
        }
        Self { add_mul, sqrt, div, ln, bandwidth: 2.0 * 8.0 * big as f64 / best }
    }

    /// (compute, memory) seconds of `work`.
    pub fn seconds(&self, work: &Work) -> (f64, f64) {
        let compute =
            work.add_mul / self.add_mul + work.sqrt / self.sqrt + work.div / self.div + work.ln / self.ln;
        (compute, work.bytes / self.bandwidth)
    }
}

/// The roofline line: work, machine, roofline time, measured time and their ratio.
pub fn report(
    kind: &str,
    n: usize,
    h: &Neighbourhood,
    work: &Work,
    machine: &Machine,
    measured: f64,
) -> String {
    let (compute, memory) = machine.seconds(work);
    let roofline = compute.max(memory);
    format!(
        "roofline {kind} N={n} fsa-apf: k {:.1} (m {:.1} within R, Σk_j {:.0}, shared {:.0}) -> {:.0} add/mul, \
         {:.0} sqrt, {:.0} div, {:.0} ln, {:.0} B per agent-step; this core {:.2} Gflop/s add/mul, \
         {:.2} G sqrt/s, {:.2} G div/s, {:.3} G ln/s, {:.1} GB/s copy; roofline {:.3} µs \
         ({}-bound; compute {:.3}, memory {:.3}); measured {:.3} µs CPU per agent-step (1 thread): {:.1}x the roofline",
        h.kept,
        h.within_range,
        h.walked,
        h.shared,
        work.add_mul,
        work.sqrt,
        work.div,
        work.ln,
        work.bytes,
        machine.add_mul * 1e-9,
        machine.sqrt * 1e-9,
        machine.div * 1e-9,
        machine.ln * 1e-9,
        machine.bandwidth * 1e-9,
        roofline * 1e6,
        if compute >= memory { "compute" } else { "memory" },
        compute * 1e6,
        memory * 1e6,
        measured * 1e6,
        measured / roofline,
    )
}
