//! Accuracy on standard test functions, with tolerances taken from what the
//! optimisers actually reach.
//!
//! Each problem (`benchmark_functions`) is shifted (optimum o uniform in [−1, 1]ⁿ) or
//! shifted and rotated (random orthogonal Q; for the sphere, being rotation-invariant,
//! that changes nothing), has minimum 0, and is started from
//! x0 = 0 with default parameters; seeds 0–19 (problem seed 1000 + seed). f(x0) has
//! median ≈ 0.44 / 1.5 / 3.4 (sphere, n = 2 / 5 / 10), 80–500–1 600 (Rosenbrock) and
//! 22–60–100 (Rastrigin). Observed over the 20 seeds, worst of the two transforms
//! (median / max), with the asserted bounds about 2–10× above the max:
//!
//! | function, n | improved PIO (= canonical) | PSO |
//! |---|---|---|
//! | sphere 2 | 4e-32 / 8e-14 | 1e-20 / 1e-18 |
//! | sphere 5 | 3e-5 / 5e-3 | 3e-14 / 1e-12 |
//! | sphere 10 | 0.12 / 0.59 | 2e-9 / 3e-8 |
//! | Rosenbrock 2 | 0.012 / 0.12 | 3e-8 / 3.5e-6 |
//! | Rosenbrock 5 | 0.40 / 59 | 0.10 / 3.9 |
//! | Rosenbrock 10 | 57 / 333 | 1.0 / 8.4 |
//! | Rastrigin 2 | 0 / 1.99 | 0.99 / 1.99 |
//! | Rastrigin 5 | 1.99 / 7.0 | 1.99 / 6.0 |
//! | Rastrigin 10 | 12 / 28 | 5.0 / 8.0 |
//!
//! Plainly: PIO (2 269 evaluations; canonical 2 116) is reliable on the sphere up to
//! n = 5 and on 2-D Rosenbrock, weak beyond; PSO (3 620 evaluations) is better
//! everywhere but 2-D Rastrigin, and stays better at PIO's budget (112 iterations,
//! 2 260 evaluations; measured, not asserted). Both end in a
//! nearby local minimum of Rastrigin (values are multiples of ≈ 0.995). The reason
//! PIO stalls is its map-and-compass contraction (`pio.rs` module docs); improved and
//! canonical PIO return identical results on every problem here, because the
//! landmark phase starts from a swarm already collapsed to ≈ 1e-10.
//! `cargo test --release --test standard_functions -- --nocapture` prints the table.

mod benchmark_functions;

use benchmark_functions::{Kind, Problem, Transform};
use fsapio_core::{pio_minimize, pso_minimize, PioParams, PsoParams};
use std::convert::Infallible;

#[derive(Debug, Clone, Copy)]
enum Optimiser {
    ImprovedPio,
    CanonicalPio,
    Pso,
}

fn solve(optimiser: Optimiser, problem: &Problem, seed: u64) -> f64 {
    let cost = |x: &[f64]| Ok::<f64, Infallible>(problem.value(x));
    let x0 = vec![0.0; problem.optimum.len()];
    let result = match optimiser {
        Optimiser::ImprovedPio => pio_minimize(cost, &x0, &PioParams::default(), None, seed),
        Optimiser::CanonicalPio => pio_minimize(cost, &x0, &PioParams::canonical(), None, seed),
        Optimiser::Pso => pso_minimize(cost, &x0, &PsoParams::default(), None, seed),
    }
    .unwrap();
    assert_eq!(result.fun, problem.value(&result.x));
    result.fun
}

/// (median, max) of the final cost over seeds 0–19.
fn median_and_max(optimiser: Optimiser, kind: Kind, dim: usize, transform: Transform) -> (f64, f64) {
    let mut values: Vec<f64> = (0..20)
        .map(|seed| solve(optimiser, &Problem::new(kind, dim, transform, 1000 + seed), seed))
        .collect();
    values.sort_by(f64::total_cmp);
    (values[10], values[19])
}

/// Asserts the (median, max) bounds for one optimiser on both transforms.
fn check(optimiser: Optimiser, table: &[(Kind, usize, f64, f64)]) {
    for &(kind, dim, median_bound, max_bound) in table {
        for transform in [Transform::Shifted, Transform::Rotated] {
            let (median, max) = median_and_max(optimiser, kind, dim, transform);
            eprintln!("{optimiser:?} {kind:?} {dim} {transform:?}: median {median:.2e}, max {max:.2e}");
            assert!(
                median <= median_bound,
                "{optimiser:?} {kind:?} {dim}-D {transform:?}: median {median:e}"
            );
            assert!(max <= max_bound, "{optimiser:?} {kind:?} {dim}-D {transform:?}: max {max:e}");
        }
    }
}

/// (function, n, median bound, max bound) for PIO, both variants.
const PIO_BOUNDS: &[(Kind, usize, f64, f64)] = &[
    (Kind::Sphere, 2, 1e-20, 1e-12),
    (Kind::Sphere, 5, 1e-4, 1e-2),
    (Kind::Sphere, 10, 0.3, 1.0),
    (Kind::Rosenbrock, 2, 0.05, 0.5),
    (Kind::Rosenbrock, 5, 1.0, 100.0),
    (Kind::Rosenbrock, 10, 100.0, 500.0),
    (Kind::Rastrigin, 2, 1e-9, 2.5),
    (Kind::Rastrigin, 5, 3.0, 10.0),
    (Kind::Rastrigin, 10, 15.0, 40.0),
];

#[test]
fn improved_pio_on_standard_functions() {
    check(Optimiser::ImprovedPio, PIO_BOUNDS);
}

#[test]
fn canonical_pio_on_standard_functions() {
    check(Optimiser::CanonicalPio, PIO_BOUNDS);
}

#[test]
fn pso_on_standard_functions() {
    check(
        Optimiser::Pso,
        &[
            (Kind::Sphere, 2, 1e-18, 1e-16),
            (Kind::Sphere, 5, 1e-12, 1e-10),
            (Kind::Sphere, 10, 1e-8, 1e-6),
            (Kind::Rosenbrock, 2, 1e-6, 1e-4),
            (Kind::Rosenbrock, 5, 0.5, 10.0),
            (Kind::Rosenbrock, 10, 3.0, 20.0),
            (Kind::Rastrigin, 2, 1.5, 2.5),
            (Kind::Rastrigin, 5, 3.0, 10.0),
            (Kind::Rastrigin, 10, 6.0, 12.0),
        ],
    );
}

#[test]
fn every_run_improves_on_the_start() {
    for optimiser in [Optimiser::ImprovedPio, Optimiser::CanonicalPio, Optimiser::Pso] {
        for kind in [Kind::Sphere, Kind::Rosenbrock, Kind::Rastrigin] {
            for dim in [2, 5, 10] {
                for seed in 0..5 {
                    let problem = Problem::new(kind, dim, Transform::Rotated, 1000 + seed);
                    let start = problem.value(&vec![0.0; dim]);
                    let reached = solve(optimiser, &problem, seed);
                    assert!(reached < 0.5 * start, "{optimiser:?} {kind:?} {dim}: {reached} from {start}");
                }
            }
        }
    }
}
