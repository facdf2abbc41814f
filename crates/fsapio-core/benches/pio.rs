//! Criterion benchmarks of one PIO refinement of a drone's direction on the look-ahead
//! cost (docs/method.md §4), as `fsa-pio` runs it for a high-risk drone.
//!
//! Geometry (the same construction as `benchmarks/bench_pio.py`, with Rust's own seeded
//! stream): drone 0 at the origin with k ∈ {4, 20, 100} others uniform in a ball of
//! 250 m around it, so drone 0 has exactly k neighbours within R = 300 m while the
//! others are not all neighbours of each other; velocities uniform in ±5 m/s per axis
//! (below v_max); the frame is `SafetyModel::fit` on the cluster's own indicator rows
//! (the default layout: the eight indicators and `closest_approach`);
//! the APF command is 8 m/s² toward drone 0's nearest neighbour.
//!
//! Groups:
//! * `pio_call` — `Snapshot::optimise_direction` (improved PIO, the paper's budget:
//!   2 269 evaluations of the cost), the function `OptimisedApf::refine` is;
//! * `lookahead_cost` — one evaluation of f_i(a), for the cost per evaluation.
//!
//! Run: `cargo bench -p fsapio-core --bench pio -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use fsapio_core::control::controller::Limits;
use fsapio_core::control::lookahead::{CostKind, LookAhead};
use fsapio_core::control::refined::{Optimiser, OptimiserParams};
use fsapio_core::control::snapshot::Snapshot;
use fsapio_core::safety::rows::{indicator_rows, row_width};
use fsapio_core::world::neighbors::NeighborLists;
use fsapio_core::{
    compute_indicators, IndicatorParams, ObstacleField, PioVariant, RowMajorView, SafetyModel, Vector,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Neighbour counts of drone 0.
const NEIGHBOURS: [usize; 3] = [4, 20, 100];
/// Radius of the ball the neighbours are drawn in, m (< R = 300 m).
const CLUSTER_RADIUS: f64 = 250.0;
/// Half-width of the velocity cube, m/s.
const SPEED: f64 = 5.0;
/// |a^APF|, m/s².
const COMMAND: f64 = 8.0;

/// Drone 0's snapshot and APF command with `k` neighbours (module docs).
fn cluster(k: usize, seed: u64) -> (Snapshot, Vector) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut positions = vec![Vector::zeros()];
    while positions.len() < k + 1 {
        let p = Vector::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if p.norm() <= 1.0 && p.norm() > 0.0 {
            positions.push(p * CLUSTER_RADIUS);
        }
    }
    let velocities: Vec<Vector> = (0..=k)
        .map(|_| {
            Vector::new(
                rng.random_range(-SPEED..SPEED),
                rng.random_range(-SPEED..SPEED),
                rng.random_range(-SPEED..SPEED),
            )
        })
        .collect();
    let params = IndicatorParams::default();
    // The rows of the default layout (the eight and closest_approach), as the simulator's.
    let indicators = compute_indicators(&positions, &velocities, &params).unwrap();
    let lists = NeighborLists::brute_force(&positions, params.perception_radius, None);
    let field = ObstacleField::default();
    let rows = indicator_rows(&indicators, (&positions, &velocities), &lists, &field, &params);
    let width = row_width(&params, false);
    let model = SafetyModel::fit(RowMajorView::new(&rows, positions.len(), width).unwrap(), 0.9).unwrap();
    let nearest = positions[1..].iter().min_by(|a, b| a.norm().total_cmp(&b.norm())).copied().unwrap();
    let command = nearest.normalize() * COMMAND;
    let snapshot =
        Snapshot::new(positions, velocities, ObstacleField::default(), model, params, Limits::default())
            .unwrap();
    assert_eq!(snapshot.context().neighbors.of(0).len(), k);
    (snapshot, command)
}

fn pio_call(c: &mut Criterion) {
    let optimiser = Optimiser::Pio(OptimiserParams::default().pio(PioVariant::Improved));
    let mut group = c.benchmark_group("pio_call");
    for k in NEIGHBOURS {
        let (snapshot, command) = cluster(k, 42);
        group.bench_with_input(BenchmarkId::new("improved", k), &k, |b, _| {
            b.iter(|| {
                black_box(
                    snapshot
                        .optimise_direction(0, command, &optimiser, (1.0, 1.0), (CostKind::Score, 0.0), 7)
                        .unwrap(),
                )
            })
        });
    }
    group.finish();
}

fn lookahead_cost(c: &mut Criterion) {
    let mut group = c.benchmark_group("lookahead_cost");
    for k in NEIGHBOURS {
        let (snapshot, command) = cluster(k, 42);
        let ctx = snapshot.context();
        let mut look = LookAhead::new(&ctx, 0, 1.0);
        group.bench_with_input(BenchmarkId::new("cost", k), &k, |b, _| {
            b.iter(|| black_box(look.cost(black_box(&command))))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // Defaults only: `--warm-up-time` / `--measurement-time` on the command line win.
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = pio_call, lookahead_cost
}
criterion_main!(benches);
