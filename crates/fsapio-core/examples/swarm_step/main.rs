//! Steps a big swarm for profiling (callgrind, perf) and quick timings:
//!
//! ```text
//! cargo run --release --example swarm_step -- circle|crossing N STEPS [CONTROLLER [uncapped]]
//! cargo run --release --example swarm_step -- digest
//! cargo run --release --example swarm_step -- roofline [circle|crossing [N [STEPS]]]
//! ```
//! `digest` prints a hash of the final positions, velocities, scores and metrics of
//! eleven workloads (the paper's fsa-pio and pio runs; fsa-apf on a 2 000-drone crossing
//! for 20 steps, a 1 000-drone circle for 50, a 12 000-drone crossing for 3; with the
//! safety filter: the paper's cbf and fsa-pio with `filter.cbf` runs, its cbf run with a
//! 50 m perception radius, cbf on a 3 000-drone crossing for 10 steps — with the derived
//! partner range and with `filter.range` = 100 m, beyond the crossing's R = 60 m — and a
//! 1 000-drone circle for 30): a change meant to keep the results bit-identical must
//! print the same hashes, at any `RAYON_NUM_THREADS`.
//! `benchmarks/ab_swarm_step.sh` times two builds of this example side by side.
//! `circle`: the planar antipodal circle, 30 m between neighbours, R = 300 m;
//! `crossing`: [`Scenario::dense_crossing`] (uniform in a square at 25 m spacing, each
//! drone bound for its mirror image through the centre, R = 60 m). Both cap the
//! neighbours to the 10 nearest (ORCA's maxNeighbors) unless `uncapped` is given; the
//! frame is fitted on the initial state
//! ([`fsapio_core::simulation::frame::calibrate::snapshot_frame`]) for the digests, and
//! is the general frame of the row layout for the timings (what a user's run scores in;
//! the two frames put different drones in different zones, which changes the work). The
//! first step, which sizes the buffers, is not timed. The timing prints the wall time
//! per step and the CPU time of all threads per step (Linux). `roofline` times fsa-apf
//! on one thread and prints its line of `roofline.rs` (both geometries, 10 000 drones,
//! 20 steps by default; `make bench` runs it).

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::frame::calibrate::snapshot_frame;
use fsapio_core::simulation::frame::general::general_frame;
use fsapio_core::simulation::options::RunOptions;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::time::Instant;

#[path = "../common/cpu.rs"]
mod cpu;
use cpu::cpu_seconds;

mod roofline;

/// The benchmark geometries (the same as `benchmarks/bench_swarm.py`'s).
fn swarm(kind: &str, n: usize) -> Scenario {
    let mut scenario = match kind {
        "circle" => {
            let radius = 30.0 * n as f64 / std::f64::consts::TAU;
            Scenario::antipodal(n, radius, 1, 4.0)
        }
        "crossing" => Scenario::dense_crossing(n, 1),
        _ => panic!("kind is circle or crossing"),
    };
    scenario.safety.indicators.max_neighbors = Some(10);
    scenario
}

/// A simulation of `scenario` under `controller`, the frame fitted on the initial state.
fn simulation<'c>(
    scenario: &Scenario,
    controller: &'c dyn fsapio_core::control::controller::Controller,
) -> Simulation<'c> {
    Simulation::new(scenario, controller, snapshot_frame(scenario).unwrap(), 0).unwrap()
}

/// Metrics added after the recorded digests (docs/method.md §7's geometry of the pairs):
/// left out of the hash so that a digest stays comparable with the ones recorded before
/// them; they are functions of the trajectory the hash covers.
const NOT_HASHED: [&str; 4] =
    ["altitude_excursion", "horizontal_collisions", "min_horizontal_separation", "min_vertical_separation"];

/// A hash of every bit of the state and metrics of `sim` (but [`NOT_HASHED`]).
fn digest(sim: &Simulation) -> u64 {
    let mut hasher = DefaultHasher::new();
    for v in sim.positions().iter().chain(sim.velocities()) {
        v.iter().for_each(|x| x.to_bits().hash(&mut hasher));
    }
    sim.scores().iter().for_each(|x| x.to_bits().hash(&mut hasher));
    for (name, value) in sim.metrics().into_iter().filter(|(name, _)| !NOT_HASHED.contains(&name.as_str())) {
        name.hash(&mut hasher);
        value.to_bits().hash(&mut hasher);
    }
    hasher.finish()
}

fn print_digests() {
    let paper = Scenario::paper(0, 0.0);
    let mut filtered = paper.clone();
    filtered.filter.cbf = true;
    // R = 50 m: the filter's partner range outgrows the perception radius at speed.
    let mut short_sight = paper.clone();
    short_sight.safety.indicators.perception_radius = 50.0;
    for (scenario, name, label) in [
        (&paper, "fsa-pio", "fsa-pio"),
        (&paper, "pio", "pio"),
        (&paper, "cbf", "cbf"),
        (&filtered, "fsa-pio", "fsa-pio + filter"),
        (&short_sight, "cbf", "cbf R = 50 m"),
    ] {
        let controller = controller_by_name(name, scenario.apf, &scenario.optimiser).unwrap();
        let frame = calibrate(scenario, &RunOptions::default()).unwrap();
        let mut sim = Simulation::new(scenario, controller.as_ref(), frame, 0).unwrap();
        for _ in 0..sim.total_steps() {
            sim.step();
        }
        println!("paper {label}: {:016x}", digest(&sim));
    }
    for (kind, n, steps, name, filter_range) in [
        ("crossing", 2000, 20, "fsa-apf", 0.0),
        ("circle", 1000, 50, "fsa-apf", 0.0),
        ("crossing", 12_000, 3, "fsa-apf", 0.0),
        ("crossing", 3000, 10, "cbf", 0.0),
        ("circle", 1000, 30, "cbf", 0.0),
        // A partner range beyond the perception radius (R = 60 m).
        ("crossing", 3000, 10, "cbf", 100.0),
    ] {
        let mut scenario = swarm(kind, n);
        scenario.filter.range = filter_range;
        let controller = controller_by_name(name, scenario.apf, &scenario.optimiser).unwrap();
        let mut sim = simulation(&scenario, controller.as_ref());
        for _ in 0..steps {
            sim.step();
        }
        let mut label = if name == "fsa-apf" { String::new() } else { format!(" {name}") };
        if filter_range > 0.0 {
            label += &format!(" range {filter_range} m");
        }
        println!("{kind} {n} x {steps}{label}: {:016x}", digest(&sim));
    }
}

/// A simulation of `scenario` under `controller` in the general frame of its row layout
/// (the swarms' own R and cap would otherwise have them calibrated on themselves).
fn timed_simulation<'c>(
    scenario: &Scenario,
    controller: &'c dyn fsapio_core::control::controller::Controller,
) -> Simulation<'c> {
    let layout = Scenario::antipodal(8, 40.0, 1, 0.0);
    let frame = general_frame(&layout).unwrap().expect("the general frame covers the 9-column layout");
    Simulation::new(scenario, controller, frame, 0).unwrap()
}

/// (wall, CPU) seconds per step of `steps` steps of `sim`, after one untimed step.
fn time_steps(sim: &mut Simulation, steps: usize) -> (f64, f64) {
    sim.step();
    let (start, cpu_start) = (Instant::now(), cpu_seconds());
    for _ in 0..steps {
        sim.step();
    }
    (start.elapsed().as_secs_f64() / steps as f64, (cpu_seconds() - cpu_start) / steps as f64)
}

/// The roofline lines of `roofline.rs`: of `args[0]` (both geometries when absent) with
/// `args[1]` drones (10 000) over `args[2]` steps (20).
fn print_roofline(args: &[String]) {
    let kinds = args.first().map_or(vec!["circle", "crossing"], |kind| vec![kind.as_str()]);
    let n: usize = args.get(1).map_or(10_000, |s| s.parse().unwrap());
    let steps: usize = args.get(2).map_or(20, |s| s.parse().unwrap());
    let machine = roofline::Machine::measure();
    for kind in kinds {
        let scenario = swarm(kind, n);
        let controller = controller_by_name("fsa-apf", scenario.apf, &scenario.optimiser).unwrap();
        let mut sim = timed_simulation(&scenario, controller.as_ref());
        let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let (_, cpu) = one_thread.install(|| time_steps(&mut sim, steps));
        let p = &scenario.safety.indicators;
        let h = roofline::Neighbourhood::of(sim.positions(), p.perception_radius, p.max_neighbors, p.d0);
        let frame = sim.safety_model();
        let work = roofline::Work::fsa_apf(&h, frame.n_features, frame.n_components());
        println!("{}", roofline::report(kind, n, &h, &work, &machine, cpu / n as f64));
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("digest") => return print_digests(),
        Some("roofline") => return print_roofline(&args[2..]),
        _ => {}
    }
    let kind = args.get(1).map_or("circle", String::as_str);
    let n: usize = args.get(2).map_or(10_000, |s| s.parse().unwrap());
    let steps: usize = args.get(3).map_or(5, |s| s.parse().unwrap());
    let controller = args.get(4).map_or("fsa-apf", String::as_str);
    let mut scenario = swarm(kind, n);
    if args.get(5).map(String::as_str) == Some("uncapped") {
        scenario.safety.indicators.max_neighbors = None;
    }
    let controller = controller_by_name(controller, scenario.apf, &scenario.optimiser).unwrap();
    let mut sim = timed_simulation(&scenario, controller.as_ref());
    let (per_step, cpu_per_step) = time_steps(&mut sim, steps);
    println!(
        "{kind} N={n}: {:.3} ms per step, {:.3} µs per agent-step, {:.3e} agent-steps/s, cpu {:.3} ms per step",
        per_step * 1e3,
        per_step * 1e6 / n as f64,
        n as f64 / per_step,
        cpu_per_step * 1e3
    );
}
