//! The optimisers' look-ahead cost.

use fsapio_core::control::controller::Apf;
use fsapio_core::control::lookahead::LookAhead;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::calibration::calibrate;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;

#[test]
fn a_zero_horizon_reproduces_the_current_indicator_row() {
    let scenario = Scenario::paper(2, 1.0);
    let apf = Apf { params: scenario.apf };
    let mut sim = Simulation::new(&scenario, &apf, calibrate(&scenario).unwrap(), 0).unwrap();
    for _ in 0..1500 {
        sim.step();
    }
    let m = sim.indicator_rows().len() / scenario.positions.len();
    let ctx = sim.context();
    for i in 0..scenario.positions.len() {
        let mut look = LookAhead::new(&ctx, i, 0.0);
        let row = look.predicted_row(&Vector::new(3.0, -2.0, 1.0)).to_vec();
        let expected = &sim.indicator_rows()[i * m..(i + 1) * m];
        for (k, (a, b)) in row.iter().zip(expected).enumerate() {
            assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "drone {i} column {k}: {a} vs {b}");
        }
        assert_eq!(look.cost(&Vector::zeros()), sim.scores()[i]);
    }
}

#[test]
fn accelerating_toward_an_oncoming_drone_costs_more_than_braking() {
    // Two drones head-on along x (5 m lateral offset), each with its own goal behind the
    // other; the frame is calibrated on the APF run of this very scenario.
    let (a, b) = (Vector::new(-600.0, 0.0, 60.0), Vector::new(600.0, 5.0, 60.0));
    let groups = vec![
        Group {
            start: a,
            goal: Vector::new(600.0, 0.0, 60.0),
            cruise_speed: 10.0,
            members: vec![0],
            slots: vec![Vector::zeros()],
        },
        Group {
            start: b,
            goal: Vector::new(-600.0, 5.0, 60.0),
            cruise_speed: 10.0,
            members: vec![1],
            slots: vec![Vector::zeros()],
        },
    ];
    let scenario = Scenario::new(
        "head-on",
        vec![a, b],
        vec![Vector::new(10.0, 0.0, 0.0), Vector::new(-10.0, 0.0, 0.0)],
        groups,
        vec![],
    );
    let apf = Apf { params: scenario.apf };
    let mut sim = Simulation::new(&scenario, &apf, calibrate(&scenario).unwrap(), 0).unwrap();
    while (sim.positions()[1] - sim.positions()[0]).norm() > 150.0 {
        sim.step();
    }
    let ctx = sim.context();
    let mut look = LookAhead::new(&ctx, 0, 1.0);
    let toward = (ctx.positions[1] - ctx.positions[0]).normalize() * 10.0;
    let (closer, braking) = (look.cost(&toward), look.cost(&-toward));
    assert!(closer > braking, "{closer} vs {braking}");
    let (p, v) = look.predicted_state(&Vector::new(100.0, 0.0, 0.0));
    assert!(v.norm() <= 15.0 + 1e-12);
    assert!((p - ctx.positions[0]).norm() <= 15.0 + 1e-9);
}

#[test]
fn a_snapshot_sees_what_the_simulator_sees_and_refines_as_the_controller_does() {
    use fsapio_core::control::apf::apf_acceleration;
    use fsapio_core::control::lookahead::CostKind;
    use fsapio_core::control::refined::{optimise_direction, OptimisedApf, Optimiser};
    use fsapio_core::control::snapshot::Snapshot;
    use fsapio_core::{ObstacleField, PioVariant};

    let scenario = Scenario::paper(2, 1.0);
    let model = calibrate(&scenario).unwrap();
    let apf = Apf { params: scenario.apf };
    let mut sim = Simulation::new(&scenario, &apf, model.clone(), 0).unwrap();
    for _ in 0..1500 {
        sim.step();
    }
    let snapshot = Snapshot::new(
        sim.positions().to_vec(),
        sim.velocities().to_vec(),
        ObstacleField::new(scenario.obstacle_list().unwrap()),
        model,
        scenario.safety.indicators,
        scenario.sim.limits(),
    )
    .unwrap();
    assert_eq!(snapshot.scores(), sim.scores());
    let (ctx, own) = (sim.context(), snapshot.context());
    assert_eq!(own.neighbors, ctx.neighbors);
    let controller = OptimisedApf::named("fsa-pio", scenario.apf, &scenario.optimiser).unwrap();
    let optimiser = Optimiser::Pio(scenario.optimiser.pio(PioVariant::Improved));
    let horizon = scenario.optimiser.horizon;
    let horizons = (horizon, scenario.optimiser.trigger_horizon);
    for i in 0..scenario.positions.len() {
        let a = apf_acceleration(
            &ctx.drone(i),
            ctx.neighbors.of(i),
            ctx.obstacles,
            &scenario.apf,
            scenario.apf.fixed_gains(),
        );
        let seed = 100 + i as u64;
        // The paper's score cost: a snapshot (whose targets are its positions) and the
        // simulation agree bit for bit.
        let score = (CostKind::Score, 0.0);
        let in_sim = optimise_direction(&ctx, i, a, &optimiser, horizons, score, seed).unwrap();
        assert_eq!(snapshot.optimise_direction(i, a, &optimiser, horizons, score, seed).unwrap(), in_sim);
        assert_eq!(snapshot.lookahead_cost(i, a, horizon).unwrap(), in_sim.apf_cost);
        assert!(in_sim.best_cost <= in_sim.apf_cost && in_sim.nfev <= 2269);
        // The controller refines with the scenario's cost (ranked, with progress).
        let ranked = (scenario.optimiser.cost, scenario.optimiser.progress_weight);
        let own_cost = optimise_direction(&ctx, i, a, &optimiser, horizons, ranked, seed).unwrap();
        assert_eq!(controller.refine(&ctx, i, a, seed), own_cost.acceleration);
    }
}
