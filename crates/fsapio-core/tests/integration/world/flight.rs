//! Flying in the world of docs/method.md §7: planar flight and flight levels, the
//! actuator lag, the wind, traffic that does not cooperate, and saved states.

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::snapshot_frame;
use fsapio_core::simulation::state::SimulationState;
use fsapio_core::world::guidance::Group;
use fsapio_core::world::perception::{CommsParams, SenseParams};
use fsapio_core::{FsapioError, Vector};
use std::collections::BTreeMap;

/// Drones flying to their own goals, at rest at the start.
fn to_goals(starts: &[Vector], goals: &[Vector]) -> Scenario {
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
    Scenario::new("goals", starts.to_vec(), vec![Vector::zeros(); starts.len()], groups, Vec::new())
}

/// `n` drones on a circle of radius 60 m swapping places, at altitude 60 m, plus a small
/// jitter so that the crossing is not exactly symmetric.
fn swap_circle(n: usize) -> Scenario {
    let (starts, goals): (Vec<Vector>, Vec<Vector>) = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let at = |a: f64, r: f64| Vector::new(r * a.cos(), r * a.sin(), 60.0);
            (at(a, 60.0 + 0.3 * k as f64), at(a + std::f64::consts::PI, 60.0))
        })
        .unzip();
    let mut scenario = to_goals(&starts, &goals);
    scenario.sim.duration = 40.0;
    scenario.filter.margin = 1.0;
    scenario.radii = (0..n).map(|k| Some(2.0 + (k % 3) as f64)).collect();
    scenario
}

/// A frame of 8 indicator columns (no obstacles), fitted on a small circle's initial
/// state: a scenario of one drone cannot fit one.
fn frame() -> fsapio_core::SafetyModel {
    snapshot_frame(&Scenario::antipodal(6, 50.0, 0, 1.0)).unwrap()
}

fn run(scenario: &Scenario, controller: &str, seed: u64) -> (Simulation<'static>, BTreeMap<String, f64>) {
    let controller = fsapio_core::simulation::run::controller(controller, scenario).unwrap();
    let frame = frame();
    let mut sim = Simulation::new_shared(scenario, controller, frame, seed).unwrap();
    for _ in 0..sim.total_steps() {
        sim.step();
    }
    let metrics = sim.metrics();
    (sim, metrics)
}

#[test]
fn planar_flight_holds_every_altitude_and_keeps_the_horizontal_separation() {
    let mut scenario = swap_circle(8);
    scenario.sim.planar = true;
    for controller in ["cbf", "fsa-pio"] {
        let mut filtered = scenario.clone();
        filtered.filter.cbf = true;
        let (sim, metrics) = run(&filtered, controller, 1);
        assert_eq!(metrics["altitude_excursion"], 0.0, "{controller}");
        assert!(sim.positions().iter().all(|p| p.z == 60.0), "{controller}: every drone at 60 m");
        assert_eq!(metrics["horizontal_collisions"], 0.0, "{controller}");
        assert_eq!(metrics["collisions"], 0.0, "{controller}");
    }
}

#[test]
fn planar_flight_refuses_targets_off_the_start_altitude_naming_the_drones() {
    let starts = [Vector::new(0.0, 0.0, 60.0), Vector::new(50.0, 0.0, 80.0), Vector::new(90.0, 0.0, 40.0)];
    let goals = [Vector::new(100.0, 0.0, 60.0), Vector::new(0.0, 0.0, 80.0), Vector::new(0.0, 50.0, 45.0)];
    let mut scenario = to_goals(&starts, &goals);
    scenario.sim.planar = true;
    match scenario.validate() {
        Err(FsapioError::Invalid { name: "sim.planar", problem }) => {
            assert!(problem.contains("drone 2 starts at z = 40 m"), "{problem}");
            assert!(problem.contains("to z = 45 m"), "{problem}");
            assert!(!problem.contains("drone 0") && !problem.contains("drone 1"), "{problem}");
        }
        other => panic!("expected sim.planar refused, got {other:?}"),
    }
    // Flight levels are allowed: drones 0 and 1 fly at 60 m and 80 m.
    let mut levels = to_goals(&starts[..2], &goals[..2]);
    levels.sim.planar = true;
    levels.validate().unwrap();
}

/// Two drones of 5 m crossing at flight levels 20 m apart: in planar flight neither climbs;
/// they pass over each other (a horizontal overlap, reported with its vertical
/// separation), and the filter, which measures separations in 3-D, lets them.
#[test]
fn flight_levels_pass_over_each_other() {
    let starts = [Vector::new(-100.0, 0.0, 60.0), Vector::new(100.0, 0.0, 80.0)];
    let goals = [Vector::new(100.0, 0.0, 60.0), Vector::new(-100.0, 0.0, 80.0)];
    let mut scenario = to_goals(&starts, &goals);
    scenario.sim.planar = true;
    scenario.sim.duration = 40.0;
    scenario.filter.margin = 1.0;
    scenario.radii = vec![Some(5.0), Some(5.0)];
    let (sim, metrics) = run(&scenario, "cbf", 0);
    assert_eq!(metrics["altitude_excursion"], 0.0);
    assert_eq!((sim.positions()[0].z, sim.positions()[1].z), (60.0, 80.0));
    assert_eq!(metrics["collisions"], 0.0);
    assert!(metrics["horizontal_collisions"] >= 1.0, "{metrics:?}");
    assert_eq!(metrics["min_vertical_separation"], 20.0);
    assert!(metrics["min_horizontal_separation"] < 10.0);
}

/// A held command through the lag: after k steps the delivered acceleration is
/// a (1 − e^{−kΔt/τ}), and the velocity the sum of the delivered ones times Δt.
#[test]
fn the_actuator_lag_delivers_the_exact_first_order_response() {
    let mut scenario = to_goals(&[Vector::new(0.0, 0.0, 60.0)], &[Vector::new(0.0, 0.0, 60.0)]);
    scenario.sim.actuator_lag = 0.3;
    let controller = controller_by_name("apf", scenario.apf, &scenario.optimiser).unwrap();
    let mut sim = Simulation::new(&scenario, controller.as_ref(), frame(), 0).unwrap();
    let command = Vector::new(2.0, -1.0, 0.5);
    let (dt, tau) = (scenario.sim.dt, scenario.sim.actuator_lag);
    let mut expected_velocity = Vector::zeros();
    for k in 1..=40 {
        sim.set_accelerations(&[command]).unwrap();
        sim.step();
        let delivered = command * (1.0 - (-(k as f64) * dt / tau).exp());
        expected_velocity += delivered * dt;
        let got = sim.velocities()[0];
        assert!(
            (got - expected_velocity).norm() < 1e-12 * (1.0 + expected_velocity.norm()),
            "step {k}: {got} vs {expected_velocity}"
        );
    }
}

/// A drone at rest on its goal in a constant wind: the field has no integral action,
/// so it settles downwind where the attraction balances the disturbance c w:
/// k_a e/L = c |w|, e = c |w| L/k_a (15 m for 3 m/s with the defaults).
#[test]
fn a_constant_wind_leaves_the_field_s_steady_offset() {
    let goal = Vector::new(0.0, 0.0, 60.0);
    let mut scenario = to_goals(&[goal], &[goal]);
    scenario.wind.x = 3.0;
    scenario.sim.duration = 120.0;
    let (sim, _) = run(&scenario, "apf", 0);
    let expected = scenario.wind.drag * 3.0 * scenario.apf.attraction_length / scenario.apf.k_a;
    let offset = sim.positions()[0] - goal;
    assert!((offset.x - expected).abs() < 1e-3 * expected, "{offset} vs {expected}");
    assert!(offset.y.abs() < 1e-9 && offset.z.abs() < 1e-9);
}

#[test]
fn a_non_cooperative_drone_flies_its_route_and_the_others_keep_clear() {
    let starts = [Vector::new(-150.0, 0.0, 60.0), Vector::new(150.0, 2.0, 60.0)];
    let goals = [Vector::new(150.0, 0.0, 60.0), Vector::new(-150.0, 2.0, 60.0)];
    let mut scenario = to_goals(&starts, &goals);
    scenario.sim.duration = 60.0;
    scenario.sim.planar = true;
    scenario.filter.margin = 1.0;
    scenario.cooperative = vec![true, false];
    let (sim, metrics) = run(&scenario, "cbf", 0);
    // Alone on its route, the non-cooperative drone flies the same path bit for bit.
    let mut alone = to_goals(&starts[1..], &goals[1..]);
    alone.sim = scenario.sim;
    alone.filter = scenario.filter;
    alone.cooperative = vec![false];
    let (solo, _) = run(&alone, "cbf", 0);
    assert_eq!(sim.positions()[1], solo.positions()[0]);
    assert_eq!(metrics["collisions"], 0.0, "{metrics:?}");
    assert!(metrics["min_separation"] >= 2.0 + 1.0 - 0.2, "{metrics:?}");
}

#[test]
fn a_saved_state_of_an_imperfect_world_steps_on_bit_for_bit() {
    let mut scenario = swap_circle(6);
    scenario.sense = SenseParams { position_noise: 0.5, velocity_noise: 0.2 };
    scenario.comms = CommsParams { delay: 0.2, loss: 0.1 };
    scenario.sim.actuator_lag = 0.1;
    scenario.wind.y = 2.0;
    scenario.wind.gust = 1.0;
    scenario.filter.cbf = true;
    let controller = controller_by_name("fsa-apf", scenario.apf, &scenario.optimiser).unwrap();
    let frame = snapshot_frame(&scenario).unwrap();
    let mut first = Simulation::new(&scenario, controller.as_ref(), frame.clone(), 3).unwrap();
    for _ in 0..37 {
        first.step();
    }
    let saved = SimulationState::from_json(&first.state().to_json()).unwrap();
    assert!(saved.world.is_some());
    let mut second = Simulation::new(&scenario, controller.as_ref(), frame, 3).unwrap();
    second.restore_state(&saved).unwrap();
    for _ in 0..40 {
        first.step();
        second.step();
    }
    assert_eq!(first.positions(), second.positions());
    assert_eq!(first.velocities(), second.velocities());
}

/// With every effect on, the filter's margins keep the true separations: no collision
/// on a crossing of drones of 2–4 m (margin 1 m), and the perceived zones are scored.
#[test]
fn the_robust_filter_keeps_true_separations_under_imperfect_information() {
    let mut scenario = swap_circle(8);
    scenario.sense = SenseParams { position_noise: 0.5, velocity_noise: 0.2 };
    scenario.comms = CommsParams { delay: 0.2, loss: 0.1 };
    scenario.sim.actuator_lag = 0.1;
    scenario.wind.x = 3.0;
    scenario.wind.gust = 0.5;
    for planar in [false, true] {
        scenario.sim.planar = planar;
        let (_, metrics) = run(&scenario, "cbf", 2);
        assert_eq!(metrics["collisions"], 0.0, "planar {planar}: {metrics:?}");
        for name in fsapio_core::metrics::perception::PERCEPTION_METRIC_NAMES {
            assert!(metrics.contains_key(name), "{name}");
        }
        assert!(metrics["perceived_min_separation"] != metrics["min_separation"]);
    }
}
