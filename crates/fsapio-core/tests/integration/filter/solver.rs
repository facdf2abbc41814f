//! The safety filter's QP solver against Clarabel (an interior-point conic solver) on
//! random instances: feasible and infeasible, with the degenerate cases drawn on
//! purpose (duplicated and opposite planes, â already feasible, the optimum on the
//! ball, planes tangent to the ball, no constraint at all).
#![allow(non_snake_case)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus,
    SupportedConeT::{NonnegativeConeT, SecondOrderConeT},
};
use fsapio_core::filter::{solve, HalfSpace};
use fsapio_core::Vector;
use proptest::prelude::*;

/// Tight tolerances; `relaxed` gives Clarabel's defaults (1e-8), the retry when the
/// tight ones stall on a degenerate instance.
fn settings_with(relaxed: bool) -> clarabel::solver::DefaultSettings<f64> {
    settings_full(relaxed, false)
}

fn settings_full(relaxed: bool, equilibrate: bool) -> clarabel::solver::DefaultSettings<f64> {
    let tol = if relaxed { 1e-8 } else { 1e-12 };
    DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(tol)
        .tol_gap_rel(tol)
        .tol_feas(tol)
        .tol_infeas_abs(1e-10)
        .tol_infeas_rel(1e-10)
        .max_iter(400)
        // Clarabel 0.11's equilibration stalls (MaxIterations, objective off by 1e2) on
        // instances whose planes all lie far outside the ball; these problems are well
        // scaled already.
        .equilibrate_enable(equilibrate)
        .build()
        .unwrap()
}

fn settings() -> clarabel::solver::DefaultSettings<f64> {
    settings_with(false)
}

/// Dense rows → CSC.
fn csc(rows: &[Vec<f64>], ncols: usize) -> CscMatrix<f64> {
    let m = rows.len();
    let mut colptr = vec![0];
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    for c in 0..ncols {
        for (r, row) in rows.iter().enumerate() {
            if row[c] != 0.0 {
                rowval.push(r);
                nzval.push(row[c]);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, ncols, colptr, rowval, nzval)
}

/// Clarabel on `min ‖a − â‖² s.t. n·a ≤ b, ‖a‖ ≤ r`: (status, a, ‖a − â‖²).
fn clarabel_qp(target: Vector, hs: &[HalfSpace], radius: f64) -> (SolverStatus, Vector, f64) {
    let first = clarabel_qp_with(target, hs, radius, false);
    if matches!(
        first.0,
        SolverStatus::MaxIterations | SolverStatus::InsufficientProgress | SolverStatus::NumericalError
    ) {
        let second = clarabel_qp_with(target, hs, radius, true);
        if matches!(
            second.0,
            SolverStatus::MaxIterations | SolverStatus::InsufficientProgress | SolverStatus::NumericalError
        ) {
            return clarabel_qp_full(target, hs, radius, settings_full(true, true));
        }
        return second;
    }
    first
}

fn clarabel_qp_with(
    target: Vector,
    hs: &[HalfSpace],
    radius: f64,
    relaxed: bool,
) -> (SolverStatus, Vector, f64) {
    clarabel_qp_full(target, hs, radius, settings_with(relaxed))
}

fn clarabel_qp_full(
    target: Vector,
    hs: &[HalfSpace],
    radius: f64,
    settings: clarabel::solver::DefaultSettings<f64>,
) -> (SolverStatus, Vector, f64) {
    let P = csc(&[vec![2.0, 0.0, 0.0], vec![0.0, 2.0, 0.0], vec![0.0, 0.0, 2.0]], 3);
    let q = [-2.0 * target.x, -2.0 * target.y, -2.0 * target.z];
    let mut rows: Vec<Vec<f64>> = hs.iter().map(|h| vec![h.normal.x, h.normal.y, h.normal.z]).collect();
    let mut b: Vec<f64> = hs.iter().map(|h| h.offset).collect();
    // s = b − A a ∈ SOC(4) with s = (r, a): rows (0, −I), b = (r, 0).
    rows.push(vec![0.0; 3]);
    b.push(radius);
    for k in 0..3 {
        let mut row = vec![0.0; 3];
        row[k] = -1.0;
        rows.push(row);
        b.push(0.0);
    }
    let cones = [NonnegativeConeT(hs.len()), SecondOrderConeT(4)];
    let A = csc(&rows, 3);
    let mut solver = DefaultSolver::new(&P, &q, &A, &b, &cones, settings).unwrap();
    solver.solve();
    let x = &solver.solution.x;
    let a = Vector::new(x[0], x[1], x[2]);
    (solver.solution.status, a, (a - target).norm_squared())
}

/// Clarabel on the least-maximal-violation LP `min t s.t. n̂·a − b̂ ≤ t, ‖a‖ ≤ r`.
fn clarabel_min_violation(hs: &[HalfSpace], radius: f64) -> Option<f64> {
    if hs.is_empty() {
        return Some(f64::NEG_INFINITY);
    }
    let P = CscMatrix::<f64>::zeros((4, 4));
    let q = [0.0, 0.0, 0.0, 1.0];
    let mut rows = Vec::new();
    let mut b = Vec::new();
    for h in hs {
        let len = h.normal.norm();
        rows.push(vec![h.normal.x / len, h.normal.y / len, h.normal.z / len, -1.0]);
        b.push(h.offset / len);
    }
    // t ≥ −r − min b̂ − 1, never binding (every violation is ≥ −r − b̂ₖ on the ball), keeps
    // the interior-point iteration bounded when all planes lie far from the ball.
    let floor = -radius - b.iter().copied().fold(f64::INFINITY, f64::min) - 1.0;
    rows.push(vec![0.0, 0.0, 0.0, -1.0]);
    b.push(-floor);
    rows.push(vec![0.0; 4]);
    b.push(radius);
    for k in 0..3 {
        let mut row = vec![0.0; 4];
        row[k] = -1.0;
        rows.push(row);
        b.push(0.0);
    }
    let cones = [NonnegativeConeT(hs.len() + 1), SecondOrderConeT(4)];
    let A = csc(&rows, 4);
    let mut solver = DefaultSolver::new(&P, &q, &A, &b, &cones, settings()).unwrap();
    solver.solve();
    if !matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        solver = DefaultSolver::new(&P, &q, &A, &b, &cones, settings_full(true, true)).unwrap();
        solver.solve();
    }
    if matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        Some(solver.solution.x[3])
    } else {
        None
    }
}

fn unit_vector() -> impl Strategy<Value = Vector> {
    (0.0..std::f64::consts::TAU, -1.0f64..1.0).prop_map(|(phi, z)| {
        let s = (1.0 - z * z).sqrt();
        Vector::new(s * phi.cos(), s * phi.sin(), z)
    })
}

/// An instance: (â, half-spaces, r). `kind` picks the family:
/// 0 random offsets (mostly infeasible at many planes), 1 offsets ≥ 0 (feasible: the
/// origin satisfies all), 2 as 1 with duplicated/opposite/tangent planes, 3 â inside.
fn instance() -> impl Strategy<Value = (Vector, Vec<HalfSpace>, f64)> {
    (
        0usize..4,
        0.5f64..20.0,
        unit_vector(),
        0.0f64..3.0,
        prop::collection::vec((unit_vector(), 0.1f64..5.0, -1.0f64..1.5, 0usize..6), 0..=30),
    )
        .prop_map(|(kind, radius, dir, reach, raw)| {
            let target = dir * (radius * reach);
            let mut hs: Vec<HalfSpace> = Vec::with_capacity(raw.len());
            for (n, scale, u, degenerate) in raw {
                let offset = match kind {
                    0 => u * radius,
                    1 | 2 => u.abs() * radius,
                    _ => n.dot(&target) + u.abs() * radius,
                };
                let mut h = HalfSpace { normal: n * scale, offset: offset * scale };
                if kind == 2 && !hs.is_empty() {
                    let prev = hs[hs.len() - 1];
                    match degenerate {
                        0 => h = prev,                                                               // duplicate
                        1 => h = HalfSpace { normal: prev.normal * 2.0, offset: prev.offset * 2.0 }, // same, scaled
                        2 => h = HalfSpace { normal: -prev.normal, offset: prev.offset.abs() }, // opposite (slab)
                        3 => h = HalfSpace { normal: n, offset: radius }, // tangent to the ball
                        _ => {}
                    }
                }
                hs.push(h);
            }
            (target, hs, radius)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

    #[test]
    fn matches_clarabel((target, hs, radius) in instance()) {
        let ours = solve(target, &hs, radius);
        prop_assert!(ours.point.norm() <= radius * (1.0 + 1e-12) + 1e-12);
        // An instance the oracle cannot solve (no status Solved after retries with
        // looser tolerances and with equilibration) is rejected, not judged; proptest
        // fails the run if more than its global reject limit (1 024 of 10 000) are.
        let t_star = clarabel_min_violation(&hs, radius);
        prop_assume!(t_star.is_some());
        let t_star = t_star.unwrap();
        let (status, a, objective) = clarabel_qp(target, &hs, radius);
        prop_assume!(!matches!(status, SolverStatus::MaxIterations | SolverStatus::InsufficientProgress | SolverStatus::NumericalError));
        if t_star < -1e-6 {
            prop_assert!(ours.feasible, "feasible by Clarabel (t* = {t_star}), ours says infeasible");
            prop_assert!(matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved), "{status:?}");
            prop_assert!(ours.max_violation <= 1e-9, "violation {}", ours.max_violation);
            let ours_objective = (ours.point - target).norm_squared();
            // Within 1e-6 of Clarabel's, or below it while feasible (checked above): a
            // feasible point cannot beat the optimum, so then Clarabel's is the inexact one
            // (seen only after its retry with default 1e-8 tolerances).
            prop_assert!(ours_objective <= objective + 1e-6 * objective.max(1.0),
                "objective {ours_objective} vs {objective}");
            // The objective is 2-strongly convex, so for the optimum x* and any feasible x,
            // ‖x − x*‖² ≤ f(x) − f(x*). Where Clarabel's point is more than 1e-6 away
            // from ours (its interior-point accuracy on the point is about the square root
            // of its gap tolerance on degenerate instances), ours must be feasible with an
            // objective no larger than Clarabel's: then ours is the nearer to x*.
            if (ours.point - a).norm() > 1e-6 * radius.max(1.0) {
                prop_assert!(ours_objective <= objective + 1e-9 * objective.max(1.0),
                    "point {:?} vs {:?}, objective {ours_objective} vs {objective}", ours.point, a);
            }
        } else if t_star > 1e-6 {
            prop_assert!(!ours.feasible, "infeasible by Clarabel (t* = {t_star}), ours says feasible");
            prop_assert!(matches!(status, SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible),
                "{status:?}");
            prop_assert!((ours.max_violation - t_star).abs() <= 1e-6 * t_star.max(1.0),
                "least maximal violation {} vs {t_star}", ours.max_violation);
        } else {
            // At the edge of feasibility: the point is at worst the least violation.
            prop_assert!(ours.max_violation <= t_star.max(0.0) + 1e-6);
        }
    }
}

#[test]
fn no_constraint_clips_to_the_ball() {
    let s = solve(Vector::new(30.0, 40.0, 0.0), &[], 10.0);
    assert!(s.feasible);
    assert!((s.point - Vector::new(6.0, 8.0, 0.0)).norm() < 1e-12);
    let inside = Vector::new(1.0, 2.0, 3.0);
    assert_eq!(solve(inside, &[], 10.0).point, inside);
}

#[test]
fn a_feasible_target_is_returned_unchanged() {
    let target = Vector::new(1.0, -2.0, 0.5);
    let hs =
        [HalfSpace { normal: Vector::x(), offset: 3.0 }, HalfSpace { normal: -Vector::y(), offset: 2.5 }];
    let s = solve(target, &hs, 10.0);
    assert_eq!(s.point, target);
    assert!(s.feasible && s.max_violation == 0.0);
}

#[test]
fn opposite_parallel_planes_that_do_not_overlap_are_infeasible_with_half_the_gap() {
    // x ≤ −1 and −x ≤ −1 (x ≥ 1): gap 2, least maximal violation 1 at x = 0.
    let hs =
        [HalfSpace { normal: Vector::x(), offset: -1.0 }, HalfSpace { normal: -Vector::x(), offset: -1.0 }];
    let s = solve(Vector::new(5.0, 3.0, 0.0), &hs, 10.0);
    assert!(!s.feasible);
    assert!((s.max_violation - 1.0).abs() < 1e-12, "{}", s.max_violation);
    assert!(s.point.x.abs() < 1e-12);
}

#[test]
fn a_zero_normal_with_a_negative_offset_is_infeasible() {
    let hs = [HalfSpace { normal: Vector::zeros(), offset: -2.0 }];
    let s = solve(Vector::new(1.0, 0.0, 0.0), &hs, 10.0);
    assert!(!s.feasible);
    assert_eq!(s.max_violation, 2.0);
    assert_eq!(s.point, Vector::new(1.0, 0.0, 0.0));
}
