//! The safety filter's per-drone QP at 10 half-spaces: our incremental solver
//! (`fsapio_core::filter::solve_with`) beside Clarabel 0.11 (interior point, the
//! oracle of the tests) on the same instances, and the ratio of the two.
//!
//! Instances: the half-spaces a drone builds from 10 neighbours (`filter::barrier`),
//! drone at the origin at 10 m/s along x, neighbours 20–60 m away in random directions
//! with random velocities up to 15 m/s, D_s = 15 m, α = a_max/3, γ = 1; the nominal
//! command 10 m/s² along x. 64 instances, cycled.
//!
//! Run: `cargo bench -p fsapio-core --bench filter -- --warm-up-time 1 --measurement-time 3`
//! (the ratio line is printed after the criterion groups).
#![allow(non_snake_case)]

use std::hint::black_box;
use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
use criterion::Criterion;
use fsapio_core::filter::barrier::pair_half_space;
use fsapio_core::filter::{solve_with, HalfSpace, Scratch};
use fsapio_core::Vector;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const A_MAX: f64 = 10.0;

fn instances() -> Vec<(Vector, Vec<HalfSpace>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let unit = |rng: &mut ChaCha8Rng| loop {
        let v = Vector::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return v.normalize();
        }
    };
    (0..64)
        .map(|_| {
            let v = Vector::new(10.0, 0.0, 0.0);
            let hs = (0..10)
                .map(|_| {
                    let dp = -unit(&mut rng) * rng.random_range(20.0..60.0);
                    let dv = v - unit(&mut rng) * rng.random_range(0.0..15.0);
                    pair_half_space(dp, dv, 15.0, A_MAX / 3.0, A_MAX / 3.0, 1.0).0
                })
                .collect();
            (Vector::new(A_MAX, 0.0, 0.0), hs)
        })
        .collect()
}

fn clarabel(target: Vector, hs: &[HalfSpace]) -> Vector {
    let P = CscMatrix::new(3, 3, vec![0, 1, 2, 3], vec![0, 1, 2], vec![2.0, 2.0, 2.0]);
    let q = [-2.0 * target.x, -2.0 * target.y, -2.0 * target.z];
    let m = hs.len() + 4;
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for c in 0..3 {
        for (r, h) in hs.iter().enumerate() {
            rowval.push(r);
            nzval.push(h.normal[c]);
        }
        rowval.push(hs.len() + 1 + c);
        nzval.push(-1.0);
        colptr.push(rowval.len());
    }
    let A = CscMatrix::new(m, 3, colptr, rowval, nzval);
    let mut b: Vec<f64> = hs.iter().map(|h| h.offset).collect();
    b.extend([A_MAX, 0.0, 0.0, 0.0]);
    let cones = [SupportedConeT::NonnegativeConeT(hs.len()), SupportedConeT::SecondOrderConeT(4)];
    let settings = DefaultSettingsBuilder::default().verbose(false).build().unwrap();
    let mut solver = DefaultSolver::new(&P, &q, &A, &b, &cones, settings).unwrap();
    solver.solve();
    let x = &solver.solution.x;
    Vector::new(x[0], x[1], x[2])
}

fn mean_seconds(mut f: impl FnMut(usize), calls: usize) -> f64 {
    let start = Instant::now();
    for k in 0..calls {
        f(k);
    }
    start.elapsed().as_secs_f64() / calls as f64
}

fn main() {
    let data = instances();
    let active =
        data.iter().filter(|(t, hs)| solve_with(*t, hs, A_MAX, &mut Scratch::default()).point != *t).count();
    let mut criterion = Criterion::default().configure_from_args();
    let mut group = criterion.benchmark_group("filter_qp_10");
    let mut scratch = Scratch::default();
    let mut k = 0;
    group.bench_function("ours", |b| {
        b.iter(|| {
            let (t, hs) = &data[k % data.len()];
            k += 1;
            black_box(solve_with(black_box(*t), black_box(hs), A_MAX, &mut scratch))
        })
    });
    group.bench_function("clarabel", |b| {
        b.iter(|| {
            let (t, hs) = &data[k % data.len()];
            k += 1;
            black_box(clarabel(black_box(*t), black_box(hs)))
        })
    });
    group.finish();
    criterion.final_summary();
    let ours = mean_seconds(
        |k| {
            black_box(solve_with(data[k % 64].0, &data[k % 64].1, A_MAX, &mut scratch));
        },
        200_000,
    );
    let theirs = mean_seconds(
        |k| {
            black_box(clarabel(data[k % 64].0, &data[k % 64].1));
        },
        2_000,
    );
    println!(
        "filter QP, 10 half-spaces ({active}/64 instances change the command): ours {:.3} µs, Clarabel {:.1} µs, ratio {:.0}x",
        ours * 1e6,
        theirs * 1e6,
        theirs / ours
    );
}
