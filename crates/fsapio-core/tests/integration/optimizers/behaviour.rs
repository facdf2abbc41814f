//! Behaviour of the optimisers seen from the cost closure: budgets, the landmark
//! schedule, determinism, bounds, the unit-sphere projection and the error paths.
//! Accuracy on standard functions is in `standard_functions.rs`.

use super::benchmark_functions::{Kind, Problem, Transform};
use fsapio_core::{
    landmark_populations, pio_evaluations, pio_minimize, pso_evaluations, pso_minimize, Bounds, FsapioError,
    OptimizeError, OptimizeResult, PioParams, PioVariant, Projection, PsoParams,
};
use std::convert::Infallible;

type Outcome = Result<OptimizeResult, OptimizeError<Infallible>>;

fn sphere_at(center: &[f64]) -> impl Fn(&[f64]) -> Result<f64, Infallible> + '_ {
    move |x| Ok(x.iter().zip(center).map(|(a, c)| (a - c).powi(2)).sum())
}

/// Runs PIO with `params` on a 3-D shifted sphere and returns (result, number of calls).
fn pio_calls(params: &PioParams) -> (OptimizeResult, usize) {
    let mut calls = 0;
    let target = [0.4, -0.2, 0.7];
    let cost = |x: &[f64]| {
        calls += 1;
        sphere_at(&target)(x)
    };
    let result = pio_minimize(cost, &[0.0; 3], params, None, 5).unwrap();
    (result, calls)
}

/// A run of one optimiser with default parameters and the given projection.
type Run = fn(&mut dyn FnMut(&[f64]) -> f64, &[f64], Option<&Bounds>, u64, Projection) -> Outcome;

fn improved(
    cost: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    bounds: Option<&Bounds>,
    seed: u64,
    projection: Projection,
) -> Outcome {
    let params = PioParams { projection, ..PioParams::literal(PioVariant::Improved) };
    pio_minimize(|x: &[f64]| Ok(cost(x)), x0, &params, bounds, seed)
}

fn canonical(
    cost: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    bounds: Option<&Bounds>,
    seed: u64,
    projection: Projection,
) -> Outcome {
    let params = PioParams { projection, ..PioParams::literal(PioVariant::Canonical) };
    pio_minimize(|x: &[f64]| Ok(cost(x)), x0, &params, bounds, seed)
}

fn pso(
    cost: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    bounds: Option<&Bounds>,
    seed: u64,
    projection: Projection,
) -> Outcome {
    let params = PsoParams { projection, ..PsoParams::default() };
    pso_minimize(|x: &[f64]| Ok(cost(x)), x0, &params, bounds, seed)
}

/// Every optimiser, so that each property is checked for all three.
fn optimisers() -> [(&'static str, Run); 3] {
    [("improved PIO", improved), ("canonical PIO", canonical), ("PSO", pso)]
}

#[test]
fn nfev_is_the_number_of_cost_calls_and_matches_the_budget_functions() {
    for params in [
        PioParams::literal(PioVariant::Improved),
        PioParams::literal(PioVariant::Canonical),
        PioParams {
            population: 7,
            map_compass_iters: 3,
            landmark_iters: 9,
            ..PioParams::literal(PioVariant::Improved)
        },
        PioParams { population: 1, ..PioParams::literal(PioVariant::Canonical) },
        PioParams { map_compass_iters: 0, landmark_iters: 0, ..PioParams::literal(PioVariant::Improved) },
    ] {
        let (result, calls) = pio_calls(&params);
        assert_eq!(result.nfev, calls);
        assert_eq!(calls, pio_evaluations(&params));
        assert_eq!(result.iterations, params.map_compass_iters + params.landmark_iters);
        assert_eq!(result.history.len(), result.iterations);
    }
    assert_eq!(pio_evaluations(&PioParams::literal(PioVariant::Improved)), 2269);
    assert_eq!(pio_evaluations(&PioParams::literal(PioVariant::Canonical)), 2116);
    for params in [PsoParams::default(), PsoParams { population: 3, iters: 0, ..PsoParams::default() }] {
        let mut calls = 0;
        let cost = |x: &[f64]| {
            calls += 1;
            sphere_at(&[1.0, 2.0])(x)
        };
        let result = pso_minimize(cost, &[0.0, 0.0], &params, None, 0).unwrap();
        assert_eq!((result.nfev, result.iterations), (calls, params.iters));
        assert_eq!(calls, pso_evaluations(&params));
    }
    assert_eq!(pso_evaluations(&PsoParams::default()), 3620);
}

/// The evaluations of landmark iteration t, measured through the cost closure as the
/// difference between runs with t and t − 1 landmark iterations.
fn measured_landmark_populations(base: PioParams) -> Vec<usize> {
    let calls: Vec<usize> =
        (0..=base.landmark_iters).map(|l| pio_calls(&PioParams { landmark_iters: l, ..base }).1).collect();
    calls.windows(2).map(|w| w[1] - w[0]).collect()
}

#[test]
fn improved_landmark_phase_never_runs_with_fewer_than_three_pigeons() {
    for population in [3, 4, 5, 6, 20, 33] {
        let params = PioParams { population, ..PioParams::literal(PioVariant::Improved) };
        let measured = measured_landmark_populations(params);
        assert_eq!(measured, landmark_populations(&params), "population {population}");
        assert_eq!(measured.len(), 80);
        assert!(measured.iter().all(|&n| n >= 3), "population {population}: {measured:?}");
        assert_eq!(*measured.last().unwrap(), 3);
    }
    let measured = measured_landmark_populations(PioParams::literal(PioVariant::Improved));
    assert_eq!(&measured[..4], &[10, 5, 3, 3]);
}

#[test]
fn canonical_landmark_phase_halves_down_to_one_pigeon() {
    let measured = measured_landmark_populations(PioParams::literal(PioVariant::Canonical));
    assert_eq!(measured, landmark_populations(&PioParams::literal(PioVariant::Canonical)));
    assert_eq!(&measured[..6], &[10, 5, 3, 2, 1, 1]);
    assert!(measured[4..].iter().all(|&n| n == 1));
    // Each map-and-compass iteration costs the whole population.
    let calls = |n| {
        pio_calls(&PioParams {
            map_compass_iters: n,
            landmark_iters: 0,
            ..PioParams::literal(PioVariant::Canonical)
        })
        .1
    };
    assert_eq!(calls(1) - calls(0), 20);
    assert_eq!(calls(0), 20);
}

fn bits(result: &OptimizeResult) -> (Vec<u64>, u64, Vec<u64>, usize) {
    (
        result.x.iter().map(|v| v.to_bits()).collect(),
        result.fun.to_bits(),
        result.history.iter().map(|v| v.to_bits()).collect(),
        result.nfev,
    )
}

#[test]
fn the_same_seed_gives_the_same_result_bit_for_bit() {
    let problem = Problem::new(Kind::Rastrigin, 5, Transform::Rotated, 11);
    for (name, run) in optimisers() {
        let go = |seed| {
            let mut cost = |x: &[f64]| problem.value(x);
            run(&mut cost, &[0.0; 5], None, seed, Projection::None).unwrap()
        };
        assert_eq!(bits(&go(42)), bits(&go(42)), "{name}");
        assert_ne!(bits(&go(42)).2, bits(&go(43)).2, "{name}: another seed, another run");
    }
}

#[test]
fn the_best_point_ever_evaluated_is_returned_and_the_history_never_rises() {
    let problem = Problem::new(Kind::Rosenbrock, 5, Transform::Shifted, 3);
    for (name, run) in optimisers() {
        let mut evaluated = Vec::new();
        let mut cost = |x: &[f64]| {
            let f = problem.value(x);
            evaluated.push((x.to_vec(), f));
            f
        };
        let result = run(&mut cost, &[0.0; 5], None, 1, Projection::None).unwrap();
        let (best_x, best_f) = evaluated.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert_eq!((&result.x, result.fun), (best_x, *best_f), "{name}");
        assert_eq!(result.fun, problem.value(&result.x));
        assert!(result.history.windows(2).all(|w| w[1] <= w[0]), "{name}");
        assert_eq!(*result.history.last().unwrap(), result.fun);
    }
    // A cost whose only good point is x0: every later point is worse, x0 comes back.
    let x0 = [0.25, -0.5];
    for (name, run) in optimisers() {
        let mut cost = |x: &[f64]| if x == x0 { 0.0 } else { 1.0 + x[0].abs() };
        let result = run(&mut cost, &x0, None, 0, Projection::None).unwrap();
        assert_eq!((result.x.as_slice(), result.fun), (x0.as_slice(), 0.0), "{name}");
    }
}

#[test]
fn every_evaluated_point_respects_the_bounds() {
    // The unconstrained optimum (1, …) lies outside the box, so the swarm presses on it.
    let bounds = Bounds::new(vec![-0.5, -0.5, 0.0], vec![0.2, 0.5, 0.0]).unwrap();
    for (name, run) in optimisers() {
        for x0 in [[0.0, 0.0, 0.0], [5.0, -5.0, 3.0]] {
            let mut first = None;
            let mut outside = 0;
            let mut cost = |x: &[f64]| {
                first.get_or_insert_with(|| x.to_vec());
                outside += usize::from(!bounds.contains(x));
                sphere_at(&[1.0, 0.3, 1.0])(x).unwrap()
            };
            let result = run(&mut cost, &x0, Some(&bounds), 2, Projection::None).unwrap();
            assert_eq!(outside, 0, "{name}");
            assert!(bounds.contains(&result.x));
            // x0 itself is clipped before it is evaluated.
            let mut clipped = x0.to_vec();
            bounds.clip(&mut clipped);
            assert_eq!(first.unwrap(), clipped);
            if x0 == [0.0; 3] {
                assert!(
                    (result.x[0] - 0.2).abs() < 1e-6 && (result.x[1] - 0.3).abs() < 1e-3,
                    "{name}: {:?}",
                    result.x
                );
            } else if name == "PSO" {
                // A bounded PSO run starts uniformly in the box (member 0 at the clipped
                // x0), so it finds the optimum from a start far outside too.
                assert!((result.x[1] - 0.3).abs() < 1e-3, "{name}: {:?}", result.x);
            } else {
                // The literal PIO start: far outside the box the whole initial swarm clips
                // onto one corner, so nothing ever moves.
                assert_eq!(result.x, clipped, "{name}");
            }
        }
    }
}

#[test]
fn unit_sphere_projection_keeps_every_evaluated_point_on_the_sphere() {
    // Cost (1 − u·d)/2 ∈ [0, 1], the shape of the controller's direction search.
    let d = [-0.5, 0.6, (1.0f64 - 0.25 - 0.36).sqrt()];
    for (name, run) in optimisers() {
        for x0 in [[1.0, 0.0, 0.0], [3.0, 4.0, 0.0], [0.0, 0.0, 0.0]] {
            let mut worst = 0.0f64;
            let mut cost = |u: &[f64]| {
                worst = worst.max((u.iter().map(|v| v * v).sum::<f64>().sqrt() - 1.0).abs());
                (1.0 - u.iter().zip(&d).map(|(a, b)| a * b).sum::<f64>()) / 2.0
            };
            let result = run(&mut cost, &x0, None, 9, Projection::UnitSphere).unwrap();
            assert!(worst < 1e-15, "{name}: |u| off by {worst}");
            assert!(result.fun < 1e-9, "{name} from {x0:?}: {}", result.fun);
        }
    }
    // With bounds the clip comes last: the bounds hold even where the sphere cannot.
    let bounds = Bounds::new(vec![0.0, 0.0], vec![0.5, 0.5]).unwrap();
    for (name, run) in optimisers() {
        let mut cost = |u: &[f64]| {
            assert!(bounds.contains(u), "{name}: {u:?}");
            u[0]
        };
        run(&mut cost, &[1.0, 1.0], Some(&bounds), 0, Projection::UnitSphere).unwrap();
    }
}

#[test]
fn a_cost_error_stops_the_run_at_once_and_comes_back_unchanged() {
    #[derive(Debug, PartialEq)]
    struct Refused(usize);
    for stop_at in [1, 20, 21, 2021, 2116, 2269] {
        for variant in [PioVariant::Improved, PioVariant::Canonical] {
            let params = PioParams { variant, ..PioParams::literal(PioVariant::Improved) };
            if stop_at > pio_evaluations(&params) {
                continue;
            }
            let mut calls = 0;
            let cost = |x: &[f64]| {
                calls += 1;
                if calls == stop_at {
                    Err(Refused(calls))
                } else {
                    Ok(x.iter().map(|v| v * v).sum())
                }
            };
            let outcome = pio_minimize(cost, &[1.0, 1.0], &params, None, 0);
            assert_eq!(outcome, Err(OptimizeError::Cost(Refused(stop_at))));
            assert_eq!(calls, stop_at, "no evaluation after the error");
        }
        let mut calls = 0;
        let cost = |_: &[f64]| {
            calls += 1;
            if calls == stop_at {
                Err(Refused(calls))
            } else {
                Ok(1.0)
            }
        };
        let outcome = pso_minimize(cost, &[1.0, 1.0], &PsoParams::default(), None, 0);
        assert_eq!(outcome, Err(OptimizeError::Cost(Refused(stop_at))));
        assert_eq!(calls, stop_at);
    }
}

#[test]
fn a_non_finite_cost_is_an_error_naming_the_point() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (name, run) in optimisers() {
            let mut calls = 0;
            let mut at = Vec::new();
            let mut cost = |x: &[f64]| {
                calls += 1;
                if calls == 30 {
                    at = x.to_vec();
                    bad
                } else {
                    x[0] * x[0]
                }
            };
            match run(&mut cost, &[1.0, 2.0], None, 0, Projection::None) {
                Err(OptimizeError::NonFinite { x, value }) => {
                    assert_eq!(x, at, "{name}");
                    assert_eq!(value.to_bits(), bad.to_bits());
                }
                other => panic!("{name}: {other:?}"),
            }
            assert_eq!(calls, 30);
        }
    }
    let err: OptimizeError<Infallible> = OptimizeError::NonFinite { x: vec![0.5, 1.0], value: f64::NAN };
    assert_eq!(err.to_string(), "the cost function returned NaN at x = [0.5, 1.0]");
}

#[test]
fn invalid_inputs_are_rejected_before_any_evaluation() {
    let no_calls = |_: &[f64]| -> Result<f64, Infallible> { panic!("must not be evaluated") };
    let invalid = |outcome: Outcome| match outcome {
        Err(OptimizeError::Invalid(e)) => e,
        other => panic!("{other:?}"),
    };
    let pio = |x0: &[f64], params: &PioParams, bounds: Option<&Bounds>| {
        invalid(pio_minimize(no_calls, x0, params, bounds, 0))
    };
    let pso = |x0: &[f64], params: &PsoParams, bounds: Option<&Bounds>| {
        invalid(pso_minimize(no_calls, x0, params, bounds, 0))
    };
    let defaults = PioParams::literal(PioVariant::Improved);
    assert!(pio(&[], &defaults, None).to_string().contains("x0"));
    assert!(matches!(
        pio(&[0.0, f64::NAN], &defaults, None),
        FsapioError::NonFinite { name: "x0", row: 1, .. }
    ));
    assert!(matches!(
        pso(&[f64::INFINITY], &PsoParams::default(), None),
        FsapioError::NonFinite { name: "x0", .. }
    ));
    let bounds = Bounds::new(vec![0.0; 3], vec![1.0; 3]).unwrap();
    let err = pio(&[0.0, 0.0], &defaults, Some(&bounds));
    assert_eq!(
        err.to_string(),
        "bounds has shape (3, 2); expected (2, 2), one (lower, upper) pair per component of x0"
    );
    assert!(pso(&[0.0, 0.0], &PsoParams::default(), Some(&bounds)).to_string().contains("bounds"));
    let err = pio(&[0.0], &PioParams { population: 2, ..defaults }, None);
    assert_eq!(
        err.to_string(),
        "population must be >= 3 for the improved variant (its ring needs three pigeons); got 2"
    );
    assert!(pio(&[0.0], &PioParams { population: 0, ..PioParams::literal(PioVariant::Canonical) }, None)
        .to_string()
        .contains("population"));
    assert!(pso(&[0.0], &PsoParams { population: 0, ..PsoParams::default() }, None)
        .to_string()
        .contains("population"));
    assert!(pio(&[0.0], &PioParams { map_compass_factor: f64::NAN, ..defaults }, None)
        .to_string()
        .contains("map_compass_factor"));
    assert!(pso(&[0.0], &PsoParams { init_spread: -0.1, ..PsoParams::default() }, None)
        .to_string()
        .contains("init_spread"));
}

#[test]
fn zero_iterations_evaluate_the_initial_swarm_only() {
    let params =
        PioParams { map_compass_iters: 0, landmark_iters: 0, ..PioParams::literal(PioVariant::Improved) };
    let (result, calls) = pio_calls(&params);
    assert_eq!((calls, result.iterations, result.history.len()), (20, 0, 0));
    let pso = PsoParams { iters: 0, ..PsoParams::default() };
    let result = pso_minimize(sphere_at(&[1.0]), &[0.0], &pso, None, 0).unwrap();
    assert_eq!((result.nfev, result.iterations), (20, 0));
}

#[test]
fn negative_costs_are_handled_by_the_shifted_landmark_weights() {
    // The sphere lowered by c: all costs negative (c = 100), or straddling 0 when the
    // landmark phase starts (c = 5e-5), where the paper's 1/(f + ε) would change sign
    // or blow up. With only 20 map-and-compass iterations the swarm is still spread,
    // so the landmark phase has work to do. (After the shift the best survivor weighs
    // 1/ε, as a zero cost does in the paper's formula, so canonical PIO's single
    // centre is the best pigeon itself and cannot improve on it.)
    let target = [0.3, -0.6];
    for lowering in [100.0, 5e-5] {
        for variant in [PioVariant::Improved, PioVariant::Canonical] {
            let params =
                PioParams { variant, map_compass_iters: 20, ..PioParams::literal(PioVariant::Improved) };
            let cost = |x: &[f64]| sphere_at(&target)(x).map(|f| f - lowering);
            let result = pio_minimize(cost, &[0.0, 0.0], &params, None, 4).unwrap();
            assert!(result.x.iter().all(|v| v.is_finite()));
            if variant == PioVariant::Improved {
                // The ring centres of the non-best pigeons are not the best pigeon.
                assert!(
                    result.fun < result.history[19],
                    "c = {lowering}: the landmark phase found better points"
                );
            }
            assert!(result.fun + lowering < 1e-4, "{variant:?}, c = {lowering}: {}", result.fun);
        }
    }
}
