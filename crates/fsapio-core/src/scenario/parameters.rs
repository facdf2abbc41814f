//! Every scalar parameter of a scenario by dotted name (`"apf.k_r"`,
//! `"sim.dt"`, `"safety.theta2"`, …): the one table that Python keyword arguments,
//! scenario files and sweeps go through, so an unknown name is an error everywhere.
//!
//! `safety.max_neighbors` is a count; 0 means "no cap".
//!
//! Named choices (`"apf.field"`, …) are the string-valued parameters: each is an enum
//! of its owning parameter struct with `NAMES`, `as_str` and `FromStr`, listed in
//! [`CHOICE_NAMES`] and read and set by [`Scenario::choice`] and
//! [`Scenario::set_choice`]. Scenario files hold them as strings
//! (`[apf] field = "paper"`), Python takes them wherever it takes a parameter.

use crate::error::{FsapioError, Result};
use crate::scenario::Scenario;

/// The dotted names, in a stable order (sections sim, safety, apf, metrics, guidance, optimiser, filter).
pub const PARAMETER_NAMES: [&str; 42] = [
    "sim.dt",
    "sim.duration",
    "sim.v_max",
    "sim.a_max",
    "safety.perception_radius",
    "safety.tau",
    "safety.k_r",
    "safety.d0",
    "safety.max_neighbors",
    "safety.theta1",
    "safety.theta2",
    "safety.variance_threshold",
    "safety.per_snapshot",
    "apf.k_a",
    "apf.k_r",
    "apf.d0",
    "apf.d0_drone",
    "apf.attraction_length",
    "apf.k_v",
    "apf.swirl",
    "apf.alpha",
    "apf.beta",
    "metrics.body_radius",
    "metrics.conflict_distance",
    "metrics.obstacle_conflict_distance",
    "metrics.arrival_tolerance",
    "guidance.cruise_speed",
    "optimiser.population",
    "optimiser.map_compass_iters",
    "optimiser.landmark_iters",
    "optimiser.map_compass_factor",
    "optimiser.init_spread",
    "optimiser.horizon",
    "optimiser.trigger_horizon",
    "optimiser.progress_weight",
    "optimiser.tolerance",
    "filter.cbf",
    "filter.margin",
    "filter.obstacle_margin",
    "filter.gamma",
    "filter.braking",
    "filter.range",
];

/// The dotted names of the named-choice (string-valued) parameters, in a stable order.
pub const CHOICE_NAMES: [&str; 4] = ["apf.field", "safety.calibration", "optimiser.cost", "optimiser.pio"];

/// The allowed values of the named choice `name`.
pub fn choice_values(name: &str) -> Result<&'static [&'static str]> {
    match name {
        "apf.field" => Ok(&crate::control::apf::ApfField::NAMES),
        "safety.calibration" => Ok(&crate::safety::score_scale::Calibration::NAMES),
        "optimiser.cost" => Ok(&crate::control::lookahead::CostKind::NAMES),
        "optimiser.pio" => Ok(&crate::optimizers::pio::PioOperators::NAMES),
        _ => Err(unknown_choice(name)),
    }
}

fn unknown_choice(name: &str) -> FsapioError {
    let problem = if PARAMETER_NAMES.contains(&name) {
        format!("{name} is a number, not a named choice; the named choices are {}", CHOICE_NAMES.join(", "))
    } else {
        format!("unknown named choice {name:?}; the named choices are {}", CHOICE_NAMES.join(", "))
    };
    FsapioError::Invalid { name: "parameter", problem }
}

/// The error of reading or setting a named choice as a number.
fn not_a_number(name: &str) -> FsapioError {
    let values = choice_values(name).map(|v| v.join(", ")).unwrap_or_default();
    FsapioError::Invalid {
        name: "parameter",
        problem: format!("{name} is a named choice: give it as a string, one of {values}"),
    }
}

fn slot<'a>(scenario: &'a mut Scenario, name: &str) -> Option<&'a mut f64> {
    let s = scenario;
    Some(match name {
        "sim.dt" => &mut s.sim.dt,
        "sim.duration" => &mut s.sim.duration,
        "sim.v_max" => &mut s.sim.v_max,
        "sim.a_max" => &mut s.sim.a_max,
        "safety.perception_radius" => &mut s.safety.indicators.perception_radius,
        "safety.tau" => &mut s.safety.indicators.tau,
        "safety.k_r" => &mut s.safety.indicators.k_r,
        "safety.d0" => &mut s.safety.indicators.d0,
        "safety.theta1" => &mut s.safety.theta1,
        "safety.theta2" => &mut s.safety.theta2,
        "safety.variance_threshold" => &mut s.safety.variance_threshold,
        "apf.k_a" => &mut s.apf.k_a,
        "apf.k_r" => &mut s.apf.k_r,
        "apf.d0" => &mut s.apf.d0,
        "apf.d0_drone" => &mut s.apf.d0_drone,
        "apf.attraction_length" => &mut s.apf.attraction_length,
        "apf.k_v" => &mut s.apf.k_v,
        "apf.swirl" => &mut s.apf.swirl,
        "apf.alpha" => &mut s.apf.alpha,
        "apf.beta" => &mut s.apf.beta,
        "metrics.body_radius" => &mut s.metrics.body_radius,
        "metrics.conflict_distance" => &mut s.metrics.conflict_distance,
        "metrics.obstacle_conflict_distance" => &mut s.metrics.obstacle_conflict_distance,
        "metrics.arrival_tolerance" => &mut s.metrics.arrival_tolerance,
        "optimiser.map_compass_factor" => &mut s.optimiser.map_compass_factor,
        "optimiser.init_spread" => &mut s.optimiser.init_spread,
        "optimiser.horizon" => &mut s.optimiser.horizon,
        "optimiser.trigger_horizon" => &mut s.optimiser.trigger_horizon,
        "optimiser.progress_weight" => &mut s.optimiser.progress_weight,
        "optimiser.tolerance" => &mut s.optimiser.tolerance,
        "filter.margin" => &mut s.filter.margin,
        "filter.obstacle_margin" => &mut s.filter.obstacle_margin,
        "filter.gamma" => &mut s.filter.gamma,
        "filter.braking" => &mut s.filter.braking,
        "filter.range" => &mut s.filter.range,
        _ => return None,
    })
}

/// `error` with its argument name replaced by the dotted parameter name
/// `section.name` when there is one (`"theta2"` in section `"safety"` becomes
/// `"safety.theta2"`), so that a scenario's validation names what the user sets.
pub(crate) fn qualified(section: &str, error: FsapioError) -> FsapioError {
    let dotted = |name: &'static str| {
        PARAMETER_NAMES
            .iter()
            .copied()
            .find(|full| full.strip_prefix(section).and_then(|rest| rest.strip_prefix('.')) == Some(name))
            .unwrap_or(name)
    };
    match error {
        FsapioError::OutOfRange { name, value, requirement } => {
            FsapioError::OutOfRange { name: dotted(name), value, requirement }
        }
        FsapioError::Invalid { name, problem } => FsapioError::Invalid { name: dotted(name), problem },
        other => other,
    }
}

fn unknown(name: &str) -> FsapioError {
    if CHOICE_NAMES.contains(&name) {
        return not_a_number(name);
    }
    let section = name.split('.').next().unwrap_or("");
    let all = || PARAMETER_NAMES.iter().chain(&CHOICE_NAMES).copied();
    let same_section: Vec<&str> = all().filter(|n| n.starts_with(&format!("{section}."))).collect();
    let known = if same_section.is_empty() { all().collect() } else { same_section };
    FsapioError::Invalid {
        name: "parameter",
        problem: format!("unknown parameter {name:?}; known: {}", known.join(", ")),
    }
}

impl Scenario {
    /// The value of a parameter by dotted name (`guidance.cruise_speed`: the first group's).
    pub fn parameter(&self, name: &str) -> Result<f64> {
        match name {
            "safety.max_neighbors" => Ok(self.safety.indicators.max_neighbors.map_or(0.0, |k| k as f64)),
            "guidance.cruise_speed" => Ok(self.groups.first().map_or(0.0, |g| g.cruise_speed)),
            "safety.per_snapshot" => Ok(if self.safety.per_snapshot { 1.0 } else { 0.0 }),
            "filter.cbf" => Ok(if self.filter.cbf { 1.0 } else { 0.0 }),
            "optimiser.population" => Ok(self.optimiser.population as f64),
            "optimiser.map_compass_iters" => Ok(self.optimiser.map_compass_iters as f64),
            "optimiser.landmark_iters" => Ok(self.optimiser.landmark_iters as f64),
            _ => {
                // `slot` needs a mutable scenario: a copy of the parameter sections only
                // (cloning the drones and groups made validating a 100 000-drone
                // scenario cost 34 clones of its groups).
                let mut copy = Scenario {
                    name: String::new(),
                    positions: Vec::new(),
                    velocities: Vec::new(),
                    groups: Vec::new(),
                    obstacles: Vec::new(),
                    radii: Vec::new(),
                    ..*self
                };
                slot(&mut copy, name).map(|v| *v).ok_or_else(|| unknown(name))
            }
        }
    }

    /// Sets a parameter by dotted name (the scenario is not re-validated here: call
    /// [`Scenario::validate`]). `guidance.cruise_speed` sets every group's cruise
    /// speed and scales the initial velocities with it.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        match name {
            "safety.max_neighbors" => {
                if !(value >= 0.0 && value.fract() == 0.0 && value < 1e9) {
                    return Err(FsapioError::OutOfRange {
                        name: "safety.max_neighbors",
                        value,
                        requirement: "a whole number ≥ 0 (0: no cap)",
                    });
                }
                self.safety.indicators.max_neighbors = if value == 0.0 { None } else { Some(value as usize) };
            }
            "safety.per_snapshot" => {
                if value != 0.0 && value != 1.0 {
                    return Err(FsapioError::OutOfRange {
                        name: "safety.per_snapshot",
                        value,
                        requirement: "0 (frozen frame) or 1 (per-snapshot)",
                    });
                }
                self.safety.per_snapshot = value == 1.0;
            }
            "filter.cbf" => {
                if value != 0.0 && value != 1.0 {
                    return Err(FsapioError::OutOfRange {
                        name: "filter.cbf",
                        value,
                        requirement: "0 (off) or 1 (filter every controller's command)",
                    });
                }
                self.filter.cbf = value == 1.0;
            }
            "optimiser.population" | "optimiser.map_compass_iters" | "optimiser.landmark_iters" => {
                if !(value >= 0.0 && value.fract() == 0.0 && value < 1e7) {
                    return Err(FsapioError::Invalid {
                        name: "parameter",
                        problem: format!("{name} must be a whole number >= 0; got {value}"),
                    });
                }
                let count = value as usize;
                match name {
                    "optimiser.population" => self.optimiser.population = count,
                    "optimiser.map_compass_iters" => self.optimiser.map_compass_iters = count,
                    _ => self.optimiser.landmark_iters = count,
                }
            }
            "guidance.cruise_speed" => {
                crate::error::require_positive("guidance.cruise_speed", value)?;
                for group in &mut self.groups {
                    let ratio = value / group.cruise_speed;
                    for &i in &group.members {
                        self.velocities[i] *= ratio;
                    }
                    group.cruise_speed = value;
                }
            }
            _ => *slot(self, name).ok_or_else(|| unknown(name))? = value,
        }
        Ok(())
    }

    /// Every parameter with its value, in [`PARAMETER_NAMES`] order.
    pub fn parameters(&self) -> Vec<(&'static str, f64)> {
        PARAMETER_NAMES.iter().map(|&n| (n, self.parameter(n).expect("a known name"))).collect()
    }

    /// The value of a named choice by dotted name (`"apf.field"` → `"paper"`).
    pub fn choice(&self, name: &str) -> Result<&'static str> {
        match name {
            "apf.field" => Ok(self.apf.field.as_str()),
            "safety.calibration" => Ok(self.safety.calibration.as_str()),
            "optimiser.cost" => Ok(self.optimiser.cost.as_str()),
            "optimiser.pio" => Ok(self.optimiser.operators.as_str()),
            _ => Err(unknown_choice(name)),
        }
    }

    /// Sets a named choice by dotted name; an unknown value is an error naming the
    /// parameter and listing the allowed values.
    pub fn set_choice(&mut self, name: &str, value: &str) -> Result<()> {
        match name {
            "apf.field" => self.apf.field = value.parse()?,
            "safety.calibration" => self.safety.calibration = value.parse()?,
            "optimiser.cost" => self.optimiser.cost = value.parse()?,
            "optimiser.pio" => self.optimiser.operators = value.parse()?,
            _ => return Err(unknown_choice(name)),
        }
        Ok(())
    }

    /// Every named choice with its value, in [`CHOICE_NAMES`] order.
    pub fn choices(&self) -> Vec<(&'static str, &'static str)> {
        CHOICE_NAMES.iter().map(|&n| (n, self.choice(n).expect("a known name"))).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn the_default_choices_are_the_repaired_and_danger_calibrated_ones() {
        let s = Scenario::paper(0, 0.0);
        assert_eq!(
            s.choices(),
            vec![
                ("apf.field", "passing"),
                ("safety.calibration", "danger-weighted"),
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
            err.contains("unknown parameter \"apf.kr\"")
                && err.contains("apf.k_r")
                && !err.contains("sim.dt")
        );
    }
}
