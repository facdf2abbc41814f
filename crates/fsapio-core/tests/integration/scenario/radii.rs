//! Body radii in scenarios: the accessor, the checks (naming the argument or the
//! file key), the file's `radius` / `radii` keys, and the engine taking them.

use fsapio_core::control::controller::Apf;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::calibrate;
use fsapio_core::simulation::options::RunOptions;
use fsapio_core::world::guidance::Group;
use fsapio_core::Vector;

/// Two drones `gap` m apart on the x axis, hovering at their goals.
fn pair(gap: f64) -> Scenario {
    let p = vec![Vector::new(0.0, 0.0, 60.0), Vector::new(gap, 0.0, 60.0)];
    let groups = p
        .iter()
        .enumerate()
        .map(|(i, &q)| Group {
            start: q,
            goal: q,
            cruise_speed: 10.0,
            members: vec![i],
            slots: vec![Vector::zeros()],
        })
        .collect();
    let mut s = Scenario::new("pair", p, vec![Vector::zeros(); 2], groups, Vec::new());
    s.sim.duration = 0.5;
    s
}

#[test]
fn radii_default_to_the_body_radius_drone_by_drone() {
    let mut s = pair(30.0);
    assert_eq!(s.radii(), vec![1.0, 1.0]);
    assert!(!s.has_own_radii());
    s.metrics.body_radius = 2.5;
    s.radii = vec![None, Some(4.0)];
    assert_eq!(s.radii(), vec![2.5, 4.0]);
    assert!(s.has_own_radii());
    assert!(s.validate().is_ok());
}

#[test]
fn bad_radii_are_refused_naming_the_argument_and_the_drone() {
    let cases: Vec<(Vec<Option<f64>>, &str)> = vec![
        (vec![Some(1.0)], "radii has shape (1,); expected (2,) to match positions, or none"),
        (
            vec![None, Some(-1.0)],
            "radii: the radius of drone 1 must be finite, > 0 and at most 1e9 m; got -1",
        ),
        (vec![Some(0.0), None], "radii: the radius of drone 0 must be finite, > 0 and at most 1e9 m; got 0"),
        (
            vec![None, Some(f64::NAN)],
            "radii: the radius of drone 1 must be finite, > 0 and at most 1e9 m; got NaN",
        ),
        (
            vec![None, Some(2e9)],
            "radii: the radius of drone 1 must be finite, > 0 and at most 1e9 m; got 2000000000",
        ),
    ];
    for (radii, expected) in cases {
        let mut s = pair(30.0);
        s.radii = radii;
        assert_eq!(s.validate().unwrap_err().to_string(), expected);
    }
}

#[test]
fn a_large_drone_may_not_start_touching_a_cylinder() {
    let mut s = pair(30.0);
    s.obstacles.push(fsapio_core::Cylinder { center_x: 0.0, center_y: 10.0, radius: 5.0, height: 100.0 });
    assert!(s.validate().is_ok()); // clearance 5 m > 1 m
    s.radii = vec![Some(5.5), None];
    let message = s.validate().unwrap_err().to_string();
    assert!(
        message.contains("drone 0 starts inside obstacle 0") && message.contains("body radius 5.5 m"),
        "{message}"
    );
}

#[test]
fn the_engine_and_its_collision_metric_take_the_scenarios_radii() {
    // 8 m apart at rest: 1 m drones are 6 m clear, 3.9 m drones 0.2 m; 5 m drones
    // would overlap by 2 m, which no scenario may start with.
    let apf_of = |s: &Scenario| Apf { params: s.apf };
    let mut overlapping = pair(8.0);
    overlapping.radii = vec![Some(5.0); 2];
    assert_eq!(
        overlapping.validate().unwrap_err().to_string(),
        "positions: drone 1 starts 8 m from drone 0, closer than their body radii r_0 + r_1 (10 m)"
    );
    for (radius, collisions) in [(1.0, 0.0), (3.9, 0.0)] {
        let mut s = pair(8.0);
        s.radii = vec![Some(radius); 2];
        let apf = apf_of(&s);
        let sim = Simulation::new(&s, &apf, calibrate(&s, &RunOptions::default()).unwrap(), 0).unwrap();
        assert_eq!(sim.radii(), &[radius, radius]);
        assert_eq!(
            sim.run(&RunOptions::every(1)).unwrap().metrics["collisions"],
            collisions,
            "radius {radius}"
        );
    }
    // set_radii stays the override, for the collisions from then on too.
    let s = pair(8.0);
    let apf = apf_of(&s);
    let mut sim = Simulation::new(&s, &apf, calibrate(&s, &RunOptions::default()).unwrap(), 0).unwrap();
    sim.set_radii(&[5.0, 5.0]).unwrap();
    sim.step();
    assert_eq!(sim.metrics()["collisions"], 1.0);
}

const TWO: &str = r#"
name = "two"
[[drones]]
position = [0.0, 0.0, 60.0]
goal = [500.0, 0.0, 60.0]
"#;

fn error(text: &str) -> String {
    Scenario::from_toml(text).unwrap_err().to_string()
}

#[test]
fn files_give_radii_per_drone_and_per_formation_slot_and_round_trip() {
    let text = format!(
        "{TWO}radius = 3.5\n[[drones]]\nposition = [0.0, 50.0, 60.0]\ngoal = [500.0, 50.0, 60.0]\n\
         [[formations]]\nstart = [0.0, 100.0, 60.0]\ngoal = [500.0, 100.0, 60.0]\n\
         slots = [[0, 0, 0], [-30, 30, 0]]\nradii = [2.0, 7.25]\n\
         [[formations]]\nstart = [0.0, 300.0, 60.0]\ngoal = [500.0, 300.0, 60.0]\nslots = [[0, 0, 0]]\n"
    );
    let s = Scenario::from_toml(&text).unwrap();
    assert_eq!(s.radii(), vec![3.5, 1.0, 2.0, 7.25, 1.0]);
    assert_eq!(s.radii, vec![Some(3.5), None, Some(2.0), Some(7.25), None]);
    let written = s.to_toml();
    assert_eq!(written.matches("\nradius = ").count(), 3, "{written}");
    assert_eq!(Scenario::from_toml(&written).unwrap(), s);
    // Without radii nothing is written: the file a scenario always wrote.
    let plain = Scenario::from_toml(TWO).unwrap();
    assert!(plain.radii.is_empty());
    assert!(!plain.to_toml().contains("\nradius = "));
}

#[test]
fn bad_radii_in_files_name_the_key() {
    let drone = "[[drones]]\nposition = [0.0, 8.0, 60.0]\ngoal = [1, 1, 1]\n";
    let formation =
        "[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, 0, 0], [0, 30, 0]]\n";
    let cases: Vec<(String, &str)> = vec![
        (format!("{TWO}radius = -2\n"), "drones[0].radius: must be > 0 and at most 1e9 (m); got -2"),
        (format!("{TWO}radius = 0\n"), "drones[0].radius: must be > 0 and at most 1e9 (m); got 0"),
        (format!("{TWO}radius = 2e9\n"), "drones[0].radius: must be > 0 and at most 1e9 (m); got 2000000000"),
        (format!("{TWO}radius = nan\n"), "drones[0].radius: must be finite; got NaN"),
        (format!("{TWO}radius = \"big\"\n"), "drones[0].radius: expected a number; got a string"),
        (format!("{TWO}radius = 5\n{drone}radius = 4\n"), "drones[1].position: drone 1 starts 8 m from drone 0, closer than their body radii r_0 + r_1 (9 m)"),
        (format!("{TWO}{formation}radii = [1.0]\n"), "formations[0].radii: has 1 radii but slots has 2; give one radius per slot"),
        (format!("{TWO}{formation}radii = [1.0, -3]\n"), "formations[0].radii[1]: must be > 0 and at most 1e9 (m); got -3"),
        (format!("{TWO}{formation}radii = 2.0\n"), "formations[0].radii: expected an array of body radii (numbers, m), one per slot; got a float"),
        (format!("{TWO}{formation}radii = [20.0, 20.0]\n"), "formations[0].slots[1]: drone 2 starts 30 m from drone 1, closer than their body radii r_1 + r_2 (40 m)"),
        (format!("{TWO}{drone}[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, 0, 0]]\nmembers = [1]\nradii = [2.0]\n"), "formations[0].radii: only allowed without members (a member's radius is its [[drones]] entry's `radius`)"),
        (format!("{TWO}radius = 6\n[[obstacles]]\ncenter = [0, 10]\nradius = 5\nheight = 100\n"), "drones[0].position: drone 0 starts inside obstacles[0] (clearance 5.000 m ≤ body radius 6 m)"),
    ];
    let mut failures = Vec::new();
    for (text, expected) in &cases {
        let got = error(text);
        if got != *expected {
            failures.push(format!("expected {expected:?}\n     got {got:?}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_learning_worlds_collided_signal_uses_the_radii() {
    use fsapio_core::simulation::observation::ObservationLayout;
    use fsapio_core::simulation::worlds::World;
    // 8 m apart: 1 m and 4 m drones do not touch (8 > 5); 5 m drones would (8 < 10),
    // which no world may start with (the start-geometry check of Scenario::validate).
    let mut s = pair(8.0);
    s.radii = vec![Some(5.0); 2];
    let controller = std::sync::Arc::new(Apf { params: s.apf });
    let model = fsapio_core::simulation::frame::calibrate::snapshot_frame(&pair(8.0)).unwrap();
    assert!(World::new(&s, controller, model, 0, &ObservationLayout { k: 1, m: 8 }).is_err());
    for (radii, collided) in [(vec![None, Some(3.9)], false), (vec![None, Some(4.0)], false)] {
        let mut s = pair(8.0);
        s.radii = radii;
        let controller = std::sync::Arc::new(Apf { params: s.apf });
        let model = calibrate(&s, &RunOptions::default()).unwrap();
        let world = World::new(&s, controller, model, 0, &ObservationLayout { k: 1, m: 8 }).unwrap();
        assert_eq!(world.signals.collided, vec![collided; 2], "{:?}", s.radii);
    }
}
