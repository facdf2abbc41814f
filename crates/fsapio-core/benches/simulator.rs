//! One simulated step of the antipodal circle at N = 100, 1 000, 10 000 (constant
//! density: 30 m between neighbours on the circle, so ~20 within R = 300 m) under `apf` and `fsa-apf`, and the
//! whole paper scenario (200 s at Δt = 0.05 s, calibration included).
//! Throughput is reported in agent-steps per second.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::{calibrate, snapshot_frame};
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::SafetyModel;
use std::hint::black_box;
use std::time::Duration;

fn antipodal(n: usize) -> (Scenario, SafetyModel) {
    let radius = 30.0 * n as f64 / std::f64::consts::TAU;
    let scenario = Scenario::antipodal(n, radius, 1, 4.0);
    let model = snapshot_frame(&scenario).unwrap();
    (scenario, model)
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("antipodal_step");
    for n in [100, 1_000, 10_000] {
        let (scenario, model) = antipodal(n);
        group.throughput(Throughput::Elements(n as u64));
        if n >= 10_000 {
            group.sample_size(10);
        }
        for name in ["apf", "fsa-apf"] {
            let controller = controller_by_name(name, scenario.apf, &scenario.optimiser).unwrap();
            let start = Simulation::new(&scenario, controller.as_ref(), model.clone(), 0).unwrap();
            // Always the first step from the initial state: a long-running simulation
            // would converge on the circle's centre and measure a much denser swarm.
            group.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter_batched(|| start.clone(), |mut sim| sim.step(), BatchSize::LargeInput)
            });
        }
    }
    group.finish();
}

fn paper(c: &mut Criterion) {
    let mut group = c.benchmark_group("paper_whole_run");
    group.sample_size(10);
    let scenario = Scenario::paper(0, 1.0);
    let steps = (scenario.sim.duration / scenario.sim.dt).round() as u64;
    group.throughput(Throughput::Elements(steps * scenario.positions.len() as u64));
    for name in ["apf", "fsa-apf"] {
        let controller = controller_by_name(name, scenario.apf, &scenario.optimiser).unwrap();
        group.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    Simulation::new(
                        &scenario,
                        controller.as_ref(),
                        calibrate(&scenario, &RunOptions::default()).unwrap(),
                        0,
                    )
                    .unwrap()
                    .run(&RunOptions::every(1))
                    .unwrap(),
                )
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = step, paper
}
criterion_main!(benches);
