//! The look-ahead's SIMD lanes (control/lookahead/{row,conflict}.rs) against the scalar
//! arithmetic they replace, bit for bit: the predicted row against `drone_row` and
//! `fill_row_tail` over the predicted local neighbourhood, the collision term against
//! the closest approach neighbour by neighbour.

use fsapio_core::control::controller::Limits;
use fsapio_core::control::lookahead::{CostKind, LookAhead};
use fsapio_core::control::snapshot::Snapshot;
use fsapio_core::safety::indicators::drone_row;
use fsapio_core::safety::rows::fill_row_tail;
use fsapio_core::world::neighbors::NeighborLists;
use fsapio_core::{compute_indicators, IndicatorParams, ObstacleField, RowMajorView, SafetyModel, Vector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A crowd around drone 0: `n` others within `spread` m (some of them coincident with
/// another, one with drone 0's velocity, one just inside R behind it so that it leaves
/// the predicted list), velocities within ±8 m/s; the frame fitted on its rows with a
/// ninth column (the width of the default closest-approach layout).
fn crowd(seed: u64, n: usize, spread: f64) -> Snapshot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut positions = vec![Vector::zeros()];
    let mut velocities = vec![Vector::new(6.0, -2.0, 1.0)];
    while positions.len() <= n {
        let k = positions.len();
        let p = if k % 7 == 0 {
            positions[k - 1] // coincident with the previous one
        } else if k == 5 {
            Vector::new(-299.0, 0.0, 0.0)
        } else {
            let u = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            u * spread
        };
        let w = if k == 3 {
            velocities[0]
        } else {
            Vector::new(rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0))
        };
        positions.push(p);
        velocities.push(w);
    }
    let params = IndicatorParams::default();
    let rows = compute_indicators(&positions, &velocities, &params).unwrap().matrix();
    let wide: Vec<f64> = rows
        .data
        .chunks_exact(rows.cols)
        .enumerate()
        .flat_map(|(i, row)| row.iter().copied().chain([i as f64 * 0.1]))
        .collect();
    let model = SafetyModel::fit(RowMajorView::new(&wide, rows.rows, rows.cols + 1).unwrap(), 0.9).unwrap();
    Snapshot::new(positions, velocities, ObstacleField::default(), model, params, Limits::default()).unwrap()
}

fn accelerations(rng: &mut ChaCha8Rng) -> Vec<Vector> {
    let mut out = vec![Vector::zeros(), Vector::new(10.0, 0.0, 0.0), Vector::new(-10.0, 0.0, 0.0)];
    out.extend((0..40).map(|_| {
        Vector::new(
            rng.random_range(-12.0..12.0),
            rng.random_range(-12.0..12.0),
            rng.random_range(-12.0..12.0),
        )
    }));
    out
}

#[test]
fn the_predicted_row_is_drone_rows_arithmetic_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut left_seen = 0;
    for seed in 0..12 {
        let snapshot = crowd(seed, 3 + 9 * seed as usize, 40.0 + 20.0 * seed as f64);
        let ctx = snapshot.context();
        let params = *ctx.indicator_params;
        let horizon = 1.0;
        let mut look = LookAhead::new(&ctx, 0, horizon);
        let list = ctx.neighbors.of(0);
        for a in accelerations(&mut rng) {
            let (p1, v1) = look.predicted_state(&a);
            let mut positions = vec![p1];
            let mut velocities = vec![v1];
            for nb in list {
                positions.push(ctx.positions[nb.index] + ctx.velocities[nb.index] * horizon);
                velocities.push(ctx.velocities[nb.index]);
            }
            let lists = NeighborLists::brute_force(&positions, params.perception_radius, None);
            let base = drone_row(&positions, &velocities, &lists, &params, 0, ctx.swarm_size());
            let mut tail = [0.0];
            let neighbours = lists.of(0).iter().map(|nb| (positions[nb.index], velocities[nb.index]));
            fill_row_tail(&mut tail, (&p1, &v1), neighbours, ctx.obstacles, &params);
            let row = look.predicted_row(&a).to_vec();
            for k in 0..7 {
                assert_eq!(row[k].to_bits(), base[k].to_bits(), "seed {seed}, a {a:?}, column {k}");
            }
            // Barrat's numerator is grouped as Σ_j w_ij |N_j ∩ N_i'| (lookahead.rs).
            assert!(
                (row[7] - base[7]).abs() <= 1e-14 * base[7].abs(),
                "seed {seed}: {} vs {}",
                row[7],
                base[7]
            );
            assert_eq!(row[8].to_bits(), tail[0].to_bits(), "seed {seed}, a {a:?}: closest approach");
            left_seen += usize::from(lists.of(0).len() < list.len());
        }
    }
    assert!(left_seen > 10, "only {left_seen} evaluations had a neighbour leave the predicted list");
}

#[test]
fn the_collision_term_is_the_closest_approach_neighbour_by_neighbour_bit_for_bit() {
    // The scalar term over every neighbour of i's list: d_j the smaller of the minima
    // over the chord p → p' (relative displacement (q' − q) − (p' − p)) and over the
    // coast (separation q' − p', relative displacement (w − v') (T_c − H)).
    let closest = |dp: Vector, dv: Vector| {
        let dv2 = dv.norm_squared();
        let t = if dv2 > 0.0 { (-dp.dot(&dv) / dv2).clamp(0.0, 1.0) } else { 0.0 };
        (dp + dv * t).norm()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut conflicts = 0;
    for seed in 0..12 {
        let snapshot = crowd(100 + seed, 5 + 6 * seed as usize, 15.0 + 5.0 * seed as f64);
        let ctx = snapshot.context();
        let (horizon, conflict_horizon) = (1.0, [1.0, 3.0][seed as usize % 2]);
        let look = LookAhead::new(&ctx, 0, horizon)
            .with_cost(CostKind::Ranked, 0.5)
            .with_conflict_horizon(conflict_horizon);
        let d_conf = ctx.separation.conflict_distance + look.chord_bend();
        let p0 = ctx.positions[0];
        for a in accelerations(&mut rng) {
            let (p1, v1) = look.predicted_state(&a);
            let coast = conflict_horizon - horizon;
            let (mut any, mut depth) = (false, 0.0);
            for nb in ctx.neighbors.of(0) {
                let (q0, w) = (ctx.positions[nb.index], ctx.velocities[nb.index]);
                let q1 = q0 + w * horizon;
                let mut d = closest(q0 - p0, (q1 - q0) - (p1 - p0));
                if coast > 0.0 {
                    d = d.min(closest(q1 - p1, (w - v1) * coast));
                }
                if d < d_conf {
                    any = true;
                    depth += (d_conf - d) / d_conf;
                }
            }
            let want = if any { look.collision_offset() + depth } else { 0.0 };
            assert_eq!(look.collision_term(&p1, &v1).to_bits(), want.to_bits(), "seed {seed}, a {a:?}");
            conflicts += usize::from(any);
        }
    }
    assert!(conflicts > 50, "only {conflicts} evaluations predicted a conflict");
}
