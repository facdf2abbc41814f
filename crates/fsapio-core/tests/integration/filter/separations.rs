//! The safety filter: its barrier against finite differences, and the separations it
//! keeps (head-on pair, a drone squeezed between two, a drone at a cylinder at v_max,
//! random dense swarms), its silence when nothing is near, its determinism.
//!
//! # Discretisation tolerance
//! The barrier is a continuous-time certificate; the simulator holds each command over
//! Δt and integrates semi-implicitly (`v ← v + aΔt`, `p ← p + vΔt`). Within one step
//! the relative velocity of a pair moves by at most 2 a_max Δt away from the sample the
//! filter saw, so h (m/s) can undershoot 0 by at most ε_h = 2 a_max Δt before the next
//! step's constraint (with γh³ < 0 then pushing h back up) sees it. A pair with
//! h ≥ −ε_h that brakes at its budget A = 2α stops within ε_h²/(2A) of D_s, and the
//! semi-implicit position update adds at most 2 · a_max Δt² (both drones) over the exact
//! one. So the separation tolerance is
//!
//! ```text
//! δ = (2 a_max Δt)² / (4 α) + 2 a_max Δt²      (0.125 m at a_max = 10, Δt = 0.05, α = a_max/3)
//! ```
//!
//! for pairs whose QPs were feasible; steps solved by the least-violation fallback are
//! counted and reported by the tests that can meet them.

use fsapio_core::filter::barrier::{pair_barrier, pair_half_space, surface_barrier, surface_half_space};
use fsapio_core::filter::step::partner_range;
use fsapio_core::filter::{filter_drone, DroneLimits, FilterParams, Margins, Partner, Scratch, StepFilter};
use fsapio_core::math::clip_norm;
use fsapio_core::scenario::SimParams;
use fsapio_core::world::neighbors::NeighborLists;
use fsapio_core::world::obstacles::{Obstacle, ObstacleField};
use fsapio_core::Vector;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn tolerance(sim: &SimParams, params: &FilterParams) -> (f64, f64) {
    let eps_h = 2.0 * sim.a_max * sim.dt;
    let alpha = params.alpha(sim);
    (eps_h, eps_h * eps_h / (4.0 * alpha) + 2.0 * sim.a_max * sim.dt * sim.dt)
}

fn random_vector(rng: &mut ChaCha8Rng, scale: f64) -> Vector {
    Vector::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)) * scale
}

/// Exact constant-acceleration motion of a pair's relative state over time t.
fn advance(dp: Vector, dv: Vector, da: Vector, t: f64) -> (Vector, Vector) {
    (dp + dv * t + da * (0.5 * t * t), dv + da * t)
}

#[test]
fn pair_barrier_derivative_matches_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (gamma, separation) = (0.7, 12.0);
    let mut checked = 0;
    for _ in 0..2000 {
        let dp = random_vector(&mut rng, 80.0);
        let dv = random_vector(&mut rng, 20.0);
        let da = random_vector(&mut rng, 10.0);
        let sum = rng.random_range(1.0..10.0);
        if dp.norm() < separation + 1.0 {
            continue;
        }
        // Share 1 (a partner with α = 0): the half-space is −Δpᵀ Δa ≤ b, and
        // ḣ = (b + Δpᵀ Δa)/d − γ h³ by construction.
        let (half_space, inside) = pair_half_space(dp, dv, separation, sum, 0.0, gamma);
        assert!(!inside);
        let h = pair_barrier(dp, dv, separation, sum).unwrap();
        let d = dp.norm();
        let predicted = (half_space.offset + dp.dot(&da)) / d - gamma * h * h * h;
        let step = 1e-5;
        let (p1, v1) = advance(dp, dv, da, step);
        let (p0, v0) = advance(dp, dv, da, -step);
        let fd = (pair_barrier(p1, v1, separation, sum).unwrap()
            - pair_barrier(p0, v0, separation, sum).unwrap())
            / (2.0 * step);
        assert!(
            (fd - predicted).abs() <= 1e-5 * (1.0 + predicted.abs()),
            "ḣ {predicted} vs finite difference {fd}"
        );
        checked += 1;
    }
    assert!(checked > 1000, "only {checked} states outside D_s");
}

#[test]
fn surface_barrier_derivative_matches_finite_differences_on_a_plane() {
    // The flat surface z = 0, outward +z: clearance z, ḋ = v_z, d̈ = a_z exactly.
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (gamma, separation, braking) = (1.3, 9.0, 3.0);
    for _ in 0..1000 {
        let z = rng.random_range(separation + 1.0..100.0);
        let v = random_vector(&mut rng, 15.0);
        let a = random_vector(&mut rng, 10.0);
        let n = Vector::z();
        let (half_space, inside) = surface_half_space(z, n, v, separation, braking, gamma);
        assert!(!inside);
        let h = surface_barrier(z, n, v, separation, braking).unwrap();
        let predicted = half_space.offset + n.dot(&a) - gamma * h * h * h;
        let step = 1e-5;
        let at = |t: f64| {
            let zt = z + v.z * t + 0.5 * a.z * t * t;
            surface_barrier(zt, n, v + a * t, separation, braking).unwrap()
        };
        let fd = (at(step) - at(-step)) / (2.0 * step);
        assert!((fd - predicted).abs() <= 1e-5 * (1.0 + predicted.abs()), "ḣ {predicted} vs {fd}");
    }
}

/// A plain double-integrator swarm stepped like the simulator, every command through
/// the filter. `nominal(i, p, v)` is drone i's command. Returns (min over steps and
/// pairs of separation − D_s, min h, infeasible drone-steps).
fn fly(
    positions: &mut [Vector],
    velocities: &mut [Vector],
    field: &ObstacleField,
    params: &FilterParams,
    sim: &SimParams,
    steps: usize,
    nominal: impl Fn(usize, &[Vector], &[Vector]) -> Vector,
) -> (f64, f64, f64) {
    let n = positions.len();
    let radii = vec![1.0; n];
    let mut filter = StepFilter::default();
    let mut accelerations = vec![Vector::zeros(); n];
    let (mut worst_gap, mut worst_h, mut clearance_gap) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let alpha = params.alpha(sim);
    let mut measure = |positions: &[Vector], velocities: &[Vector]| {
        for i in 0..n {
            for j in i + 1..n {
                let separation = radii[i] + radii[j] + params.margin;
                let dp = positions[i] - positions[j];
                worst_gap = worst_gap.min(dp.norm() - separation);
                // Inside D_s there is no barrier value: the separation check covers it.
                if let Some(h) = pair_barrier(dp, velocities[i] - velocities[j], separation, 2.0 * alpha) {
                    worst_h = worst_h.min(h);
                }
            }
            if let Some((_, proximity)) = field.nearest_clearance(&positions[i]) {
                clearance_gap = clearance_gap.min(proximity.clearance - radii[i] - params.obstacle_margin);
            }
        }
    };
    measure(positions, velocities);
    for _ in 0..steps {
        for (i, a) in accelerations.iter_mut().enumerate() {
            *a = nominal(i, positions, velocities);
        }
        filter.apply(positions, velocities, &radii, field, params, sim, &mut accelerations, None);
        for i in 0..n {
            let a = clip_norm(accelerations[i], sim.a_max);
            velocities[i] = clip_norm(velocities[i] + a * sim.dt, sim.v_max);
            positions[i] += velocities[i] * sim.dt;
        }
        measure(positions, velocities);
    }
    let mut metrics = std::collections::BTreeMap::new();
    filter.add_metrics(&mut metrics);
    let infeasible = metrics["filter_infeasible"] * (n * steps) as f64;
    (worst_gap.min(clearance_gap), worst_h, infeasible)
}

fn toward(p: Vector, goal: Vector, a_max: f64) -> Vector {
    let d = goal - p;
    if d.norm() > 0.0 {
        d * (a_max / d.norm())
    } else {
        Vector::zeros()
    }
}

#[test]
fn head_on_pair_at_full_speed_keeps_the_separation() {
    let (sim, params) = (SimParams::default(), FilterParams::default());
    let (_, delta) = tolerance(&sim, &params);
    let mut p = vec![Vector::new(-150.0, 0.0, 50.0), Vector::new(150.0, 0.3, 50.0)];
    let mut v = vec![Vector::new(15.0, 0.0, 0.0), Vector::new(-15.0, 0.0, 0.0)];
    let goals = [Vector::new(150.0, 0.0, 50.0), Vector::new(-150.0, 0.0, 50.0)];
    // The nominal command: full thrust at the other's start, straight through it.
    let (gap, _, infeasible) =
        fly(&mut p, &mut v, &ObstacleField::default(), &params, &sim, 600, |i, p, _| {
            toward(p[i], goals[i], 10.0)
        });
    assert_eq!(infeasible, 0.0);
    assert!(gap >= -delta, "separation fell {} below D_s (tolerance {delta})", -gap);
}

#[test]
fn drone_squeezed_between_two_keeps_both_separations() {
    let (sim, params) = (SimParams::default(), FilterParams::default());
    let (_, delta) = tolerance(&sim, &params);
    let mut p =
        vec![Vector::new(0.0, 0.0, 50.0), Vector::new(-120.0, 0.0, 50.0), Vector::new(120.0, 0.0, 50.0)];
    let mut v = vec![Vector::zeros(), Vector::new(15.0, 0.0, 0.0), Vector::new(-15.0, 0.0, 0.0)];
    let centre = Vector::new(0.0, 0.0, 50.0);
    // The middle drone holds its place, the outer two aim at it at full thrust.
    let (gap, _, infeasible) =
        fly(&mut p, &mut v, &ObstacleField::default(), &params, &sim, 600, |i, p, v| {
            if i == 0 {
                -v[0] * 2.0
            } else {
                toward(p[i], centre, 10.0)
            }
        });
    assert!(gap >= -delta, "separation fell {} below D_s (tolerance {delta}); {infeasible} infeasible", -gap);
}

#[test]
fn drone_at_a_cylinder_at_v_max_keeps_the_clearance() {
    let (sim, params) = (SimParams::default(), FilterParams::default());
    let (_, delta) = tolerance(&sim, &params);
    let field = ObstacleField::new(vec![Obstacle::cylinder(0.0, 0.0, 20.0, 200.0).unwrap()]);
    for offset in [0.0, 5.0, 19.0] {
        let mut p = vec![Vector::new(-200.0, offset, 50.0)];
        let mut v = vec![Vector::new(15.0, 0.0, 0.0)];
        let goal = Vector::new(200.0, offset, 50.0);
        let (gap, _, infeasible) =
            fly(&mut p, &mut v, &field, &params, &sim, 800, |_, p, _| toward(p[0], goal, 10.0));
        assert_eq!(infeasible, 0.0);
        assert!(gap >= -delta, "offset {offset}: clearance fell {} below D_o (tolerance {delta})", -gap);
    }
}

#[test]
fn nothing_near_changes_nothing() {
    let limits = DroneLimits { braking: 10.0 / 3.0, a_max: 10.0, gamma: 1.0 };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (mut constraints, mut scratch) = (Vec::new(), Scratch::default());
    for _ in 0..1000 {
        let nominal = random_vector(&mut rng, 20.0);
        let v = random_vector(&mut rng, 8.0);
        // A partner 400 m away and receding: its constraint is slack.
        let partner = Partner {
            position: Vector::new(400.0, 0.0, 0.0),
            velocity: v + Vector::new(5.0, 0.0, 0.0),
            separation: 15.0,
            braking: limits.braking,
            margins: Margins::NONE,
        };
        let out =
            filter_drone(Vector::zeros(), v, nominal, [partner], [], &limits, &mut constraints, &mut scratch);
        assert_eq!(out.acceleration, clip_norm(nominal, limits.a_max));
        assert!(!out.changed && out.feasible && out.inside == 0);
    }
}

/// Random dense swarms at rest, neighbours about 1.5 separations apart, goals across
/// the square: every command is goal-seeking at full thrust.
#[test]
fn random_dense_swarms_stay_invariant() {
    let (sim, params) = (SimParams::default(), FilterParams::default());
    let (eps_h, delta) = tolerance(&sim, &params);
    let mut total_infeasible = 0.0;
    for seed in 0..12 {
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let n = 10;
        let mut positions: Vec<Vector> = Vec::new();
        while positions.len() < n {
            let candidate = Vector::new(rng.random_range(0.0..75.0), rng.random_range(0.0..75.0), 50.0);
            if positions.iter().all(|p| (p - candidate).norm() > 1.5 * 15.0) {
                positions.push(candidate);
            }
        }
        let goals: Vec<Vector> = (0..n)
            .map(|_| Vector::new(rng.random_range(0.0..150.0), rng.random_range(0.0..150.0), 50.0))
            .collect();
        let mut velocities = vec![Vector::zeros(); n];
        let (gap, h, infeasible) = fly(
            &mut positions,
            &mut velocities,
            &ObstacleField::default(),
            &params,
            &sim,
            1200,
            |i, p, v| {
                let a = (goals[i] - p[i]) * 0.5 - v[i] * 1.5;
                clip_norm(a, 10.0)
            },
        );
        total_infeasible += infeasible;
        println!("seed {seed}: min separation − D_s {gap:.4} m, min h {h:.4} m/s, {infeasible} infeasible drone-steps");
        assert!(h >= -eps_h, "seed {seed}: h reached {h} (tolerance {eps_h}); {infeasible} infeasible");
        assert!(gap >= -delta, "seed {seed}: separation fell {} below D_s; {infeasible} infeasible", -gap);
    }
    println!("infeasible drone-steps over 12 swarms: {total_infeasible}");
}

#[test]
fn bit_identical_on_one_and_two_threads() {
    let (sim, params) = (SimParams::default(), FilterParams::default());
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let n = 3000; // above the parallel threshold
    let positions: Vec<Vector> = (0..n)
        .map(|_| Vector::new(rng.random_range(0.0..1500.0), rng.random_range(0.0..1500.0), 50.0))
        .collect();
    let velocities: Vec<Vector> = (0..n).map(|_| random_vector(&mut rng, 15.0)).collect();
    let commands: Vec<Vector> = (0..n).map(|_| random_vector(&mut rng, 10.0)).collect();
    let field = ObstacleField::new(vec![Obstacle::cylinder(700.0, 700.0, 50.0, 200.0).unwrap()]);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut a = commands.clone();
            let mut filter = StepFilter::default();
            filter.apply(&positions, &velocities, &vec![1.0; n], &field, &params, &sim, &mut a, None);
            (a, filter.active())
        })
    };
    let (one, two) = (run(1), run(2));
    assert!(one.1.iter().any(|&x| x), "the filter changed no command: the test would prove nothing");
    assert_eq!(
        one.0.iter().map(|v| v.map(f64::to_bits)).collect::<Vec<_>>(),
        two.0.iter().map(|v| v.map(f64::to_bits)).collect::<Vec<_>>()
    );
    assert_eq!(one.1, two.1);
}

#[test]
fn shared_complete_lists_give_the_commands_of_the_filter_s_own() {
    // Lists reaching beyond the partner range are filtered down to it; capped lists, or
    // lists too short, are not used: the filter searches its own. Every variant must
    // give the same commands to the bit.
    let (sim, params) = (SimParams::default(), FilterParams::default());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let n = 600;
    let positions: Vec<Vector> = (0..n)
        .map(|_| Vector::new(rng.random_range(0.0..800.0), rng.random_range(0.0..800.0), 50.0))
        .collect();
    let velocities: Vec<Vector> = (0..n).map(|_| random_vector(&mut rng, 15.0)).collect();
    let commands: Vec<Vector> = (0..n).map(|_| random_vector(&mut rng, 10.0)).collect();
    let field = ObstacleField::new(vec![Obstacle::cylinder(400.0, 400.0, 30.0, 200.0).unwrap()]);
    let radii = vec![1.0; n];
    let range = partner_range(&velocities, &radii, &params, &sim);
    let filtered = |shared: Option<&NeighborLists>| {
        let mut a = commands.clone();
        let mut filter = StepFilter::default();
        filter.apply(&positions, &velocities, &radii, &field, &params, &sim, &mut a, shared);
        (a.iter().map(|v| v.map(f64::to_bits)).collect::<Vec<_>>(), filter.active())
    };
    let own = filtered(None);
    assert!(own.1.iter().any(|&x| x), "the filter changed no command: the test would prove nothing");
    let wide = NeighborLists::build(&positions, 3.0 * range, None);
    let capped = NeighborLists::build(&positions, 3.0 * range, Some(2));
    let short = NeighborLists::build(&positions, 0.5 * range, None);
    assert!(wide.complete_within(range) && !capped.complete_within(range) && !short.complete_within(range));
    for shared in [&wide, &capped, &short] {
        assert_eq!(filtered(Some(shared)), own);
    }
}
