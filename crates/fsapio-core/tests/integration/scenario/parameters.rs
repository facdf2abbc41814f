//! Parameters by dotted name ([`fsapio_core::scenario::parameters`]): reading and
//! setting every one, named choices, the errors that list what is known, and the one
//! table they come from — its defaults are the structs' `Default`, its ranges what
//! validation refuses.

use fsapio_core::scenario::parameters::{choice_values, CHOICE_NAMES};
use fsapio_core::scenario::Scenario;

#[test]
fn every_name_reads_and_writes_back() {
    let mut s = Scenario::paper(0, 0.0);
    for (name, value) in s.parameters() {
        s.set_parameter(name, value).unwrap();
        assert_eq!(s.parameter(name).unwrap(), value, "{name}");
    }
    assert_eq!(s, Scenario::paper(0, 0.0));
    s.set_parameter("apf.k_r", 20.0).unwrap();
    assert_eq!(s.apf.k_r, 20.0);
    s.set_parameter("safety.max_neighbors", 7.0).unwrap();
    assert_eq!(s.safety.indicators.max_neighbors, Some(7));
}

#[test]
fn validation_names_the_dotted_parameter() {
    for (name, value, expected) in [
        ("apf.alpha", -1e-300, "apf.alpha must be finite and >= 0; got -1e-300"),
        ("safety.tau", 0.0, "safety.tau must be finite and > 0; got 0"),
        ("sim.dt", f64::NAN, "sim.dt must be finite and > 0; got NaN"),
        ("metrics.body_radius", -2.5, "metrics.body_radius must be finite and > 0; got -2.5"),
    ] {
        let mut scenario = Scenario::paper(0, 0.0);
        scenario.set_parameter(name, value).unwrap();
        assert_eq!(scenario.validate().unwrap_err().to_string(), expected);
    }
    let mut scenario = Scenario::paper(0, 0.0);
    scenario.set_parameter("safety.theta1", 0.9).unwrap();
    assert!(scenario.validate().unwrap_err().to_string().starts_with("safety.theta1: "));
}

#[test]
fn coordinates_beyond_the_limit_are_refused_by_name() {
    let mut scenario = Scenario::paper(0, 0.0);
    scenario.velocities[2].y = 2e9;
    assert_eq!(
        scenario.validate().unwrap_err().to_string(),
        "velocities has 2e9 at row 2, column 1, beyond the limit ±1e9 (m, m/s)"
    );
}

#[test]
fn every_choice_reads_and_writes_back_every_value() {
    let mut s = Scenario::paper(0, 0.0);
    for (name, value) in s.choices() {
        let allowed = choice_values(name).unwrap();
        assert!(allowed.contains(&value), "{name} = {value}");
        for &v in allowed {
            s.set_choice(name, v).unwrap();
            assert_eq!(s.choice(name).unwrap(), v);
        }
        s.set_choice(name, value).unwrap();
    }
    assert_eq!(s, Scenario::paper(0, 0.0));
    assert_eq!(s.choices().len(), CHOICE_NAMES.len());
}

#[test]
fn the_default_choices_are_the_repaired_danger_calibrated_and_general_ones() {
    let s = Scenario::paper(0, 0.0);
    assert_eq!(
        s.choices(),
        vec![
            ("safety.calibration", "danger-weighted"),
            ("safety.columns", "closest-approach"),
            ("safety.frame", "general"),
            ("apf.field", "passing"),
            ("optimiser.cost", "ranked"),
            ("optimiser.pio", "repaired")
        ]
    );
}

#[test]
fn an_unknown_choice_value_names_the_parameter_and_lists_the_values() {
    let mut s = Scenario::paper(0, 0.0);
    for (name, bad) in [
        ("apf.field", "papr"),
        ("safety.calibration", "apf-rnge"),
        ("optimiser.cost", "scor"),
        ("optimiser.pio", "literl"),
        ("safety.columns", "closest"),
        ("safety.frame", "own"),
    ] {
        let err = s.set_choice(name, bad).unwrap_err().to_string();
        let values = choice_values(name).unwrap().join(", ");
        assert_eq!(err, format!("{name}: unknown value \"{bad}\"; the values are {values}"));
        assert_eq!(s, Scenario::paper(0, 0.0), "a refused value changes nothing");
    }
}

#[test]
fn choices_and_numbers_are_not_confused() {
    let mut s = Scenario::paper(0, 0.0);
    let err = s.set_parameter("safety.calibration", 1.0).unwrap_err().to_string();
    assert!(err.contains("safety.calibration is a named choice") && err.contains("apf-range"), "{err}");
    assert!(s.parameter("safety.calibration").unwrap_err().to_string().contains("named choice"));
    let err = s.set_choice("safety.theta2", "apf-range").unwrap_err().to_string();
    assert!(err.contains("safety.theta2 is a number"), "{err}");
    let err = s.choice("safety.calibraton").unwrap_err().to_string();
    assert!(
        err.contains("unknown named choice \"safety.calibraton\"") && err.contains("safety.calibration"),
        "{err}"
    );
    let err = s.set_parameter("safety.calibraton", 1.0).unwrap_err().to_string();
    assert!(err.contains("safety.calibration") && err.contains("safety.theta2"), "{err}");
    let err = s.set_parameter("optimiser.cost", 1.0).unwrap_err().to_string();
    assert!(err.contains("optimiser.cost is a named choice") && err.contains("ranked"), "{err}");
    assert!(s.parameter("optimiser.cost").unwrap_err().to_string().contains("named choice"));
    let err = s.set_choice("optimiser.horizon", "ranked").unwrap_err().to_string();
    assert!(err.contains("optimiser.horizon is a number"), "{err}");
    let err = s.choice("optimiser.csot").unwrap_err().to_string();
    assert!(
        err.contains("unknown named choice \"optimiser.csot\"") && err.contains("optimiser.cost"),
        "{err}"
    );
    let err = s.set_parameter("optimiser.cots", 1.0).unwrap_err().to_string();
    assert!(err.contains("optimiser.cost") && err.contains("optimiser.horizon"), "{err}");
    let err = s.set_parameter("apf.field", 1.0).unwrap_err().to_string();
    assert!(err.contains("apf.field is a named choice") && err.contains("paper"), "{err}");
    assert!(s.parameter("apf.field").unwrap_err().to_string().contains("named choice"));
    let err = s.set_choice("apf.k_r", "paper").unwrap_err().to_string();
    assert!(err.contains("apf.k_r is a number"), "{err}");
    let err = s.choice("apf.feild").unwrap_err().to_string();
    assert!(err.contains("unknown named choice \"apf.feild\"") && err.contains("apf.field"), "{err}");
    let err = s.set_parameter("apf.fild", 1.0).unwrap_err().to_string();
    assert!(err.contains("apf.field") && err.contains("apf.k_r"), "{err}");
}

#[test]
fn an_unknown_name_lists_the_known_ones_of_its_section() {
    let err = Scenario::paper(0, 0.0).set_parameter("apf.kr", 1.0).unwrap_err().to_string();
    assert!(
        err.contains("unknown parameter \"apf.kr\"") && err.contains("apf.k_r") && !err.contains("sim.dt")
    );
}

mod table {
    //! The declarations themselves: names, defaults and ranges.

    use fsapio_core::filter::FilterParams;
    use fsapio_core::scenario::parameters::{find, Kind, Range, Value, PARAMETERS, PARAMETER_NAMES};
    use fsapio_core::scenario::Scenario;
    use fsapio_core::IndicatorParams;

    #[test]
    fn every_name_is_dotted_unique_and_its_section_contiguous() {
        let mut seen: Vec<&str> = Vec::new();
        let mut sections: Vec<&str> = Vec::new();
        for p in PARAMETERS {
            assert_eq!(p.name.split('.').count(), 2, "{}", p.name);
            assert!(!seen.contains(&p.name), "{} declared twice", p.name);
            seen.push(p.name);
            if sections.last() != Some(&p.section()) {
                assert!(!sections.contains(&p.section()), "section {} is split", p.section());
                sections.push(p.section());
            }
            assert!(!p.doc.is_empty() && !p.doc.contains('\n'), "{}", p.name);
        }
        assert_eq!(
            PARAMETER_NAMES.len() + fsapio_core::scenario::parameters::CHOICE_NAMES.len(),
            PARAMETERS.len()
        );
    }

    #[test]
    fn the_defaults_are_the_owning_structs_defaults() {
        let filter = FilterParams::default();
        let indicators = IndicatorParams::default();
        for (name, expected) in [
            ("filter.margin", Value::Real(filter.margin)),
            ("filter.cbf", Value::Flag(filter.cbf)),
            ("safety.tau", Value::Real(indicators.tau)),
            ("safety.max_neighbors", Value::Count(0)),
            ("optimiser.population", Value::Count(fsapio_core::PioParams::default().population as u64)),
            ("optimiser.tolerance", Value::Real(1e-3)),
            ("optimiser.pio", Value::Choice("repaired")),
            ("guidance.cruise_speed", Value::Real(fsapio_core::scenario::DEFAULT_CRUISE_SPEED)),
        ] {
            assert_eq!(find(name).unwrap().default_value(), expected, "{name}");
        }
        let defaults = Scenario::new("d", vec![], vec![], vec![], vec![]);
        for p in PARAMETERS {
            assert_eq!(p.default_value(), p.value(&defaults), "{}", p.name);
        }
    }

    /// The next float from `x` toward +∞ (`up`) or −∞.
    fn step(x: f64, up: bool) -> f64 {
        if x == 0.0 {
            return if up { f64::from_bits(1) } else { -f64::from_bits(1) };
        }
        let bits = x.to_bits();
        f64::from_bits(if (x > 0.0) == up { bits + 1 } else { bits - 1 })
    }

    /// The values just beyond each bound of `range` (with the requirement it must give)
    /// and the allowed values at (or just inside) each bound.
    fn probes(range: Range, whole: bool) -> Vec<(f64, Option<&'static str>)> {
        let mut out = Vec::new();
        let next = |x: f64, up: bool| {
            if whole {
                if up {
                    x + 1.0
                } else {
                    x - 1.0
                }
            } else {
                step(x, up)
            }
        };
        // An infinite bound (Range::FINITE's) has no inside value to probe at it.
        if let Some(low) = range.low.filter(|b| b.value.is_finite()) {
            let inside = if low.inclusive { low.value } else { next(low.value, true) };
            out.push((inside, None));
            out.push((next(inside, false), Some(low.requirement)));
        }
        if let Some(high) = range.high.filter(|b| b.value.is_finite()) {
            let inside = if high.inclusive { high.value } else { next(high.value, false) };
            out.push((inside, None));
            out.push((next(inside, true), Some(high.requirement)));
        }
        out
    }

    /// The rules across fields (the parameter structs' `validate`).
    const CROSS_FIELD: [&str; 3] =
        ["safety.theta1: must be below", "sim.dt: must be at most sim.duration", "sim.dt: a flight of"];

    #[test]
    fn every_declared_range_is_what_validation_refuses_and_accepts() {
        let mut probed = 0;
        for p in PARAMETERS {
            let (range, whole) = match p.kind {
                Kind::Real(range) => (range, false),
                Kind::Count { range, .. } => (range, true),
                _ => continue,
            };
            for (value, refused) in probes(range, whole) {
                if whole && value < 0.0 {
                    continue; // not a count: refused when set
                }
                let mut s = Scenario::paper(0, 0.0);
                // guidance.cruise_speed is checked when set (it scales the velocities)
                let result =
                    s.set_parameter(p.name, value).and_then(|()| s.validate()).map_err(|e| e.to_string());
                match refused {
                    Some(requirement) => {
                        let shown = if value.fract() == 0.0 && value.abs() < 1e15 {
                            format!("{value:.0}")
                        } else {
                            format!("{value:?}")
                        };
                        assert_eq!(result, Err(format!("{} must be {requirement}; got {shown}", p.name)));
                    }
                    // at an end of its range, only a rule across fields may refuse it
                    None => assert!(
                        result
                            .as_ref()
                            .map_or_else(|e| CROSS_FIELD.iter().any(|rule| e.starts_with(rule)), |_| true),
                        "{} = {value}: {result:?}",
                        p.name
                    ),
                }
                probed += 1;
            }
        }
        assert!(probed > 60, "{probed}");
    }

    #[test]
    fn the_indicators_own_check_agrees_with_the_declared_ranges() {
        // compute_indicators checks IndicatorParams itself (it is called outside scenarios).
        for name in ["safety.perception_radius", "safety.tau", "safety.k_r", "safety.d0"] {
            let Kind::Real(range) = find(name).unwrap().kind else { panic!("{name} is real") };
            for (value, refused) in probes(range, false) {
                let mut s = Scenario::paper(0, 0.0);
                s.set_parameter(name, value).unwrap();
                assert_eq!(s.safety.indicators.validate().is_err(), refused.is_some(), "{name} = {value}");
            }
        }
    }

    #[test]
    fn counts_and_flags_set_by_number_must_be_whole_or_zero_one() {
        let mut s = Scenario::paper(0, 0.0);
        for (name, value, expected) in [
            ("optimiser.population", 2.5, "optimiser.population: must be a whole number >= 0; got 2.5"),
            ("optimiser.population", -1.0, "optimiser.population: must be a whole number >= 0; got -1"),
            (
                "safety.max_neighbors",
                f64::NAN,
                "safety.max_neighbors: must be a whole number >= 0 (0: no cap); got NaN",
            ),
            ("filter.cbf", 0.5, "filter.cbf must be 0 (false) or 1 (true); got 0.5"),
        ] {
            assert_eq!(s.set_parameter(name, value).unwrap_err().to_string(), expected);
        }
        assert_eq!(s, Scenario::paper(0, 0.0), "a refused value changes nothing");
        s.set_parameter("filter.cbf", 1.0).unwrap();
        assert!(s.filter.cbf);
        s.set_parameter("safety.max_neighbors", 0.0).unwrap();
        assert_eq!(s.safety.indicators.max_neighbors, None);
    }

    #[test]
    fn the_range_is_shown_as_an_interval() {
        let shown = |name: &str| match find(name).unwrap().kind {
            Kind::Real(range) | Kind::Count { range, .. } => range.to_string(),
            _ => panic!("{name}"),
        };
        assert_eq!(shown("sim.dt"), "> 0");
        assert_eq!(shown("apf.k_a"), "≥ 0");
        assert_eq!(shown("safety.tau"), "(0, 100]");
        assert_eq!(shown("safety.theta1"), "[0, 1]");
        assert_eq!(shown("filter.braking"), "(0, 0.5]");
        assert_eq!(shown("optimiser.population"), "[3, 1e7)");
        assert_eq!(shown("optimiser.landmark_iters"), "< 1e7");
        assert_eq!(shown("safety.max_neighbors"), "any");
    }
}
