//! The simulator end to end: the field is the gradient of its potential, drones reach
//! their goals and get around cylinders, limits hold, runs are reproducible.

use fsapio_core::control::apf::{apf_potential, ApfField, ApfParams, DroneState, FieldLimits};
use fsapio_core::control::controller::Apf;
use fsapio_core::control::field::apf_acceleration;
use fsapio_core::control::refined::OptimiserParams;
use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::Group;
use fsapio_core::{Cylinder, NeighborLists, Obstacle, ObstacleField, Vector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn single_drone(start: Vector, goal: Vector, obstacles: Vec<Cylinder>) -> Scenario {
    let group = Group { start, goal, cruise_speed: 10.0, members: vec![0], slots: vec![Vector::zeros()] };
    let mut scenario = Scenario::new("single", vec![start], vec![Vector::zeros()], vec![group], obstacles);
    scenario.sim.duration = 300.0;
    scenario
}

#[test]
fn the_conservative_field_is_minus_the_gradient_of_the_potential() {
    let params = ApfParams { field: ApfField::Paper, k_v: 0.0, swirl: 0.0, ..ApfParams::default() };
    let field = ObstacleField::new(vec![Obstacle::cylinder(0.0, 0.0, 30.0, 200.0).unwrap()]);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let gains = params.fixed_gains();
    for _ in 0..200 {
        let p = Vector::new(
            rng.random_range(-180.0..180.0),
            rng.random_range(-180.0..180.0),
            rng.random_range(5.0..190.0),
        );
        let neighbour = p + Vector::new(rng.random_range(-35.0..35.0), rng.random_range(-35.0..35.0), 0.0);
        let clearance = field.nearest_clearance(&p).unwrap().1.clearance;
        if clearance < 5.0 || (p - neighbour).norm() < 5.0 {
            continue;
        }
        let positions = vec![p, neighbour];
        let target = Vector::new(rng.random_range(-500.0..500.0), rng.random_range(-500.0..500.0), 60.0);
        let at = |positions: &[Vector]| {
            let owned = positions.to_vec();
            apf_potential(
                &DroneState {
                    index: 0,
                    positions: &owned,
                    velocities: &[Vector::zeros(); 2],
                    targets: &[target, target],
                    target_velocities: &[Vector::zeros(); 2],
                    limits: FieldLimits::default(),
                    radii: &[],
                    velocity: Vector::zeros(),
                    target,
                    target_velocity: Vector::zeros(),
                },
                &field,
                &params,
                gains,
            )
        };
        let lists = NeighborLists::brute_force(&positions, 300.0, None);
        let force = apf_acceleration(
            &DroneState {
                index: 0,
                positions: &positions,
                velocities: &[Vector::zeros(); 2],
                targets: &[target, target],
                target_velocities: &[Vector::zeros(); 2],
                limits: FieldLimits::default(),
                radii: &[],
                velocity: Vector::zeros(),
                target,
                target_velocity: Vector::zeros(),
            },
            lists.of(0),
            &field,
            &params,
            gains,
        );
        let h = 1e-4;
        for axis in 0..3 {
            let mut plus = positions.clone();
            plus[0][axis] += h;
            let mut minus = positions.clone();
            minus[0][axis] -= h;
            let gradient = (at(&plus) - at(&minus)) / (2.0 * h);
            let tolerance = 1e-5 * (1.0 + force.norm());
            assert!(
                (force[axis] + gradient).abs() < tolerance,
                "axis {axis} at {p:?}: force {} vs −∇U {}",
                force[axis],
                -gradient
            );
        }
    }
}

#[test]
fn obstacle_repulsion_points_away_from_the_cylinder() {
    let params = ApfParams { field: ApfField::Paper, k_a: 0.0, k_v: 0.0, swirl: 0.0, ..ApfParams::default() };
    let field = ObstacleField::new(vec![Obstacle::cylinder(0.0, 0.0, 30.0, 200.0).unwrap()]);
    for angle in (0..36).map(|k| k as f64 * 10f64.to_radians()) {
        let p = Vector::new(80.0 * angle.cos(), 80.0 * angle.sin(), 50.0);
        let positions = [p];
        let a = apf_acceleration(
            &DroneState {
                index: 0,
                positions: &positions,
                velocities: &[Vector::zeros()],
                targets: &[p],
                target_velocities: &[Vector::zeros()],
                limits: FieldLimits::default(),
                radii: &[],
                velocity: Vector::zeros(),
                target: p,
                target_velocity: Vector::zeros(),
            },
            &[],
            &field,
            &params,
            params.fixed_gains(),
        );
        let radial = Vector::new(angle.cos(), angle.sin(), 0.0);
        assert!(a.dot(&radial) > 0.0 && (a.normalize() - radial).norm() < 1e-9);
    }
}

#[test]
fn a_single_drone_reaches_its_goal_and_respects_the_limits() {
    let scenario = single_drone(Vector::new(0.0, 0.0, 60.0), Vector::new(1500.0, 300.0, 80.0), vec![]);
    let apf = Apf { params: scenario.apf };
    let out = Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0)
        .unwrap()
        .run(&RunOptions::every(1))
        .unwrap();
    assert_eq!(out.metrics["arrived_fraction"], 1.0);
    assert!(out.metrics["arrival_time"] < 200.0);
    let rec = &out.recording;
    let dt = scenario.sim.dt;
    for t in 1..rec.times.len() {
        let v = Vector::from_column_slice(&rec.velocities[3 * t..3 * t + 3]);
        let previous = Vector::from_column_slice(&rec.velocities[3 * (t - 1)..3 * t]);
        assert!(v.norm() <= scenario.sim.v_max * (1.0 + 1e-12));
        assert!((v - previous).norm() / dt <= scenario.sim.a_max * (1.0 + 1e-9));
    }
}

#[test]
fn a_drone_behind_a_cylinder_gets_around_it_with_the_swirl() {
    let obstacle = Cylinder { center_x: 600.0, center_y: 0.0, radius: 40.0, height: 200.0 };
    let scenario = single_drone(Vector::new(0.0, 0.0, 60.0), Vector::new(1200.0, 0.0, 60.0), vec![obstacle]);
    let apf = Apf { params: scenario.apf };
    let out = Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0)
        .unwrap()
        .run(&RunOptions::every(10))
        .unwrap();
    assert_eq!(out.metrics["arrived_fraction"], 1.0, "{:?}", out.metrics);
    assert_eq!(out.metrics["collisions"], 0.0);
    assert_eq!(out.metrics["stalled"], 0.0);
}

#[test]
fn without_the_swirl_the_local_minimum_is_detected_not_hidden() {
    let obstacle = Cylinder { center_x: 600.0, center_y: 0.0, radius: 40.0, height: 200.0 };
    let mut scenario =
        single_drone(Vector::new(0.0, 0.0, 60.0), Vector::new(1200.0, 0.0, 60.0), vec![obstacle]);
    scenario.apf.swirl = 0.0;
    let apf = Apf { params: scenario.apf };
    let out = Simulation::new(&scenario, &apf, calibrate(&scenario, &RunOptions::default()).unwrap(), 0)
        .unwrap()
        .run(&RunOptions::every(10))
        .unwrap();
    assert_eq!(out.metrics["arrived_fraction"], 0.0);
    assert_eq!(out.metrics["stalled"], 1.0, "{:?}", out.metrics);
}

#[test]
fn fsa_apf_has_no_collision_on_twenty_paper_seeds() {
    let controller =
        controller_by_name("fsa-apf", ApfParams::default(), &OptimiserParams::default()).unwrap();
    let frame = calibrate(&Scenario::paper(0, 0.0), &RunOptions::default()).unwrap();
    for seed in 0..20 {
        let scenario = Scenario::paper(seed, 1.0);
        let out = Simulation::new(&scenario, controller.as_ref(), frame.clone(), seed)
            .unwrap()
            .run(&RunOptions::every(100))
            .unwrap();
        assert_eq!(out.metrics["collisions"], 0.0, "seed {seed}: {:?}", out.metrics);
        assert!(out.metrics.values().all(|v| v.is_finite()));
    }
}

#[test]
fn the_same_seed_gives_the_same_run() {
    let scenario = Scenario::crossing(4, 7, 1.0);
    let controller = controller_by_name("fsa-apf", scenario.apf, &scenario.optimiser).unwrap();
    let a = Simulation::new(
        &scenario,
        controller.as_ref(),
        calibrate(&scenario, &RunOptions::default()).unwrap(),
        5,
    )
    .unwrap()
    .run(&RunOptions::every(7))
    .unwrap();
    let b = Simulation::new(
        &scenario,
        controller.as_ref(),
        calibrate(&scenario, &RunOptions::default()).unwrap(),
        5,
    )
    .unwrap()
    .run(&RunOptions::every(7))
    .unwrap();
    assert_eq!(a, b);
}

#[test]
fn bad_scenarios_are_rejected_with_the_field_named() {
    let mut scenario = Scenario::paper(0, 0.0);
    scenario.sim.dt = -0.05;
    assert!(scenario.validate().unwrap_err().to_string().contains("dt must be finite and > 0"));
    let inside = Cylinder { center_x: 0.0, center_y: 0.0, radius: 10.0, height: 200.0 };
    let scenario = single_drone(Vector::new(0.0, 0.0, 60.0), Vector::new(100.0, 0.0, 60.0), vec![inside]);
    assert!(scenario.validate().unwrap_err().to_string().contains("drone 0 starts inside obstacle 0"));
    let empty = Scenario::new("empty", vec![], vec![], vec![], vec![]);
    assert!(empty.validate().unwrap_err().to_string().contains("no drones"));
    let unknown =
        controller_by_name("orca2", ApfParams::default(), &OptimiserParams::default()).err().unwrap();
    assert!(unknown.to_string().contains("unknown controller"));
}

/// Serial and parallel steps are bit-identical: a 3 000-drone fsa-apf run (above every
/// parallel threshold) in a rayon pool of 1 thread and of 2.
#[test]
fn one_and_two_threads_give_identical_runs() {
    let n = 3000;
    let mut scenario = Scenario::antipodal(n, 30.0 * n as f64 / std::f64::consts::TAU, 1, 4.0);
    scenario.safety.indicators.max_neighbors = Some(10);
    scenario.sim.duration = 0.5;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let controller = controller_by_name("fsa-apf", scenario.apf, &scenario.optimiser).unwrap();
            let frame = calibrate(&scenario, &RunOptions::default()).unwrap();
            Simulation::new(&scenario, controller.as_ref(), frame, 0)
                .unwrap()
                .run(&RunOptions::every(1))
                .unwrap()
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one.recording.positions, two.recording.positions);
    assert_eq!(one.recording.indicators, two.recording.indicators);
    assert_eq!(one, two);
}
