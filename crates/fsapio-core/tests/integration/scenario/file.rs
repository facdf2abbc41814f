//! Scenario files: exact round trips of every built-in scenario, and one precise
//! message (key and problem) per kind of bad file.

use fsapio_core::scenario::parameters::{choice_values, file_sections, CHOICE_NAMES, PARAMETERS};
use fsapio_core::scenario::Scenario;
use fsapio_core::ScenarioFileError;

fn built_ins() -> Vec<Scenario> {
    vec![
        Scenario::paper(0, 1.0),
        Scenario::paper(7, 1.0),
        Scenario::paper(0, 0.0),
        Scenario::antipodal(10, 200.0, 3, 1.0),
        Scenario::crossing(5, 2, 1.0),
        Scenario::forest(10, 40, 1),
        Scenario::corridor(5, 200.0, 0, 1.0),
    ]
}

#[test]
fn every_built_in_scenario_round_trips_exactly() {
    for scenario in built_ins() {
        let text = scenario.to_toml();
        let back = Scenario::from_toml(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", scenario.name));
        assert_eq!(back, scenario, "{}", scenario.name);
        assert_eq!(back.to_toml(), text);
    }
}

#[test]
fn changed_parameters_and_odd_floats_round_trip() {
    let mut s = Scenario::paper(3, 1.0);
    for (name, value) in [
        ("apf.k_r", 0.1 + 0.2),
        ("sim.duration", 1e-7 + 20.0),
        ("safety.max_neighbors", 6.0),
        ("safety.per_snapshot", 1.0),
        ("optimiser.population", 7.0),
        ("metrics.conflict_distance", 1.0 / 3.0),
    ] {
        s.set_parameter(name, value).unwrap();
    }
    s.positions[0].x = -0.0;
    s.velocities[1].y = 5e-324;
    s.name = "quote \" and \\ back".into();
    let back = Scenario::from_toml(&s.to_toml()).unwrap();
    assert_eq!(back, s);
    assert!(back.positions[0].x.is_sign_negative());
}

#[test]
fn every_value_of_every_named_choice_round_trips_and_is_written_as_a_string() {
    for name in CHOICE_NAMES {
        for &value in choice_values(name).unwrap() {
            let mut s = Scenario::forest(3, 4, 0);
            s.set_choice(name, value).unwrap();
            let text = s.to_toml();
            let key = name.split_once('.').unwrap().1;
            assert!(text.contains(&format!("\n{key} = \"{value}\"")), "{name} = {value}\n{text}");
            assert_eq!(Scenario::from_toml(&text).unwrap(), s, "{name} = {value}");
        }
    }
}

#[test]
fn a_named_choice_in_a_file_must_be_one_of_its_values() {
    let values = choice_values("apf.field").unwrap().join(", ");
    assert_eq!(
        error(&with("[apf]\nfield = \"papr\"")),
        format!("apf.field: unknown value \"papr\"; the values are {values}")
    );
    assert_eq!(
        error(&with("[apf]\nfield = 1")),
        format!("apf.field: expected a string (one of {values}); got an integer")
    );
    let unknown = error(&with("[apf]\nfeild = \"paper\""));
    assert!(unknown.starts_with("apf.feild: unknown key; expected one of ") && unknown.ends_with(", field"));
    let s = Scenario::from_toml(&with("[apf]\nfield = \"paper\"")).unwrap();
    assert_eq!(s.choice("apf.field").unwrap(), "paper");
    let values = choice_values("optimiser.cost").unwrap().join(", ");
    assert_eq!(
        error(&with("[optimiser]\ncost = \"scor\"")),
        format!("optimiser.cost: unknown value \"scor\"; the values are {values}")
    );
    assert_eq!(
        error(&with("[optimiser]\ncost = 1")),
        format!("optimiser.cost: expected a string (one of {values}); got an integer")
    );
    let unknown = error(&with("[optimiser]\ncots = \"score\""));
    assert!(
        unknown.starts_with("optimiser.cots: unknown key; expected one of ")
            && unknown.ends_with(", cost, pio"),
        "{unknown}"
    );
    let s = Scenario::from_toml(&with("[optimiser]\ncost = \"score\"\npio = \"literal\"")).unwrap();
    assert_eq!(s.choice("optimiser.cost").unwrap(), "score");
    assert_eq!(s.choice("optimiser.pio").unwrap(), "literal");
}

#[test]
fn groups_that_are_not_trailing_own_goals_are_written_as_formations() {
    let mut s = Scenario::forest(3, 0, 0);
    s.groups.reverse();
    let text = s.to_toml();
    assert_eq!(text.matches("[[formations]]").count(), 3);
    assert_eq!(Scenario::from_toml(&text).unwrap(), s);
}

const MINIMAL: &str = r#"
name = "mini"
[[drones]]
position = [0.0, 0.0, 60.0]
goal = [500.0, 0.0, 60.0]
[[formations]]
start = [0.0, 100.0, 60.0]
goal = [500.0, 100.0, 60.0]
slots = [[0, 0, 0], [-30, 30, 0]]
[[obstacles]]
center = [250, -200]
radius = 20
height = 200
"#;

#[test]
fn a_hand_written_file_gets_defaults_and_formation_drones() {
    let s = Scenario::from_toml(MINIMAL).unwrap();
    assert_eq!(s.name, "mini");
    assert_eq!(s.positions.len(), 3);
    assert_eq!(s.positions[2].x, -30.0);
    assert_eq!(s.positions[2].y, 130.0);
    assert_eq!(s.velocities[1].x, 10.0);
    assert_eq!(s.groups.len(), 2);
    assert_eq!(s.groups[0].members, vec![1, 2]);
    assert_eq!(s.groups[1].members, vec![0]);
    assert_eq!(s.sim, Scenario::paper(0, 0.0).sim);
}

fn error(text: &str) -> String {
    Scenario::from_toml(text).map_or_else(|e: ScenarioFileError| e.to_string(), |_| "accepted".into())
}

fn with(extra: &str) -> String {
    format!("{MINIMAL}\n{extra}")
}

#[test]
fn each_bad_file_gets_one_line_naming_the_key() {
    let drone = "[[drones]]\nposition = [0.0, 0.0, 60.0]\ngoal = [1.0, 0.0, 60.0]\n";
    // The lists of known keys are the declarations' (a new section or key joins them).
    let sections = file_sections().join(", ");
    assert!(sections.starts_with("sim, safety, apf, metrics, optimiser, filter"), "{sections}");
    let top_level = format!(
        "colour: unknown key; expected one of format, name, drones, formations, obstacles, {sections}"
    );
    let sim: Vec<&str> = PARAMETERS.iter().filter(|p| p.section() == "sim").map(|p| p.key()).collect();
    assert!(sim.join(", ").starts_with("dt, duration, v_max, a_max"), "{sim:?}");
    let sim_keys = format!("sim.step: unknown key; expected one of {}", sim.join(", "));
    let cases: Vec<(String, &str)> = vec![
        (format!("colour = 1\n{MINIMAL}"), &top_level),
        (with("[sim]\ndt = \"fast\""), "sim.dt: expected a number; got a string"),
        (with("[sim]\ndt = -0.1"), "sim.dt: must be finite and > 0; got -0.1"),
        (with("[sim]\ndt = nan"), "sim.dt: must be finite; got NaN"),
        (with("[sim]\nstep = 1.0"), &sim_keys),
        (with("[safety]\ntheta1 = 0.8"), "safety.theta1: must be below safety.theta2; got theta1 = 0.8, theta2 = 0.7"),
        (with("[safety]\ntheta2 = 1.5"), "safety.theta2: must be in [0, 1]; got 1.5"),
        (with("[safety]\nmax_neighbors = 2.5"), "safety.max_neighbors: expected an integer; got a float"),
        (with("[safety]\nper_snapshot = 1"), "safety.per_snapshot: expected a boolean; got an integer"),
        (with("[apf]\nbeta = 2.0"), "apf.beta: must be in [0, 1] (k_a (1 − β s) must stay ≥ 0); got 2"),
        (with("[optimiser]\npopulation = 2"), "optimiser.population: must be at least 3 (improved PIO keeps 3 pigeons in its landmark phase); got 2"),
        (with("[[obstacles]]\ncenter = [0, 0]\nradius = -5\nheight = 10"), "obstacles[1].radius: must be > 0; got -5"),
        (with("[[obstacles]]\ncenter = [0, 0, 0]\nradius = 5\nheight = 10"), "obstacles[1].center: expected an array of 2 numbers; got 3 elements"),
        (with("[[obstacles]]\ncenter = [3, 0]\nradius = 5\nheight = 100"), "drones[0].position: drone 0 starts inside obstacles[1] (clearance -2.000 m ≤ body radius 1 m)"),
        (with("[[drones]]\nposition = [0.5, 0.0, 60.0]\ngoal = [1, 1, 1]"), "drones[1].position: drone 1 starts 0.5 m from drone 0, closer than their body radii r_0 + r_1 (2 m)"),
        (with("[[drones]]\nposition = [0.0, 60.0]"), "drones[1].position: expected an array of 3 numbers; got 2 elements"),
        (with("[[drones]]\nposition = [0.0, 9.0, 60.0]\nvelocity = [2e9, 0, 0]\ngoal = [1, 1, 1]"), "drones[1].velocity[0]: must be within ±1e9 (m, m/s); got 2e9"),
        (with("[[drones]]\nposition = [0.0, 9.0, 60.0]"), "drones[1]: has no goal and is in no formation (give it a goal, or list it in a formation's members)"),
        (with("[[drones]]\nposition = [0.0, 9.0, 60.0]\nspeed = 3"), "drones[1].speed: unknown key; expected one of position, velocity, goal, cruise_speed, radius, cooperative"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, 0, 0]]\nmembers = [7]"), "formations[1].members[0]: drone 7 does not exist; [[drones]] defines 1 (0 to 0)"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, 0, 0]]\nmembers = [0]"), "formations[1].members[0]: drone 0 has its own goal; give it a goal or a formation, not both"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, 0, 0]]\nmembers = [0, 1]"), "formations[1].members: has 2 drones but slots has 1; give one slot per member"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, 0, 0]]\ncruise_speed = 0"), "formations[1].cruise_speed: must be > 0; got 0"),
        (format!("name = \"a\"\nname = \"b\"\n{drone}"), "invalid TOML at line 2, column 1: duplicate key"),
        ("format = 2\n".into(), "format: unsupported version 2; this fsapio reads version 1"),
        ("name = \"x\"\n".into(), "the scenario has no drones (add [[drones]] or [[formations]])"),
        ("name = 3\n".into(), "name: expected a string; got an integer"),
        ("drones = 3\n".into(), "drones: expected an array of tables ([[drones]]); got an integer"),
        ("[[drones]\n".into(), "invalid TOML at line 1, column 10: unclosed array table, expected `]`"),
        (with("[sim]\ndt = 300.0"), "sim.dt: must be at most sim.duration (a run takes duration/dt steps); got dt = 300, duration = 200"),
        (with("[sim]\nduration = 0.01"), "sim.dt: must be at most sim.duration (a run takes duration/dt steps); got dt = 0.05, duration = 0.01"),
        (with("[optimiser]\nlandmark_iters = 10000000"), "optimiser.landmark_iters: must be below 10000000 (fsapio_core::control::refined::MAX_OPTIMISER_COUNT); got 10000000"),
        (with("[optimiser]\npopulation = -3"), "optimiser.population: must be >= 0; got -3"),
        (with("[optimiser]\npopulation = 20.0"), "optimiser.population: expected an integer; got a float"),
        (with("[filter]\ngama = 1.0"), "filter.gama: unknown key; expected one of cbf, margin, obstacle_margin, gamma, braking, range"),
        (with("[filter]\ncbf = 1"), "filter.cbf: expected a boolean; got an integer"),
        (with("[filter]\nbraking = 0.9"), "filter.braking: must be in (0, 0.5]: one drone alone must be able to brake a pair at 2·braking·a_max ≤ a_max; got 0.9"),
        (with("[safety]\ntau = inf"), "safety.tau: must be finite; got inf"),
        (with("[safety]\ntau = 0"), "safety.tau: must be finite and > 0; got 0"),
        (with("[apf]\nk_r = 2e9"), "apf.k_r: must be at most 1e9 in magnitude (fsapio.COORDINATE_LIMIT); got 2000000000"),
        (format!("sim = 3\n{MINIMAL}"), "sim: expected a table; got an integer"),
        (with("[[drones]]\ngoal = [1, 1, 1]"), "drones[1].position: missing (an array of 3 numbers)"),
        (with("[[obstacles]]\ncenter = [0, 0]\nheight = 10"), "obstacles[1].radius: missing (a number, m)"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]"), "formations[1].slots: missing (an array of [x, y, z] offsets)"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = []"), "formations[1].slots: must hold at least one slot"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, 0, 0]]\nmembers = [-1]"), "formations[1].members[0]: must be >= 0; got -1"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, 0, 0]]\nmembers = [0.5]"), "formations[1].members[0]: expected a drone index (integer); got a float"),
        (with("[[formations]]\nstart = [0, -300, 60]\ngoal = [9, -300, 60]\nslots = [[0, \"a\", 0]]"), "formations[1].slots[0][1]: expected a number; got a string"),
        (with("[[drones]]\nposition = [0.0, 9.0, 60.0]\ncruise_speed = 3"), "drones[1].cruise_speed: only allowed with goal (a formation's speed is its own)"),
        ("name = 1979-05-27\n".into(), "name: expected a string; got a date-time"),
        ("name = \" \"\n".into(), "name: must not be empty"),
        ("format = 1.0\n".into(), "format: expected an integer; got a float"),
        ("drones = [1]\n".into(), "drones[0]: expected a table; got an integer"),
    ];
    let mut failures = Vec::new();
    for (text, expected) in &cases {
        let got = error(text);
        if got != *expected {
            failures.push(format!("expected {expected:?}\n     got {got:?}"));
        }
        assert!(!got.contains('\n'), "{got:?}");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

mod properties {
    //! Fuzz-style properties: any f64 bits round-trip through the file, and no input
    //! text — arbitrary, or a valid file with one byte changed — makes the reader panic.

    use super::*;
    use fsapio_core::scenario::parameters::{find, Kind, PARAMETER_NAMES};
    use proptest::prelude::*;

    /// Any f64 bit pattern a coordinate may take: finite and within the coordinate limit
    /// (subnormals, -0.0 and the limit itself included).
    fn finite() -> impl Strategy<Value = f64> {
        prop_oneof![
            any::<f64>().prop_filter("a coordinate", |x| x.abs() <= fsapio_core::math::COORDINATE_LIMIT),
            Just(fsapio_core::math::COORDINATE_LIMIT),
            Just(-0.0),
            -1e9..1e9f64,
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        #[test]
        fn any_finite_coordinates_round_trip_bit_for_bit(
            x in finite(), y in finite(), z in finite(), vx in finite(), goal in finite(),
            k_r in 0.0..=fsapio_core::math::COORDINATE_LIMIT,
        ) {
            let mut s = Scenario::forest(2, 0, 0);
            s.positions[0] = fsapio_core::Vector::new(x, y, z);
            s.groups[0].start = s.positions[0];
            s.groups[0].goal.x = goal;
            s.velocities[1].x = vx;
            s.apf.k_r = k_r;
            let back = Scenario::from_toml(&s.to_toml());
            prop_assert!(back.is_ok(), "{:?}", back);
            let back = back.unwrap();
            prop_assert_eq!(back.positions[0].x.to_bits(), x.to_bits());
            prop_assert_eq!(back, s);
        }

        #[test]
        fn random_valid_scenarios_round_trip_exactly(
            n in 1usize..6,
            seed in any::<u64>(),
            factors in proptest::collection::vec(0.5..1.5f64, PARAMETER_NAMES.len()),
            picks in proptest::collection::vec(any::<prop::sample::Index>(), CHOICE_NAMES.len()),
            flags in proptest::collection::vec(any::<bool>(), PARAMETER_NAMES.len()),
            n_obstacles in 0usize..4,
            radii in proptest::collection::vec(proptest::option::of(0.1..4.0f64), 6),
        ) {
            let mut s = Scenario::forest(n, n_obstacles, seed);
            s.positions[0].y += 0.25;
            s.groups[0].start = s.positions[0];
            for ((&name, factor), &flag) in PARAMETER_NAMES.iter().zip(&factors).zip(&flags) {
                let value = s.parameter(name).unwrap();
                let changed = match find(name).unwrap().kind {
                    Kind::Flag => f64::from(u8::from(flag)),
                    Kind::Count { .. } => (value * factor).round(),
                    _ => value * factor,
                };
                s.set_parameter(name, changed).unwrap();
            }
            for (&name, pick) in CHOICE_NAMES.iter().zip(&picks) {
                let values = choice_values(name).unwrap();
                s.set_choice(name, values[pick.index(values.len())]).unwrap();
            }
            if radii[..n].iter().any(Option::is_some) {
                s.radii = radii[..n].to_vec();
            }
            let r = s.radii();
            let apart = |i: usize, j: usize| (s.positions[i] - s.positions[j]).norm() >= r[i] + r[j];
            prop_assume!((0..n).all(|j| (0..j).all(|i| apart(i, j))));
            prop_assume!(s.validate().is_ok());
            let text = s.to_toml();
            let back = Scenario::from_toml(&text);
            prop_assert!(back.is_ok(), "{:?}\n{}", back, text);
            prop_assert_eq!(back.unwrap(), s);
        }

        #[test]
        fn arbitrary_text_never_panics(text in ".{0,200}") {
            let _ = Scenario::from_toml(&text);
        }

        #[test]
        fn a_changed_byte_of_a_valid_file_never_panics(at in 0usize..4000, byte in any::<u8>()) {
            let mut bytes = Scenario::paper(0, 1.0).to_toml().into_bytes();
            let at = at % bytes.len();
            bytes[at] = byte;
            let text = String::from_utf8_lossy(&bytes);
            if let Err(e) = Scenario::from_toml(&text) {
                prop_assert!(!e.to_string().contains('\n'));
            }
        }
    }
}
