//! The optimiser-based controllers: fusion never worsens the look-ahead cost, the
//! baselines' trigger, determinism, and no collision on the paper scenario.

use fsapio_core::control::controller::Apf;
use fsapio_core::control::field::apf_acceleration;
use fsapio_core::control::lookahead::LookAhead;
use fsapio_core::control::refined::{conflict_near, OptimisedApf};
use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;

fn head_on() -> Scenario {
    let (a, b) = (Vector::new(-600.0, 0.0, 60.0), Vector::new(600.0, 5.0, 60.0));
    let group = |start: Vector, goal: Vector, i: usize| Group {
        start,
        goal,
        cruise_speed: 10.0,
        members: vec![i],
        slots: vec![Vector::zeros()],
    };
    let groups =
        vec![group(a, Vector::new(600.0, 0.0, 60.0), 0), group(b, Vector::new(-600.0, 5.0, 60.0), 1)];
    let velocities = vec![Vector::new(10.0, 0.0, 0.0), Vector::new(-10.0, 0.0, 0.0)];
    Scenario::new("head-on", vec![a, b], velocities, groups, vec![])
}

fn advance_until(sim: &mut Simulation<'_>, separation: f64) {
    while (sim.positions()[1] - sim.positions()[0]).norm() > separation {
        sim.step();
    }
}

#[test]
fn fusion_never_makes_the_predicted_cost_worse() {
    let scenario = head_on();
    let apf = Apf { params: scenario.apf };
    let mut sim =
        Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0).unwrap();
    advance_until(&mut sim, 120.0);
    for name in ["fsa-pio", "fsa-pso", "pio", "pso"] {
        let controller = OptimisedApf::named(name, scenario.apf, &scenario.optimiser).unwrap();
        for step in 0..20 {
            let ctx = sim.context();
            for i in 0..2 {
                let a_apf = apf_acceleration(
                    &ctx.drone(i),
                    ctx.neighbors.of(i),
                    ctx.obstacles,
                    &scenario.apf,
                    scenario.apf.fixed_gains(),
                );
                let fused = controller.refine(&ctx, i, a_apf, 7 + step);
                // The controller's own cost: ranked, its collision term over T_c.
                let params = &scenario.optimiser;
                let mut look = LookAhead::new(&ctx, i, params.horizon)
                    .with_cost(params.cost, params.progress_weight)
                    .with_conflict_horizon(params.trigger_horizon);
                assert!(look.cost(&fused) <= look.cost(&a_apf), "{name} drone {i}");
                assert!((fused.norm() - a_apf.norm()).abs() <= 1e-9 * (1.0 + a_apf.norm()));
            }
            sim.step();
        }
    }
}

#[test]
fn the_baselines_trigger_fires_only_when_a_conflict_is_near() {
    let scenario = head_on();
    let apf = Apf { params: scenario.apf };
    let mut sim =
        Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0).unwrap();
    advance_until(&mut sim, 290.0);
    assert!(!conflict_near(&sim.context(), 0, 3.0), "closing at 20 m/s from 290 m: 14 s away");
    advance_until(&mut sim, 60.0);
    assert!(conflict_near(&sim.context(), 0, 3.0), "closing from 60 m: within 3 s");
}

#[test]
fn optimised_controllers_are_deterministic_and_collision_free_on_the_paper_scenario() {
    let frame = calibrate(&Scenario::paper(0, 0.0), &RunOptions::default()).unwrap();
    for name in ["fsa-pio", "pio", "pso", "fsa-pso"] {
        for seed in 0..3 {
            let scenario = Scenario::paper(seed, 1.0);
            let controller = controller_by_name(name, scenario.apf, &scenario.optimiser).unwrap();
            let run = || {
                Simulation::new(&scenario, controller.as_ref(), frame.clone(), seed)
                    .unwrap()
                    .run(&RunOptions::every(200))
                    .unwrap()
            };
            let (a, b) = (run(), run());
            assert_eq!(a, b, "{name} seed {seed}");
            assert_eq!(a.metrics["collisions"], 0.0, "{name} seed {seed}");
        }
    }
}

#[test]
fn fsa_pio_has_no_collision_on_twenty_paper_seeds() {
    let frame = calibrate(&Scenario::paper(0, 0.0), &RunOptions::default()).unwrap();
    for seed in 0..20 {
        let scenario = Scenario::paper(seed, 1.0);
        let controller = controller_by_name("fsa-pio", scenario.apf, &scenario.optimiser).unwrap();
        let out = Simulation::new(&scenario, controller.as_ref(), frame.clone(), seed)
            .unwrap()
            .run(&RunOptions::every(4000))
            .unwrap();
        assert_eq!(out.metrics["collisions"], 0.0, "seed {seed}");
    }
}
