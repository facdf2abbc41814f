//! Property tests of the invariances of the safety indicators, the PCA score and the
//! neighbour search (public API of `fsapio_core` only).
//!
//! * Relabelling the drones permutes every indicator column.
//! * Translating, rotating or mirroring the formation leaves every indicator unchanged.
//! * Scaling positions, R and d0 by c scales each indicator by a known power of c.
//! * The indicators equal a direct, loop-by-loop transcription of docs/method.md §1.
//! * `pca_score` is in [0, 1], permutes with the rows, ignores a positive affine
//!   change of any column, agrees with `SafetyModel::fit(..).score(..)` and with a
//!   transcription of docs/method.md §2 on nalgebra's eigensolver.
//!
//! The neighbour-search properties are in `world/neighbors.rs`.
//!
//! Floating-point boundary effects are kept out by construction, so that tolerances
//! can be tight (1e-9 relative): random formations are rejected when a pair is closer
//! than 1 m (so the 0.1 m floor never matters, even after scaling by c ≥ 0.2), or
//! within 1 % of R or d0 (so no pair changes side under a transformation, and the
//! cancellation in `1/d − 1/R` and `1/d − 1/d0` stays small), or, with a cap, when a
//! drone has two neighbours at nearly equal distances (so rounding cannot change
//! which are kept). Comparisons are relative to the larger of the two values and the
//! column's largest magnitude, because a value that cancels to near 0 (a closing speed,
//! a balanced repulsion) carries the rounding of its terms.

use fsapio_core::{
    compute_indicators, pca_score, IndicatorParams, Indicators, RowMajor, RowMajorView, SafetyModel, Vector,
    INDICATOR_NAMES,
};
use nalgebra::Rotation3;
use proptest::collection::vec;
use proptest::prelude::*;

/// Relative tolerance of the indicator comparisons.
const RTOL: f64 = 1e-9;
/// Relative distance margin around R and d0 (see the module docs). It also bounds the
/// cancellation in `1/d − 1/R` and `1/d − 1/d0`: their relative rounding error is about
/// (δd/d)/margin, with δd/d ≈ 3e-13 after a 1e5 m translation, so 1e-2 keeps it ≲ 3e-11.
const BOUNDARY_MARGIN: f64 = 1e-2;
/// With a cap, a drone's distances must differ by this much relative (ranking stable).
const TIE_MARGIN: f64 = 1e-6;
/// No pair of a random formation is closer than this, m.
const MIN_SEPARATION: f64 = 1.0;

/// Cases per property: the given number in release mode (the project runs its tests
/// with `--release`; the whole file then takes a few seconds), a 32nd in a debug build.
const fn cases(release: u32) -> u32 {
    if cfg!(debug_assertions) {
        release / 32
    } else {
        release
    }
}

// ------------------------------------------------------------------ generators

#[derive(Debug, Clone)]
struct Swarm {
    positions: Vec<Vector>,
    velocities: Vec<Vector>,
    params: IndicatorParams,
}

fn point(half: f64) -> impl Strategy<Value = Vector> {
    (-half..half, -half..half, -half..half).prop_map(|(x, y, z)| Vector::new(x, y, z))
}

fn params() -> impl Strategy<Value = IndicatorParams> {
    let cap = prop_oneof![3 => Just(None), 1 => (1usize..5).prop_map(Some)];
    (100.0..500.0f64, 1.0..3.0f64, 1.0..30.0f64, 50.0..600.0f64, cap).prop_map(
        |(perception_radius, tau, k_r, d0, max_neighbors)| IndicatorParams {
            perception_radius,
            tau,
            k_r,
            d0,
            max_neighbors,
            ..IndicatorParams::default()
        },
    )
}

/// 2–14 drones in a cube of half-width 100–800 m (from dense, everyone sees everyone,
/// to sparse, with isolated drones), velocities up to 15 m/s per axis; only
/// [`well_separated`] formations.
fn swarm() -> impl Strategy<Value = Swarm> {
    (2usize..=14, 100.0..800.0f64, params())
        .prop_flat_map(|(n, half, params)| {
            (vec(point(half), n), vec(point(15.0), n)).prop_map(move |(positions, velocities)| Swarm {
                positions,
                velocities,
                params,
            })
        })
        .prop_filter("a distance near 0, R or d0, or a tie under a cap", well_separated)
}

/// A swarm together with a permutation of its drones.
fn swarm_and_permutation() -> impl Strategy<Value = (Swarm, Vec<usize>)> {
    swarm().prop_flat_map(|s| {
        let n = s.positions.len();
        (Just(s), Just((0..n).collect::<Vec<_>>()).prop_shuffle())
    })
}

/// True when no pairwise distance is near a discontinuity (see the module docs).
fn well_separated(s: &Swarm) -> bool {
    let (r, d0) = (s.params.perception_radius, s.params.d0);
    let p = &s.positions;
    for i in 0..p.len() {
        let mut d2s = Vec::with_capacity(p.len());
        for j in 0..p.len() {
            if i == j {
                continue;
            }
            let d = (p[i] - p[j]).norm();
            if d < MIN_SEPARATION
                || (d - r).abs() <= BOUNDARY_MARGIN * r
                || (d - d0).abs() <= BOUNDARY_MARGIN * d0
            {
                return false;
            }
            d2s.push(d * d);
        }
        if s.params.max_neighbors.is_some() {
            d2s.sort_by(f64::total_cmp);
            if d2s.windows(2).any(|w| w[1] - w[0] <= TIE_MARGIN * w[1]) {
                return false;
            }
        }
    }
    true
}

fn indicators(s: &Swarm) -> Indicators {
    compute_indicators(&s.positions, &s.velocities, &s.params).expect("valid inputs")
}

fn columns(ind: &Indicators) -> Vec<Vec<f64>> {
    (0..INDICATOR_NAMES.len()).map(|k| ind.column(k).to_vec()).collect()
}

/// `|a − b| ≤ rtol · max(|a|, |b|, scale)`.
fn close(a: f64, b: f64, scale: f64, rtol: f64) -> bool {
    (a - b).abs() <= rtol * a.abs().max(b.abs()).max(scale)
}

/// Every column of `actual` equals `expected` (column-major) within [`RTOL`].
fn check_columns(expected: &[Vec<f64>], actual: &Indicators) -> Result<(), TestCaseError> {
    for (k, name) in INDICATOR_NAMES.iter().enumerate() {
        let want = &expected[k];
        let got = actual.column(k);
        prop_assert_eq!(got.len(), want.len());
        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..want.len() {
            prop_assert!(
                close(got[i], want[i], scale, RTOL),
                "{} of drone {}: got {:e}, expected {:e} (column scale {:e})",
                name,
                i,
                got[i],
                want[i],
                scale
            );
        }
    }
    Ok(())
}

/// The columns and the two formation-level values agree within [`RTOL`].
fn check_same(expected: &Indicators, actual: &Indicators) -> Result<(), TestCaseError> {
    check_columns(&columns(expected), actual)?;
    let pe = expected.max_potential_energy;
    prop_assert!(close(actual.max_potential_energy, pe, 0.0, RTOL), "max_potential_energy");
    let mc = expected.mean_clustering;
    prop_assert!(close(actual.mean_clustering, mc, 0.0, RTOL), "mean_clustering");
    Ok(())
}

// ------------------------------------------------------------------ oracle

/// A direct transcription of docs/method.md §1 (no floor: the generators keep d ≥ 1 m),
/// with the crate's documented cap: the k nearest by (d², index), and clustering's
/// `h ∈ N_j` read in j's capped list.
fn oracle(s: &Swarm) -> Vec<Vec<f64>> {
    let (p, v, prm) = (&s.positions, &s.velocities, &s.params);
    let n = p.len();
    let dist = |i: usize, j: usize| (p[i] - p[j]).norm();
    let lists: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            let mut list: Vec<usize> =
                (0..n).filter(|&j| j != i && dist(i, j) <= prm.perception_radius).collect();
            if let Some(k) = prm.max_neighbors {
                list.sort_by(|&a, &b| dist(i, a).total_cmp(&dist(i, b)).then(a.cmp(&b)));
                list.truncate(k);
            }
            list
        })
        .collect();
    let mut out = vec![vec![0.0; n]; INDICATOR_NAMES.len()];
    for i in 0..n {
        let nbrs = &lists[i];
        if nbrs.is_empty() {
            continue;
        }
        let mut approach = f64::NEG_INFINITY;
        let (mut energy, mut strength) = (0.0, 0.0);
        let mut force = Vector::zeros();
        let mut max_force = 0.0f64;
        for &j in nbrs {
            let d = dist(i, j);
            approach = approach.max((v[i] - v[j]).dot(&(p[j] - p[i])) / d);
            energy += (1.0 / d - 1.0 / prm.perception_radius).powf(prm.tau);
            strength += 1.0 / d;
            if d < prm.d0 {
                let magnitude = prm.k_r * (1.0 / d - 1.0 / prm.d0) / (d * d);
                force += magnitude * (p[i] - p[j]) / d;
                max_force = max_force.max(magnitude);
            }
        }
        let k = nbrs.len();
        let mut clustering = 0.0;
        if k >= 2 {
            let mut triangles = 0.0;
            for &j in nbrs {
                for &h in nbrs {
                    if h != j && lists[j].contains(&h) {
                        triangles += (1.0 / dist(i, j) + 1.0 / dist(i, h)) / 2.0;
                    }
                }
            }
            clustering = triangles / (strength * (k as f64 - 1.0));
        }
        let row =
            [approach, energy, force.norm(), max_force, k as f64, strength, strength / n as f64, clustering];
        for (column, value) in out.iter_mut().zip(row) {
            column[i] = value;
        }
    }
    out
}

// ------------------------------------------------------------------ indicators

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(2048)))]

    #[test]
    fn indicators_match_a_transcription_of_the_spec(s in swarm()) {
        check_columns(&oracle(&s), &indicators(&s))?;
    }

    #[test]
    fn permuting_drones_permutes_every_column((s, perm) in swarm_and_permutation()) {
        let before = indicators(&s);
        // Drone k of the relabelled swarm is drone perm[k] of the original.
        let relabelled = Swarm {
            positions: perm.iter().map(|&i| s.positions[i]).collect(),
            velocities: perm.iter().map(|&i| s.velocities[i]).collect(),
            params: s.params,
        };
        let expected: Vec<Vec<f64>> =
            columns(&before).iter().map(|c| perm.iter().map(|&i| c[i]).collect()).collect();
        let after = indicators(&relabelled);
        check_columns(&expected, &after)?;
        prop_assert!(close(after.max_potential_energy, before.max_potential_energy, 0.0, RTOL));
        prop_assert!(close(after.mean_clustering, before.mean_clustering, 0.0, RTOL));
    }

    #[test]
    fn translating_the_formation_changes_nothing(
        s in swarm(),
        shift in point(1e5),
        velocity_shift in point(20.0),
    ) {
        // A common velocity offset is a Galilean boost: relative velocities are unchanged.
        let moved = Swarm {
            positions: s.positions.iter().map(|p| p + shift).collect(),
            velocities: s.velocities.iter().map(|v| v + velocity_shift).collect(),
            params: s.params,
        };
        check_same(&indicators(&s), &indicators(&moved))?;
    }

    #[test]
    fn rotating_or_mirroring_the_formation_changes_nothing(
        s in swarm(),
        angles in (-3.2..3.2f64, -1.6..1.6f64, -3.2..3.2f64),
        mirror in any::<bool>(),
    ) {
        let rotation = Rotation3::from_euler_angles(angles.0, angles.1, angles.2);
        let turn = |x: &Vector| {
            let y = rotation * x;
            if mirror { Vector::new(-y.x, y.y, y.z) } else { y }
        };
        let turned = Swarm {
            positions: s.positions.iter().map(turn).collect(),
            velocities: s.velocities.iter().map(turn).collect(),
            params: s.params,
        };
        check_same(&indicators(&s), &indicators(&turned))?;
    }

    #[test]
    fn scaling_lengths_scales_each_indicator_by_its_power_of_c(s in swarm(), c in 0.2..10.0f64) {
        let scaled = Swarm {
            positions: s.positions.iter().map(|p| p * c).collect(),
            velocities: s.velocities.clone(),
            params: IndicatorParams {
                perception_radius: s.params.perception_radius * c,
                d0: s.params.d0 * c,
                ..s.params
            },
        };
        // approach_rate, E ~ d^-τ, |F| and max F ~ d^-3, degree, s ~ d^-1, s/N, clustering.
        let powers = [0.0, -s.params.tau, -3.0, -3.0, 0.0, -1.0, -1.0, 0.0];
        let before = indicators(&s);
        let expected: Vec<Vec<f64>> = columns(&before)
            .iter()
            .zip(powers)
            .map(|(column, power)| column.iter().map(|x| x * c.powf(power)).collect())
            .collect();
        let after = indicators(&scaled);
        check_columns(&expected, &after)?;
        let pe = before.max_potential_energy * c.powf(-s.params.tau);
        prop_assert!(close(after.max_potential_energy, pe, 0.0, RTOL));
        prop_assert!(close(after.mean_clustering, before.mean_clustering, 0.0, RTOL));
    }
}

// ------------------------------------------------------------------ PCA score

#[derive(Debug, Clone)]
struct Matrix {
    data: Vec<f64>,
    rows: usize,
    cols: usize,
}

impl Matrix {
    fn view(&self) -> RowMajorView<'_> {
        RowMajorView::new(&self.data, self.rows, self.cols).expect("consistent shape")
    }
}

/// K×M matrices (K 2–40, M 1–8) of values in ±100; column 0 is constant one time in
/// four (a column without information).
fn matrix() -> impl Strategy<Value = Matrix> {
    (2usize..=40, 1usize..=8, any::<bool>(), any::<bool>()).prop_flat_map(|(rows, cols, c1, c2)| {
        let constant_first = c1 && c2 && cols > 1;
        (vec(-100.0..100.0f64, rows * cols), -100.0..100.0f64).prop_map(move |(mut data, value)| {
            if constant_first {
                data.iter_mut().step_by(cols).for_each(|x| *x = value);
            }
            Matrix { data, rows, cols }
        })
    })
}

/// A matrix and a threshold μ whose fitted frame is [`well_conditioned`].
fn conditioned_matrix() -> impl Strategy<Value = (Matrix, f64)> {
    (matrix(), 0.5..0.99f64).prop_filter("an ill-conditioned PCA frame", |(m, mu)| {
        well_conditioned(&SafetyModel::fit(m.view(), *mu).expect("a valid matrix"))
    })
}

fn conditioned_matrix_and_permutation() -> impl Strategy<Value = (Matrix, f64, Vec<usize>)> {
    conditioned_matrix().prop_flat_map(|(m, mu)| {
        let k = m.rows;
        (Just(m), Just(mu), Just((0..k).collect::<Vec<_>>()).prop_shuffle())
    })
}

/// True when the fitted frame is far from every discontinuity of the score: distinct
/// eigenvalues up to M', the cumulative variance clear of μ on both sides of M' (M' is
/// recomputed here from γ, not read from the model), component sums clear of 0
/// (orientation), and a raw-score range clear of 0.
fn well_conditioned(model: &SafetyModel) -> bool {
    const GAP: f64 = 1e-4;
    let ratio = &model.explained_variance_ratio;
    let mu = model.variance_threshold;
    let cumulative = |c: usize| ratio[..c].iter().sum::<f64>();
    let Some(kept) = (1..=ratio.len()).find(|&c| cumulative(c) >= mu) else {
        return false;
    };
    let gaps_ok = (0..kept).all(|k| k + 1 >= ratio.len() || ratio[k] - ratio[k + 1] > GAP);
    let threshold_ok =
        cumulative(kept - 1) < mu - GAP && (cumulative(kept) > mu + GAP || kept == ratio.len());
    let orientation_ok = model.loadings.iter().all(|v| v.iter().sum::<f64>().abs() > GAP);
    gaps_ok && threshold_ok && orientation_ok && model.score_max - model.score_min > 1e-3
}

/// docs/method.md §2 steps 1–6 transcribed with nalgebra's eigensolver (the crate uses faer's):
/// the column stds (ddof = 1) and the per-snapshot scores of `m`.
fn pca_oracle(m: &Matrix, mu: f64) -> (Vec<f64>, Vec<f64>) {
    let (k, cols) = (m.rows, m.cols);
    let y = nalgebra::DMatrix::from_row_slice(k, cols, &m.data);
    let mut z = y.clone();
    let mut stds = vec![0.0; cols];
    for j in 0..cols {
        let column = y.column(j);
        let mean = column.mean();
        let std = (column.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k as f64 - 1.0)).sqrt();
        stds[j] = std;
        let informative = std > 1e-12 * mean.abs().max(1.0);
        for i in 0..k {
            z[(i, j)] = if informative { (y[(i, j)] - mean) / std } else { 0.0 };
        }
    }
    let covariance = z.transpose() * &z / (k as f64 - 1.0);
    let eigen = covariance.symmetric_eigen();
    let mut order: Vec<usize> = (0..cols).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[b].total_cmp(&eigen.eigenvalues[a]));
    let lambdas: Vec<f64> = order.iter().map(|&c| eigen.eigenvalues[c].max(0.0)).collect();
    let total: f64 = lambdas.iter().sum();
    let gamma: Vec<f64> = lambdas.iter().map(|l| l / total).collect();
    let kept = (1..=cols).find(|&c| gamma[..c].iter().sum::<f64>() >= mu - 1e-12).unwrap_or(cols);
    let mut raw = vec![0.0; k];
    for (c, &column) in order[..kept].iter().enumerate() {
        let mut v = eigen.eigenvectors.column(column).into_owned();
        if v.sum() < 0.0 {
            v = -v; // well_conditioned() keeps the sum clear of 0
        }
        let projection = &z * v;
        raw.iter_mut().zip(projection.iter()).for_each(|(r, p)| *r += gamma[c] * p);
    }
    let low = raw.iter().copied().fold(f64::INFINITY, f64::min);
    let high = raw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (stds, raw.iter().map(|r| (r - low) / (high - low)).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(2048)))]

    #[test]
    fn pca_scores_match_a_transcription_of_the_spec((m, mu) in conditioned_matrix()) {
        let scores = pca_score(m.view(), mu).unwrap();
        let (stds, expected) = pca_oracle(&m, mu);
        for (i, (a, b)) in scores.iter().zip(expected).enumerate() {
            prop_assert!((a - b).abs() <= 1e-9, "row {}: {} vs {}", i, a, b);
        }
        // The scores cannot see a common factor on every std (ddof): check it here.
        let model = SafetyModel::fit(m.view(), mu).unwrap();
        for (a, b) in model.stds.iter().zip(&stds) {
            prop_assert!(close(*a, *b, 0.0, 1e-12), "std {} vs {}", a, b);
        }
    }

    #[test]
    fn pca_scores_are_in_the_unit_interval_and_span_it(m in matrix(), mu in 0.5..=1.0f64) {
        let scores = pca_score(m.view(), mu).unwrap();
        prop_assert_eq!(scores.len(), m.rows);
        prop_assert!(scores.iter().all(|s| (0.0..=1.0).contains(s)), "{:?}", scores);
        let model = SafetyModel::fit(m.view(), mu).unwrap();
        if model.score_max - model.score_min > 1e-9 * model.score_max.abs().max(1.0) {
            // Min–max normalisation: the extreme rows land exactly on 0 and 1.
            prop_assert!(scores.contains(&0.0) && scores.contains(&1.0), "{:?}", scores);
        }
    }

    #[test]
    fn pca_scores_permute_with_the_rows((m, mu, perm) in conditioned_matrix_and_permutation()) {
        let scores = pca_score(m.view(), mu).unwrap();
        let permuted = Matrix {
            data: perm.iter().flat_map(|&i| m.data[i * m.cols..(i + 1) * m.cols].to_vec()).collect(),
            ..m.clone()
        };
        let after = pca_score(permuted.view(), mu).unwrap();
        for (k, &i) in perm.iter().enumerate() {
            prop_assert!((after[k] - scores[i]).abs() <= 1e-9, "row {}: {} vs {}", k, after[k], scores[i]);
        }
    }

    #[test]
    fn pca_scores_ignore_positive_affine_changes_of_a_column(
        (m, mu) in conditioned_matrix(),
        scales in vec(0.1..10.0f64, 8),
        shifts in vec(-50.0..50.0f64, 8),
    ) {
        let mut changed = m.clone();
        for (at, x) in changed.data.iter_mut().enumerate() {
            let j = at % m.cols;
            *x = *x * scales[j] + shifts[j];
        }
        let before = pca_score(m.view(), mu).unwrap();
        let after = pca_score(changed.view(), mu).unwrap();
        for (a, b) in after.iter().zip(&before) {
            prop_assert!((a - b).abs() <= 1e-9, "{} vs {}", a, b);
        }
    }

    #[test]
    fn frozen_frame_on_its_own_rows_is_the_per_snapshot_score(m in matrix(), mu in 0.5..=1.0f64) {
        let per_snapshot = pca_score(m.view(), mu).unwrap();
        let frozen = SafetyModel::fit(m.view(), mu).unwrap().score(m.view()).unwrap();
        for (a, b) in frozen.iter().zip(&per_snapshot) {
            prop_assert!((a - b).abs() <= 1e-12, "{} vs {}", a, b);
        }
    }

    #[test]
    fn pca_scores_of_indicator_matrices_permute_with_the_drones(
        (s, perm) in swarm_and_permutation().prop_filter("an ill-conditioned PCA frame", |(s, _)| {
            s.positions.len() >= 2
                && well_conditioned(&SafetyModel::fit(indicators(s).matrix().view(), 0.9).unwrap())
        }),
    ) {
        let y: RowMajor = indicators(&s).matrix();
        let relabelled = Swarm {
            positions: perm.iter().map(|&i| s.positions[i]).collect(),
            velocities: perm.iter().map(|&i| s.velocities[i]).collect(),
            params: s.params,
        };
        let before = pca_score(y.view(), 0.9).unwrap();
        let after = pca_score(indicators(&relabelled).matrix().view(), 0.9).unwrap();
        prop_assert!(after.iter().all(|x| (0.0..=1.0).contains(x)));
        for (k, &i) in perm.iter().enumerate() {
            prop_assert!((after[k] - before[i]).abs() <= 1e-9, "drone {}: {} vs {}", k, after[k], before[i]);
        }
    }
}

/// A subnormal d0 makes `1/d0` infinite and the repulsion of a coincident pair NaN
/// (fuzz/seeds/indicators/regression_subnormal_d0), so d0 must exceed the distance floor.
#[test]
fn a_repulsion_range_at_or_below_the_distance_floor_is_refused() {
    use fsapio_core::{compute_indicators, IndicatorParams, Vector, MIN_DISTANCE};
    let positions = [Vector::zeros(), Vector::zeros()];
    let velocities = [Vector::zeros(), Vector::zeros()];
    for d0 in [3.4766779039175e-310, 0.05, MIN_DISTANCE] {
        let params = IndicatorParams { k_r: 8.3e-308, d0, ..IndicatorParams::default() };
        let error = compute_indicators(&positions, &velocities, &params).unwrap_err().to_string();
        assert!(error.starts_with("d0 must be finite and > 0.1 m"), "{error}");
    }
    let params = IndicatorParams { d0: 0.1000001, ..IndicatorParams::default() };
    let rows = compute_indicators(&positions, &velocities, &params).unwrap().matrix();
    assert!(rows.data.iter().all(|x| x.is_finite()));
}

/// With τ = 2688 the potential `(1/d̂ − 1/R)^τ` of five coincident drones overflows to
/// inf (fuzz/seeds/indicators/regression_large_tau), so τ is bounded by MAX_TAU = 100.
#[test]
fn a_potential_exponent_above_max_tau_is_refused_and_max_tau_stays_finite() {
    use fsapio_core::{compute_indicators, IndicatorParams, Vector, MAX_TAU};
    let positions = vec![Vector::repeat(-0.77); 5];
    let velocities = vec![Vector::repeat(-0.77); 5];
    let params = IndicatorParams { tau: 2688.0, ..IndicatorParams::default() };
    let error = compute_indicators(&positions, &velocities, &params).unwrap_err().to_string();
    assert!(error.starts_with("tau must be at most 100"), "{error}");
    let params = IndicatorParams { tau: MAX_TAU, ..IndicatorParams::default() };
    let rows = compute_indicators(&positions, &velocities, &params).unwrap().matrix();
    assert!(rows.data.iter().all(|x| x.is_finite()));
}
