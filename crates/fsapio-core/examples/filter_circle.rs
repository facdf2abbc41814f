//! The README's 1 000-agent antipodal circle (20 m spacing on the rim, radius 3 183 m,
//! 1 m start noise, 697 s; `safety.max_neighbors` = 10 for the controllers, the filter's
//! partners uncapped) under a controller, with or without the safety filter; the frame
//! fitted on the initial state. Prints collisions, conflicts, min separation, arrival,
//! and the filter's shares.
//!
//! Run: `cargo run --release -p fsapio-core --example filter_circle -- CONTROLLER [filter]`
//! (e.g. `cbf`, `fsa-pio filter`, `apf`).

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::snapshot_frame;
use fsapio_core::simulation::options::RunOptions;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("cbf", String::as_str);
    let mut scenario = Scenario::antipodal(1000, 20.0 * 1000.0 / std::f64::consts::TAU, 0, 1.0);
    scenario.safety.indicators.max_neighbors = Some(10);
    scenario.sim.duration = 697.0;
    scenario.filter.cbf = args.get(2).map(String::as_str) == Some("filter");
    let controller = controller_by_name(name, scenario.apf, &scenario.optimiser).unwrap();
    let frame = snapshot_frame(&scenario).unwrap();
    let sim = Simulation::new(&scenario, controller.as_ref(), frame, 0).unwrap();
    let start = Instant::now();
    let out = sim.run(&RunOptions::every(1_000_000)).unwrap();
    let m = &out.metrics;
    let get = |k: &str| m.get(k).copied().unwrap_or(f64::NAN);
    println!(
        "{name} filter={}: collisions {}, conflicts {}, min separation {:.3} m, arrived {:.1}%, filter_active {:.4}, filter_infeasible {:.2e}, filter_inside {:.2e}, wall {:.0} s",
        scenario.filter.cbf,
        get("collisions"),
        get("conflicts"),
        get("min_separation"),
        100.0 * get("arrived_fraction"),
        get("filter_active"),
        get("filter_infeasible"),
        get("filter_inside"),
        start.elapsed().as_secs_f64()
    );
}
