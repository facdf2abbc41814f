//! Steps a big swarm for profiling (callgrind, perf) and quick timings:
//!
//! ```text
//! cargo run --release --example swarm_step -- circle|crossing N STEPS [apf|fsa-apf]
//! ```
//! `circle`: the planar antipodal circle, 30 m between neighbours, R = 300 m;
//! `crossing`: a dense random crossing, uniform in a square at 25 m spacing, each drone
//! bound for its mirror image through the centre, R = 60 m. Both cap the neighbours to
//! the 10 nearest (ORCA's maxNeighbors); the frame is fitted on the initial state.

use fsapio_core::controller::controller_by_name;
use fsapio_core::guidance::Group;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulator::{indicator_rows, Simulation};
use fsapio_core::{compute_indicators, ObstacleField, RowMajorView, SafetyModel, Vector};
use rand::{RngExt, SeedableRng};
use std::time::Instant;

/// The benchmark geometries (shared with `benches/swarm.rs` and `benchmarks/bench_swarm.py`).
fn swarm(kind: &str, n: usize) -> Scenario {
    let mut scenario = match kind {
        "circle" => {
            let radius = 30.0 * n as f64 / std::f64::consts::TAU;
            Scenario::antipodal(n, radius, 1, 4.0)
        }
        "crossing" => {
            let side = 25.0 * (n as f64).sqrt();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
            let positions: Vec<Vector> = (0..n)
                .map(|_| Vector::new(rng.random_range(0.0..side), rng.random_range(0.0..side), 60.0))
                .collect();
            let centre = Vector::new(side / 2.0, side / 2.0, 60.0);
            let groups = positions
                .iter()
                .enumerate()
                .map(|(i, &p)| Group {
                    start: p,
                    goal: 2.0 * centre - p,
                    cruise_speed: 10.0,
                    members: vec![i],
                    slots: vec![Vector::zeros()],
                })
                .collect();
            let mut s = Scenario::new("crossing", positions, vec![Vector::zeros(); n], groups, Vec::new());
            s.safety.indicators.perception_radius = 60.0;
            s
        }
        _ => panic!("kind is circle or crossing"),
    };
    scenario.safety.indicators.max_neighbors = Some(10);
    scenario
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind = args.get(1).map_or("circle", String::as_str);
    let n: usize = args.get(2).map_or(10_000, |s| s.parse().unwrap());
    let steps: usize = args.get(3).map_or(5, |s| s.parse().unwrap());
    let controller = args.get(4).map_or("fsa-apf", String::as_str);
    let scenario = swarm(kind, n);
    let params = scenario.safety.indicators;
    let ind = compute_indicators(&scenario.positions, &scenario.velocities, &params).unwrap();
    let rows = indicator_rows(&ind, &scenario.positions, &ObstacleField::default(), &params);
    let model = SafetyModel::fit(RowMajorView::new(&rows, n, rows.len() / n).unwrap(), 0.9).unwrap();
    let controller = controller_by_name(controller, &scenario).unwrap();
    let mut sim = Simulation::new(&scenario, controller.as_ref(), Some(model), 0).unwrap();
    let start = Instant::now();
    for _ in 0..steps {
        sim.step();
    }
    let per_step = start.elapsed().as_secs_f64() / steps as f64;
    println!(
        "{kind} N={n}: {:.3} ms per step, {:.3} µs per agent-step, {:.3e} agent-steps/s",
        per_step * 1e3,
        per_step * 1e6 / n as f64,
        n as f64 / per_step
    );
}
