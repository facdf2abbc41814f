//! Dense random cases for the safety filter (the dense 10-drone cases docs/method.md §4b measures): 2–10 drones with body
//! radii drawn in [2, 8] m, starts and goals uniform in a 150 m square at one altitude,
//! every drone started 1.5 collision distances (1.5 (rᵢ + rⱼ)) from a drone already
//! placed and no closer than that to any, goals as far apart, all at rest. Each
//! controller flies each case for 8× the straight-line time (the longest start–goal
//! distance over the cruise speed, 10 m/s); `filter.margin` = 1 m.
//!
//! Per controller and drone count: cases where some pair came closer than rᵢ + rⱼ
//! (collision), cases where some drone ends more than 2 m from its goal, the smallest
//! `min_k (d_k − (rᵢ + rⱼ))` over all cases, and the filter's infeasible share.
//!
//! Run: `cargo run --release -p fsapio-core --example filter_dense -- CASES [CONTROLLERS]`
//! (CONTROLLERS comma-separated, default `apf,cbf,fsa-apf,fsa-apf+filter`; a `+filter`
//! suffix sets `filter.cbf`; `+filter@B` also sets `filter.braking` = B). The first seeds
//! (0..CASES) are the ones the tests and defaults were looked at on; run with
//! `SEED_OFFSET=1000` for unseen cases; `APF_D0_DRONE=20` sets `apf.d0_drone` (the
//! issue's smaller inter-drone range, under which plain APF collides most).

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SQUARE: f64 = 150.0;
const ALTITUDE: f64 = 50.0;

struct Case {
    scenario: Scenario,
    radii: Vec<f64>,
    goals: Vec<Vector>,
}

fn place(rng: &mut ChaCha8Rng, radii: &[f64]) -> Option<Vec<Vector>> {
    let mut points: Vec<Vector> = Vec::new();
    for (i, &r) in radii.iter().enumerate() {
        let mut placed = false;
        for _ in 0..500 {
            let candidate = if i == 0 {
                Vector::new(rng.random_range(0.0..SQUARE), rng.random_range(0.0..SQUARE), ALTITUDE)
            } else {
                let k = rng.random_range(0..i);
                let angle = rng.random_range(0.0..std::f64::consts::TAU);
                points[k] + Vector::new(angle.cos(), angle.sin(), 0.0) * (1.5 * (r + radii[k]))
            };
            let inside = (0.0..=SQUARE).contains(&candidate.x) && (0.0..=SQUARE).contains(&candidate.y);
            let apart =
                points.iter().zip(radii).all(|(p, &rj)| (p - candidate).norm() >= 1.5 * (r + rj) - 1e-9);
            if inside && apart {
                points.push(candidate);
                placed = true;
                break;
            }
        }
        if !placed {
            return None;
        }
    }
    Some(points)
}

fn case(n: usize, seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    loop {
        let radii: Vec<f64> = (0..n).map(|_| rng.random_range(2.0..8.0)).collect();
        let Some(starts) = place(&mut rng, &radii) else { continue };
        // Goals: uniform in the square, 1.5 collision distances apart.
        let mut goals: Vec<Vector> = Vec::new();
        for (i, &r) in radii.iter().enumerate() {
            loop {
                let g = Vector::new(rng.random_range(0.0..SQUARE), rng.random_range(0.0..SQUARE), ALTITUDE);
                if goals.iter().zip(&radii[..i]).all(|(q, &rj)| (q - g).norm() >= 1.5 * (r + rj)) {
                    goals.push(g);
                    break;
                }
            }
        }
        let groups = (0..n)
            .map(|i| Group {
                start: starts[i],
                goal: goals[i],
                cruise_speed: 10.0,
                members: vec![i],
                slots: vec![Vector::zeros()],
            })
            .collect();
        let mut scenario =
            Scenario::new("dense", starts.clone(), vec![Vector::zeros(); n], groups, Vec::new());
        let longest = starts.iter().zip(&goals).map(|(s, g)| (g - s).norm()).fold(0.0, f64::max);
        scenario.sim.duration = (8.0 * longest / 10.0).max(10.0);
        scenario.filter.margin = 1.0;
        if let Some(d0) = std::env::var("APF_D0_DRONE").ok().and_then(|s| s.parse().ok()) {
            scenario.apf.d0_drone = d0;
        }
        return Case { scenario, radii, goals };
    }
}

/// (collided, stuck, smallest gap to rᵢ + rⱼ, infeasible share).
fn fly(case: &Case, controller: &str) -> (bool, bool, f64, f64) {
    let mut scenario = case.scenario.clone();
    let mut parts = controller.split('+');
    let name = parts.next().unwrap();
    if let Some(option) = parts.next() {
        scenario.filter.cbf = true;
        if let Some(b) = option.strip_prefix("filter@") {
            scenario.filter.braking = b.parse().expect("filter@B: a number");
        }
    }
    let ctrl = controller_by_name(name, scenario.apf, &scenario.optimiser).expect("a controller");
    let mut sim = Simulation::new(
        &scenario,
        ctrl.as_ref(),
        calibrate(&scenario, &RunOptions::default()).expect("a calibrated frame"),
        0,
    )
    .expect("a valid case");
    sim.set_radii(&case.radii).unwrap();
    let n = case.radii.len();
    let mut gap = f64::INFINITY;
    let steps = sim.total_steps();
    for _ in 0..steps {
        sim.step();
        let p = sim.positions();
        for i in 0..n {
            for j in i + 1..n {
                gap = gap.min((p[i] - p[j]).norm() - case.radii[i] - case.radii[j]);
            }
        }
    }
    let stuck = sim.positions().iter().zip(&case.goals).any(|(p, g)| (p - g).norm() > 2.0);
    let infeasible = sim.metrics().get("filter_infeasible").copied().unwrap_or(0.0);
    (gap < 0.0, stuck, gap, infeasible)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let cases: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let controllers: Vec<String> = args
        .get(2)
        .map_or("apf,cbf,fsa-apf,fsa-apf+filter".to_string(), Clone::clone)
        .split(',')
        .map(str::to_string)
        .collect();
    let offset: u64 = std::env::var("SEED_OFFSET").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    if let Ok(path) = std::env::var("DUMP") {
        // The cases as JSON lines (n, radii, starts, goals, duration) for the ORCA side
        // (benchmarks/bench_filter.py).
        let mut text = String::new();
        for n in [2usize, 4, 6, 8, 10] {
            for k in 0..cases {
                let c = case(n, offset + 1000 * n as u64 + k);
                let xy = |v: &[Vector]| v.iter().map(|p| vec![p.x, p.y, p.z]).collect::<Vec<_>>();
                let line = serde_json::json!({
                    "n": n, "radii": c.radii, "starts": xy(&c.scenario.positions), "goals": xy(&c.goals),
                    "duration": c.scenario.sim.duration,
                });
                text.push_str(&line.to_string());
                text.push('\n');
            }
        }
        std::fs::write(&path, text).expect("DUMP writable");
        return;
    }
    println!("controller, drones, cases, collided, stuck(>2 m at 8x), min gap to r_i+r_j (m), mean infeasible share");
    for n in [2usize, 4, 6, 8, 10] {
        let set: Vec<Case> = (0..cases).map(|k| case(n, offset + 1000 * n as u64 + k)).collect();
        for controller in &controllers {
            let (mut collided, mut stuck, mut gap, mut infeasible) = (0, 0, f64::INFINITY, 0.0);
            for c in &set {
                let (hit, late, g, inf) = fly(c, controller);
                collided += usize::from(hit);
                stuck += usize::from(late);
                gap = gap.min(g);
                infeasible += inf;
            }
            println!(
                "{controller}, {n}, {cases}, {collided}, {stuck}, {gap:.3}, {:.2e}",
                infeasible / cases as f64
            );
        }
    }
}
