//! The optimisers' look-ahead cost.

use fsapio_core::control::controller::Apf;
use fsapio_core::control::lookahead::LookAhead;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;

#[test]
fn a_zero_horizon_reproduces_the_current_indicator_row() {
    let scenario = Scenario::paper(2, 1.0);
    let apf = Apf { params: scenario.apf };
    let mut sim =
        Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0).unwrap();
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
        // The look-ahead sums Barrat's numerator grouped differently (Σ_j w_ij |N_j ∩ N_i|).
        let (cost, score) = (look.cost(&Vector::zeros()), sim.scores()[i]);
        assert!((cost - score).abs() <= 1e-12, "drone {i}: {cost} vs {score}");
    }
}

#[test]
fn the_predicted_row_is_the_indicator_row_at_the_predicted_positions() {
    use fsapio_core::control::controller::Limits;
    use fsapio_core::control::snapshot::Snapshot;
    use fsapio_core::{compute_indicators, IndicatorParams, ObstacleField, RowMajorView, SafetyModel};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    // Drone 0 flies +x at 12 m/s; 30 others within R = 300 m of it, a third of them
    // just inside R behind it, so that accelerating forward drops some of them from its
    // predicted list (the clustering's "left the list" path) while the others stay.
    // The frame has the eight columns and closest_approach (the default columns); the
    // ninth is checked against closest_approach over the predicted neighbours within R.
    use fsapio_core::safety::closest_approach::closest_approach;
    let params = IndicatorParams::default();
    let mut left_seen = 0;
    for seed in 0..20 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut positions = vec![Vector::zeros()];
        while positions.len() < 31 {
            let p = Vector::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if p.norm() <= 1.0 && p.norm() > 0.05 {
                let behind = positions.len() % 3 == 0;
                positions.push(if behind { Vector::new(-296.0, 0.0, 0.0) + p * 3.0 } else { p * 250.0 });
            }
        }
        let mut velocities: Vec<Vector> = (0..31)
            .map(|_| {
                Vector::new(
                    rng.random_range(-4.0..4.0),
                    rng.random_range(-4.0..4.0),
                    rng.random_range(-4.0..4.0),
                )
            })
            .collect();
        velocities[0] = Vector::new(12.0, 0.0, 0.0);
        let rows = compute_indicators(&positions, &velocities, &params).unwrap().matrix();
        // a ninth column (any values: the frame's width is what the snapshot checks)
        let wide: Vec<f64> = rows
            .data
            .chunks_exact(rows.cols)
            .enumerate()
            .flat_map(|(i, row)| row.iter().copied().chain([i as f64 * 0.1]))
            .collect();
        let model =
            SafetyModel::fit(RowMajorView::new(&wide, rows.rows, rows.cols + 1).unwrap(), 0.9).unwrap();
        let snapshot = Snapshot::new(
            positions.clone(),
            velocities.clone(),
            ObstacleField::default(),
            model,
            params,
            Limits::default(),
        )
        .unwrap();
        let ctx = snapshot.context();
        assert_eq!(ctx.neighbors.of(0).len(), 30, "seed {seed}: every drone starts within R");
        let horizon = 1.0;
        let mut look = LookAhead::new(&ctx, 0, horizon);
        for a in [Vector::new(10.0, 0.0, 0.0), Vector::new(0.0, 8.0, -3.0), Vector::new(-10.0, 1.0, 0.0)] {
            let (p1, v1) = look.predicted_state(&a);
            let mut predicted: Vec<Vector> =
                positions.iter().zip(&velocities).map(|(p, v)| p + v * horizon).collect();
            predicted[0] = p1;
            let mut moving = velocities.clone();
            moving[0] = v1;
            let expected = compute_indicators(&predicted, &moving, &params).unwrap().matrix();
            let row = look.predicted_row(&a).to_vec();
            for (k, (got, want)) in row.iter().zip(&expected.data[..8]).enumerate() {
                assert!(
                    (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "seed {seed}, a {a:?}, column {k}: {got} vs {want}"
                );
            }
            let within: Vec<(Vector, Vector)> = (1..predicted.len())
                .filter(|&j| (predicted[j] - p1).norm() <= params.perception_radius)
                .map(|j| (predicted[j], moving[j]))
                .collect();
            let want = closest_approach(&p1, &v1, within, params.approach_horizon, params.perception_radius);
            assert_eq!(row.len(), 9);
            assert!((row[8] - want).abs() <= 1e-12 * (1.0 + want.abs()), "seed {seed}: {} vs {want}", row[8]);
            left_seen += usize::from(row[4] < 30.0);
        }
    }
    assert!(left_seen > 5, "only {left_seen} cases had a neighbour leave the predicted list");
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
    let mut sim =
        Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0).unwrap();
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
    use fsapio_core::control::field::apf_acceleration;
    use fsapio_core::control::lookahead::CostKind;
    use fsapio_core::control::refined::{optimise_direction, OptimisedApf, Optimiser};
    use fsapio_core::control::snapshot::Snapshot;
    use fsapio_core::{ObstacleField, PioVariant};

    let scenario = Scenario::paper(2, 1.0);
    let model = calibrate(&scenario, &RunOptions::default()).unwrap();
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
