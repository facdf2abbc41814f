//! Liveness of the default (`"passing"`) field: drones get through gaps and forests,
//! reach goals close to another's, a lone formation holds its slots and the symmetric
//! circle swaps — each checked where the paper's literal field is known to fail, so
//! the checks can fail.

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::{Group, Guidance};
use fsapio_core::{Cylinder, Vector};
use std::collections::BTreeMap;

const ALTITUDE: f64 = 60.0;

fn own_goals(name: &str, starts: &[Vector], goals: &[Vector], obstacles: Vec<Cylinder>) -> Scenario {
    let groups = starts
        .iter()
        .zip(goals)
        .enumerate()
        .map(|(i, (&start, &goal))| Group {
            start,
            goal,
            cruise_speed: 10.0,
            members: vec![i],
            slots: vec![Vector::zeros()],
        })
        .collect();
    Scenario::new(name, starts.to_vec(), vec![Vector::zeros(); starts.len()], groups, obstacles)
}

/// Runs `scenario` with each of `controllers`, all scored in the one frame calibrated
/// on the scenario (as `compare` does); per controller, the metrics and every drone's
/// final distance to its goal (m).
fn fly_each<'a>(
    scenario: &Scenario,
    controllers: &[&'a str],
) -> Vec<(&'a str, BTreeMap<String, f64>, Vec<f64>)> {
    let frame = calibrate(scenario, &RunOptions::default()).unwrap();
    let goals = Guidance::new(scenario.groups.clone()).final_targets(scenario.positions.len());
    controllers
        .iter()
        .map(|&name| {
            let control = controller_by_name(name, scenario.apf, &scenario.optimiser).unwrap();
            let mut sim = Simulation::new(scenario, control.as_ref(), frame.clone(), 0).unwrap();
            while sim.step_index() < sim.total_steps() {
                sim.step();
            }
            let distances = sim.positions().iter().zip(&goals).map(|(p, g)| (p - g).norm()).collect();
            (name, sim.metrics(), distances)
        })
        .collect()
}

/// [`fly_each`] with one controller.
fn fly(scenario: &Scenario, controller: &str) -> (BTreeMap<String, f64>, Vec<f64>) {
    let (_, metrics, distances) = fly_each(scenario, &[controller]).remove(0);
    (metrics, distances)
}

fn with_field(mut scenario: Scenario, field: &str) -> Scenario {
    scenario.set_choice("apf.field", field).unwrap();
    scenario
}

fn worst(distances: &[f64]) -> f64 {
    distances.iter().copied().fold(0.0, f64::max)
}

/// Two cylinders (r = 40 m) whose surfaces are `gap` m apart across y = 0 at x = 0.
fn gate(gap: f64) -> Vec<Cylinder> {
    [-1.0, 1.0]
        .map(|side| Cylinder {
            center_x: 0.0,
            center_y: side * (gap / 2.0 + 40.0),
            radius: 40.0,
            height: 200.0,
        })
        .to_vec()
}

/// `n` drones swap through `gap`: half from x = −300 m, half from +300 m, 30 m apart in y.
fn gap_swap(n: usize, gap: f64) -> Scenario {
    let half = n / 2;
    let y = |k: usize| 30.0 * (k as f64 - (half as f64 - 1.0) / 2.0);
    let mut starts = Vec::new();
    let mut goals = Vec::new();
    for side in [-1.0, 1.0] {
        for k in 0..half {
            starts.push(Vector::new(side * 300.0, y(k), ALTITUDE));
            goals.push(Vector::new(-side * 300.0, y(k), ALTITUDE));
        }
    }
    let mut scenario = own_goals("gap", &starts, &goals, gate(gap));
    scenario.sim.duration = 120.0;
    scenario
}

#[test]
fn a_drone_reaches_a_goal_15_m_from_another_drones_parked_goal() {
    let parked = Vector::new(0.0, 0.0, ALTITUDE);
    for (start, goal) in [
        (Vector::new(-200.0, 0.0, ALTITUDE), Vector::new(15.0, 0.0, ALTITUDE)), // its route crosses the parked drone
        (Vector::new(0.0, 200.0, ALTITUDE), Vector::new(0.0, 15.0, ALTITUDE)),  // head-on toward it
        (Vector::new(150.0, -150.0, ALTITUDE), Vector::new(-10.6, 10.6, ALTITUDE)),
    ] {
        let scenario = own_goals("parked", &[parked, start], &[parked, goal], vec![]);
        let (metrics, distances) = fly(&scenario, "apf");
        assert!(worst(&distances) < 2.0, "{goal:?}: {distances:?}");
        assert_eq!(metrics["collisions"], 0.0);
        // The paper field's 40 m inter-drone range keeps the newcomer off its goal.
        let (_, paper) = fly(&with_field(scenario, "paper"), "apf");
        assert!(paper[1] > 2.0, "{goal:?}: the paper field reached it too ({paper:?})");
    }
}

#[test]
fn a_pair_swaps_through_a_gap_of_three_times_its_separation() {
    let base = Scenario::antipodal(2, 10.0, 0, 0.0);
    let gap = 3.0 * base.metrics.conflict_distance;
    for offset in [0.0, 10.0] {
        let starts = [Vector::new(-250.0, offset, ALTITUDE), Vector::new(250.0, -offset, ALTITUDE)];
        let goals = [starts[1], starts[0]];
        let mut scenario = own_goals("pair-gap", &starts, &goals, gate(gap));
        scenario.sim.duration = 150.0;
        for (controller, metrics, distances) in fly_each(&scenario, &["apf", "fsa-apf", "fsa-pio"]) {
            assert!(worst(&distances) < 2.0, "{controller}, offset {offset}: {distances:?}");
            assert_eq!(metrics["collisions"], 0.0, "{controller}");
        }
    }
}

#[test]
fn small_gaps_pass_and_the_paper_field_walls_them() {
    for (n, gap) in [(4, 140.0), (6, 100.0)] {
        let scenario = gap_swap(n, gap);
        for (controller, metrics, distances) in fly_each(&scenario, &["apf", "fsa-apf", "fsa-pio"]) {
            assert!(worst(&distances) < 2.0, "{n} drones, gap {gap}, {controller}: {distances:?}");
            assert_eq!(metrics["collisions"], 0.0);
        }
        let (metrics, _) = fly(&with_field(scenario, "paper"), "apf");
        assert!(metrics["arrived_fraction"] < 1.0, "the paper field passed {n} drones through {gap} m");
    }
}

#[test]
fn small_forests_pass() {
    for seed in [1, 2, 3] {
        let scenario = Scenario::forest(3, 15, seed);
        for (controller, metrics, _) in fly_each(&scenario, &["apf", "fsa-apf", "fsa-pio"]) {
            assert_eq!(metrics["arrived_fraction"], 1.0, "seed {seed}, {controller}");
            assert_eq!(metrics["collisions"], 0.0, "seed {seed}, {controller}");
        }
    }
}

#[test]
fn a_lone_formation_keeps_its_slots_within_a_metre() {
    let slots = [(0.0, 0.0), (-30.0, 30.0), (-30.0, -30.0), (-60.0, 60.0), (-60.0, -60.0)];
    let group = Group {
        start: Vector::new(0.0, 0.0, ALTITUDE),
        goal: Vector::new(1800.0, 0.0, ALTITUDE),
        cruise_speed: 10.0,
        members: (0..5).collect(),
        slots: slots.iter().map(|&(x, y)| Vector::new(x, y, 0.0)).collect(),
    };
    let positions: Vec<Vector> = group.slots.iter().map(|s| group.start + s).collect();
    let velocities = vec![Vector::new(10.0, 0.0, 0.0); 5];
    let scenario = Scenario::new("lone", positions, velocities, vec![group], vec![]);
    for (controller, metrics, _) in fly_each(&scenario, &["apf", "fsa-apf", "fsa-pio", "pio", "pso", "cbf"]) {
        assert!(metrics["formation_error"] <= 1.0, "{controller}: {}", metrics["formation_error"]);
        assert_eq!(metrics["arrived_fraction"], 1.0, "{controller}");
    }
}

#[test]
fn the_symmetric_ten_circle_swaps() {
    let scenario = Scenario::antipodal(10, 200.0, 0, 0.0);
    for (controller, metrics, distances) in fly_each(&scenario, &["apf", "fsa-apf", "fsa-pio"]) {
        assert!(worst(&distances) < 2.0, "{controller}: {distances:?}");
        assert_eq!(metrics["collisions"], 0.0, "{controller}");
    }
}
