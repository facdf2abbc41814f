//! fsa-pio against fsa-apf at the state where the zones fire, in Rust (the window of
//! `benchmarks/bench_simulator.py --fire`, without Python around it, for profiling and
//! quick A/B timings of the look-ahead):
//!
//! ```text
//! cargo run --release --example fire_window -- [REPEATS [only CONTROLLER]]
//! ```
//!
//! The 1 000-drone antipodal circle (30 m between neighbours, jitter 4) with the frame
//! calibrated on its 100-drone version, flown under fsa-apf in blocks of 20 steps until
//! the high-risk share first exceeds 10%; from the last block-end state with the largest
//! share ≤ 10%, fsa-apf and fsa-pio each fly 20 steps, interleaved `REPEATS` times (default
//! 3). Printed: the best wall time per step, the CPU time per step of that run (all
//! threads, Linux), and the CPU-time ratio. `only fsa-pio` times only that controller
//! (for `perf record`); the environment variable `FIRE_STEPS` (default 20) sets
//! the steps timed (fewer for `valgrind --tool=callgrind`). The frame and the state are cached
//! in `target/fire_window_frame.json` and `target/fire_window_state.json` (delete them after
//! a change to the calibration or to fsa-apf's flight).

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::safety::model::SafetyModel;
use fsapio_core::safety::zones::Zone;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::simulation::state::SimulationState;
use std::time::Instant;

/// Where the window's state is kept between runs (delete it after a change of the
/// simulator or the field: the state is fsa-apf's).
const CACHE: &str = "target/fire_window_state.json";
/// Where the frame is kept between runs (delete it after a change of the calibration).
const FRAME_CACHE: &str = "target/fire_window_frame.json";

fn circle(n: usize) -> Scenario {
    Scenario::antipodal(n, 30.0 * n as f64 / std::f64::consts::TAU, 0, 4.0)
}

fn high_risk_share(sim: &Simulation) -> f64 {
    let zones = sim.zones();
    zones.iter().filter(|z| **z == Zone::HighRisk).count() as f64 / zones.len() as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let repeats: usize = args.get(1).map_or(3, |s| s.parse().unwrap());
    let only = (args.get(2).map(String::as_str) == Some("only")).then(|| args[3].clone());
    // STEPS (default 20): fewer for callgrind.
    let steps: usize = std::env::var("FIRE_STEPS").map_or(20, |s| s.parse().unwrap());
    let scenario = circle(1000);
    let frame = match std::fs::read_to_string(FRAME_CACHE) {
        Ok(text) => SafetyModel::from_json(&text).unwrap(),
        Err(_) => {
            let frame = calibrate(&circle(100), &RunOptions::default()).unwrap();
            std::fs::write(FRAME_CACHE, frame.to_json()).unwrap();
            frame
        }
    };
    let apf = controller_by_name("fsa-apf", scenario.apf, &scenario.optimiser).unwrap();
    let cache = std::path::Path::new(CACHE);
    let state = match std::fs::read_to_string(cache) {
        Ok(text) => {
            println!("state read from {CACHE}; 20 steps, best of {repeats}");
            SimulationState::from_json(&text).unwrap()
        }
        Err(_) => {
            let mut sim = Simulation::new(&scenario, apf.as_ref(), frame.clone(), 0).unwrap();
            let (mut state, mut share, mut when) = (sim.state(), 0.0, 0.0);
            while sim.step_index() < sim.total_steps() {
                for _ in 0..20 {
                    sim.step();
                }
                let now = high_risk_share(&sim);
                if now > 0.10 {
                    break;
                }
                if now >= share {
                    (state, share, when) = (sim.state(), now, sim.time());
                }
            }
            std::fs::write(cache, state.to_json()).unwrap();
            println!("state at t = {when:.0} s, high-risk share {share:.3}; 20 steps, best of {repeats}");
            state
        }
    };
    let names: Vec<&str> = match &only {
        Some(name) => vec![name.as_str()],
        None => vec!["fsa-apf", "fsa-pio"],
    };
    let mut best = vec![(f64::INFINITY, 0.0, 0.0); names.len()];
    for _ in 0..repeats {
        for (k, name) in names.iter().enumerate() {
            let controller = controller_by_name(name, scenario.apf, &scenario.optimiser).unwrap();
            let mut run = Simulation::new(&scenario, controller.as_ref(), frame.clone(), 0).unwrap();
            run.restore_state(&state).unwrap();
            let (start, cpu) = (Instant::now(), cpu_seconds());
            for _ in 0..steps {
                run.step();
            }
            let per = steps as f64;
            let (wall, cpu) = (start.elapsed().as_secs_f64() / per, (cpu_seconds() - cpu) / per);
            if wall < best[k].0 {
                best[k] = (wall, cpu, high_risk_share(&run));
            }
        }
    }
    for (name, (wall, cpu, after)) in names.iter().zip(&best) {
        println!(
            "{name:8} {:9.2} ms/step wall {:9.2} ms/step cpu   high-risk share after {steps} steps {after:.3}",
            wall * 1e3,
            cpu * 1e3
        );
    }
    if best.len() == 2 {
        println!("fsa-pio / fsa-apf: {:.2}x wall, {:.2}x cpu", best[1].0 / best[0].0, best[1].1 / best[0].1);
    }
}

/// The CPU time of every thread of this process so far, s (Linux: the first field of
/// `/proc/self/task/*/schedstat`, in ns; 0 elsewhere).
fn cpu_seconds() -> f64 {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else { return 0.0 };
    let nanoseconds: u64 = tasks
        .flatten()
        .filter_map(|task| std::fs::read_to_string(task.path().join("schedstat")).ok())
        .filter_map(|line| line.split_whitespace().next()?.parse::<u64>().ok())
        .sum();
    nanoseconds as f64 * 1e-9
}
