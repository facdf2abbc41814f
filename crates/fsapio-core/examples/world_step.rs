//! The cost of a step in the world of docs/method.md §7 beside the same step in the
//! ideal world, interleaved in one process:
//!
//! ```text
//! cargo run --release -p fsapio-core --example world_step -- [N [STEPS [ROUNDS [CONTROLLER [WARM-UP]]]]]
//! ```
//!
//! Two simulations of [`Scenario::dense_crossing`] (N drones, default 10 000, R = 60 m,
//! the 10 nearest neighbours), one ideal and one with every effect on — planar flight,
//! σ_p = 0.5 m, σ_v = 0.2 m/s, a 0.2 s delay, 10% loss, a 0.1 s actuator lag, a 3 m/s
//! wind with 1 m/s gusts and every fifth drone non-cooperative — flown by CONTROLLER
//! (default `cbf`), each first flown
//! WARM-UP steps (default 60, 3 s: the drones start at rest, where the ideal filter's
//! partner range — the braking distance at the swarm's speed — is smallest), then
//! ROUNDS rounds (default 5) of STEPS steps (default 3) each, the two alternating.
//! Prints, per simulation, the best wall and CPU time per step (all threads, Linux
//! `/proc/self/task/*/schedstat`) over the rounds, and the ratio of the CPU times: the
//! world's cost per step in units of the ideal step's.
//! `ONLY=0` or `ONLY=1` times only the ideal or only the world's simulation (for a profiler,
//! e.g. `perf record`; the ratio is then meaningless).

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::snapshot_frame;
use fsapio_core::world::perception::{CommsParams, SenseParams};
use std::time::Instant;

#[path = "common/cpu.rs"]
mod cpu;
use cpu::cpu_seconds;

/// The dense crossing with every effect of docs/method.md §7 on.
fn in_the_world(mut scenario: Scenario) -> Scenario {
    scenario.sim.planar = true;
    scenario.sense = SenseParams { position_noise: 0.5, velocity_noise: 0.2 };
    scenario.comms = CommsParams { delay: 0.2, loss: 0.1 };
    scenario.sim.actuator_lag = 0.1;
    scenario.wind.x = 3.0;
    scenario.wind.gust = 1.0;
    scenario.cooperative = (0..scenario.positions.len()).map(|i| i % 5 != 0).collect();
    scenario
}

#[inline(never)]
fn warm(sim: &mut Simulation<'_>, steps: usize) {
    for _ in 0..steps {
        sim.step();
    }
}

/// (wall, cpu) seconds per step of `steps` steps of `sim`.
#[inline(never)]
fn time_steps(sim: &mut Simulation<'_>, steps: usize) -> (f64, f64) {
    let (start, cpu) = (Instant::now(), cpu_seconds());
    for _ in 0..steps {
        sim.step();
    }
    (start.elapsed().as_secs_f64() / steps as f64, (cpu_seconds() - cpu) / steps as f64)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(10_000, |s| s.parse().unwrap());
    let steps: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let rounds: usize = args.get(3).map_or(5, |s| s.parse().unwrap());
    let name = args.get(4).map_or("cbf", String::as_str);
    let warm_up: usize = args.get(5).map_or(60, |s| s.parse().unwrap());
    let ideal = Scenario::dense_crossing(n, 1);
    let world = in_the_world(ideal.clone());
    let controller = controller_by_name(name, ideal.apf, &ideal.optimiser).unwrap();
    let frame = snapshot_frame(&ideal).unwrap();
    let mut sims = [
        Simulation::new(&ideal, controller.as_ref(), frame.clone(), 0).unwrap(),
        Simulation::new(&world, controller.as_ref(), frame, 0).unwrap(),
    ];
    for sim in &mut sims {
        warm(sim, warm_up.max(1));
    }
    let mut best = [(f64::INFINITY, f64::INFINITY); 2];
    let only: Option<usize> = std::env::var("ONLY").ok().map(|s| s.parse().unwrap());
    for _ in 0..rounds {
        for (k, (sim, best)) in sims.iter_mut().zip(&mut best).enumerate() {
            if only.is_some_and(|o| o != k) {
                continue;
            }
            let (wall, cpu) = time_steps(sim, steps);
            *best = (best.0.min(wall), best.1.min(cpu));
        }
    }
    for (label, (wall, cpu)) in ["ideal world", "every effect on"].iter().zip(best) {
        println!(
            "{label}: N = {n}, {name}: best {:.1} ms wall, {:.1} ms cpu per step",
            wall * 1e3,
            cpu * 1e3
        );
    }
    println!(
        "cpu ratio (every effect on / ideal): {:.2}; wall ratio {:.2} ({rounds} rounds of {steps} steps, interleaved, best of each)",
        best[1].1 / best[0].1,
        best[1].0 / best[0].0
    );
}
