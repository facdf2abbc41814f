//! How close does the optimiser get to the best direction? On recorded high-risk
//! situations of fsa-pio flights (every drone in the high-risk zone at every `EVERY`-th
//! step), the cost the controller's optimiser reaches is compared with the least cost
//! over 2 000 directions on a Fibonacci sphere (the same look-ahead,
//! [`refinement_lookahead`], the same |a^APF|), for improved PIO (fsa-pio's), canonical
//! PIO and PSO, each with the controller's evaluation budget (2 269, 2 116, 2 020), and
//! improved PIO without the stall stop; with the evaluations each made.
//!
//! `cargo run --release -p fsapio-core --example pio_vs_dense -- [SCENARIO [SEEDS [EVERY]]]`,
//! SCENARIO one of paper, antipodal (16 drones, radius 150 m), crossing, forest,
//! corridor; prints, per optimiser, the quartiles and 90th percentile of f_opt − f_dense (negative: the
//! optimiser found a better direction than the 2 000), the share within 1e-3 of the
//! dense best or better, and the share that improved on a^APF.
use fsapio_core::control::controller::FsaApf;
use fsapio_core::control::field::apf_acceleration;
use fsapio_core::control::refined::{optimise_direction, refinement_lookahead, OptimisedApf, Optimiser};
use fsapio_core::math::fibonacci_sphere;
use fsapio_core::optimizers::pio::{PioParams, PioVariant};
use fsapio_core::safety::zones::Zone;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;

/// The scenario `name` with `seed`; seed 0 is the nominal geometry (no perturbation),
/// the one the frame is calibrated on, as `fsapio.compare` does.
fn build(name: &str, seed: u64) -> Scenario {
    let p = if seed == 0 { 0.0 } else { 1.0 };
    match name {
        "paper" => Scenario::paper(seed, p),
        "antipodal" => Scenario::antipodal(16, 150.0, seed, p),
        "crossing" => Scenario::crossing(5, seed, p),
        "forest" => Scenario::forest(10, 40, seed),
        "corridor" => Scenario::corridor(5, 200.0, seed, p),
        other => panic!("unknown scenario {other}"),
    }
}

/// The quartiles and the 90th percentile (nearest rank).
fn quantiles(mut x: Vec<f64>) -> [f64; 4] {
    x.sort_by(f64::total_cmp);
    let at = |q: f64| x[((x.len() - 1) as f64 * q).round() as usize];
    [at(0.25), at(0.5), at(0.75), at(0.9)]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("antipodal", String::as_str);
    let seeds: u64 = args.get(2).map_or(2, |s| s.parse().expect("SEEDS: an integer"));
    let every: usize = args.get(3).map_or(10, |s| s.parse().expect("EVERY: an integer"));
    let directions = fibonacci_sphere(2000);
    let optimisers = |params: &fsapio_core::control::refined::OptimiserParams| {
        [
            ("improved PIO", Optimiser::Pio(params.pio(PioVariant::Improved))),
            ("canonical PIO", Optimiser::Pio(params.pio(PioVariant::Canonical))),
            ("PSO", Optimiser::Pso(params.pso())),
            (
                "improved PIO, no stall stop",
                Optimiser::Pio(PioParams { stall_iterations: 0, ..params.pio(PioVariant::Improved) }),
            ),
        ]
    };
    let mut gaps: Vec<Vec<f64>> = vec![Vec::new(); 4];
    let mut evaluations: Vec<Vec<f64>> = vec![Vec::new(); 4];
    let mut improved = [0usize; 4];
    let mut room = Vec::new();
    for seed in 1..=seeds {
        let scenario = build(name, seed);
        let params = scenario.optimiser;
        let controller = OptimisedApf::named("fsa-pio", scenario.apf, &params).expect("fsa-pio");
        let field = FsaApf { params: scenario.apf };
        let frame = calibrate(&build(name, 0), &RunOptions::default()).expect("calibration");
        let mut sim = Simulation::new(&scenario, &controller, frame, seed).expect("simulation");
        let steps = (scenario.sim.duration / scenario.sim.dt).round() as usize;
        let horizons = (params.horizon, params.trigger_horizon);
        let cost = (params.cost, params.progress_weight);
        for step in 0..steps {
            if step % every == 0 {
                let ctx = sim.context();
                for i in 0..ctx.positions.len() {
                    if ctx.zones[i] != Zone::HighRisk {
                        continue;
                    }
                    let gains = field.gains(ctx.scores[i], ctx.zones[i]);
                    let a_apf = apf_acceleration(
                        &ctx.drone(i),
                        ctx.neighbors.of(i),
                        ctx.obstacles,
                        &scenario.apf,
                        gains,
                    );
                    let magnitude = a_apf.norm();
                    if magnitude == 0.0 {
                        continue;
                    }
                    let mut look = refinement_lookahead(&ctx, i, &a_apf, horizons, cost);
                    let apf_cost = look.cost(&a_apf);
                    let dense =
                        directions.iter().map(|u| look.cost(&(u * magnitude))).fold(f64::INFINITY, f64::min);
                    room.push(apf_cost - dense);
                    for (k, (_, optimiser)) in optimisers(&params).iter().enumerate() {
                        let found =
                            optimise_direction(&ctx, i, a_apf, optimiser, horizons, cost, seed ^ step as u64)
                                .expect("optimiser");
                        gaps[k].push(found.best_cost - dense);
                        evaluations[k].push(found.nfev as f64);
                        improved[k] += usize::from(found.improved());
                    }
                }
            }
            sim.step();
        }
    }
    let n = room.len();
    println!("{name}: {n} high-risk situations ({seeds} seeds, every {every}th step)");
    if n == 0 {
        return;
    }
    let [r1, r2, r3, r9] = quantiles(room);
    println!("f(a^APF) − f_dense: quartiles {r1:.4} {r2:.4} {r3:.4}, 90th percentile {r9:.4}");
    let differ = gaps[0].iter().zip(&gaps[1]).filter(|(a, b)| a != b).count();
    println!("improved and canonical PIO differ in {differ} of {n}");
    println!("| optimiser | f_opt − f_dense: quartiles / 90th percentile | within 1e-3 or better | improved on a^APF | evaluations: median (quartiles) |");
    println!("|---|--:|--:|--:|--:|");
    for (k, (label, _)) in optimisers(&build(name, 0).optimiser).iter().enumerate() {
        let within = gaps[k].iter().filter(|g| **g <= 1e-3).count() as f64 / n as f64;
        let [q1, q2, q3, q9] = quantiles(gaps[k].clone());
        let [e1, e2, e3, _] = quantiles(evaluations[k].clone());
        println!(
            "| {label} | {q1:.4} / {q2:.4} / {q3:.4} / {q9:.4} | {:.0}% | {:.0}% | {e2:.0} ({e1:.0}–{e3:.0}) |",
            100.0 * within,
            100.0 * improved[k] as f64 / n as f64
        );
    }
}
