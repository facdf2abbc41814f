//! The one declaration of every scenario parameter: dotted name, field, kind and
//! range, unit, and a one-line description. Defaults are the owning structs' `Default`.
//! Within a section, the named choices come after the numbers (the order files are
//! written in). A new parameter is one line here plus its field; a new section, its
//! struct as a field of [`Scenario`] plus its lines (`docs/scenario-format.md`,
//! "Adding a parameter").

use super::declaration::{choice, count, count_or_none, flag, real, Parameter};
use super::range::Range;
use super::slot::{field, Slot, Typed, Value};
use crate::control::refined::MAX_OPTIMISER_COUNT;
use crate::error::{require_positive, Result};
use crate::safety::indicators::MAX_TAU;
use crate::scenario::{Scenario, DEFAULT_CRUISE_SPEED};

const POSITIVE: Range = Range::POSITIVE;
const NON_NEGATIVE: Range = Range::NON_NEGATIVE;
const REPULSION_RANGE: Range = Range::REPULSION_RANGE;
const UNIT_INTERVAL: Range = Range::within(0.0, 1.0, "in [0, 1]");
const MAX_COUNT: f64 = MAX_OPTIMISER_COUNT as f64;
const BELOW_MAX_COUNT: &str = "below 10000000 (fsapio_core::control::refined::MAX_OPTIMISER_COUNT)";

/// Every parameter, by section: sim, safety, apf, metrics, guidance, optimiser, filter,
/// sense, comms, wind.
#[rustfmt::skip]
pub const PARAMETERS: &[Parameter] = &[
    // [sim]: crate::world::dynamics::SimParams
    real("sim.dt", field!(sim.dt), POSITIVE, "s", "time step Δt"),
    real("sim.duration", field!(sim.duration), POSITIVE, "s", "duration T of a run (round(T/Δt) steps)"),
    real("sim.v_max", field!(sim.v_max), POSITIVE, "m/s", "speed limit v_max"),
    real("sim.a_max", field!(sim.a_max), POSITIVE, "m/s²", "acceleration limit a_max"),
    flag("sim.planar", field!(sim.planar), "every drone holds its start altitude; control, filter and integrator in the horizontal plane (docs/method.md §7)"),
    real("sim.actuator_lag", field!(sim.actuator_lag), NON_NEGATIVE, "s", "time constant τ of the first-order lag of the delivered acceleration (0: none)"),
    // [safety]: crate::scenario::SafetyParams and its crate::safety::indicators::IndicatorParams
    real("safety.perception_radius", field!(safety.indicators.perception_radius), POSITIVE, "m", "perception radius R of the indicators"),
    real("safety.tau", field!(safety.indicators.tau),
        POSITIVE.and_at_most(MAX_TAU, "at most 100 (10^τ, the potential at the 0.1 m floor, must stay finite)"),
        "", "exponent τ of the local potential energy"),
    real("safety.k_r", field!(safety.indicators.k_r), NON_NEGATIVE, "", "repulsion coefficient k_r of the indicators"),
    real("safety.d0", field!(safety.indicators.d0), REPULSION_RANGE, "m", "repulsion range d0 of the indicators"),
    count_or_none("safety.max_neighbors", field!(safety.indicators.max_neighbors), "no cap", "keep the k nearest neighbours of each drone"),
    real("safety.theta1", field!(safety.theta1), UNIT_INTERVAL, "", "score ≤ θ1: safe (θ1 < θ2)"),
    real("safety.theta2", field!(safety.theta2), UNIT_INTERVAL, "", "score ≥ θ2: high-risk"),
    real("safety.variance_threshold", field!(safety.variance_threshold),
        Range::above(0.0, "in (0, 1]").and_at_most(1.0, "in (0, 1]"), "", "PCA variance threshold μ"),
    real("safety.approach_horizon", field!(safety.indicators.approach_horizon), POSITIVE, "s", "horizon T of the closest-approach columns"),
    flag("safety.per_snapshot", field!(safety.per_snapshot), "controllers act on per-snapshot scores instead of the frozen frame"),
    choice("safety.calibration", field!(safety.calibration), "how the frozen frame's score scale is calibrated"),
    choice("safety.columns", field!(safety.indicators.columns), "the indicator row: the paper's columns, or with the closest-approach columns"),
    choice("safety.frame", field!(safety.frame), "the frame a run uses when none is given: the general frame, or calibrated on the scenario"),
    // [apf]: crate::control::apf::ApfParams
    real("apf.k_a", field!(apf.k_a), NON_NEGATIVE, "m/s²", "attraction gain k_a"),
    real("apf.k_r", field!(apf.k_r), NON_NEGATIVE, "m/s²", "obstacle repulsion gain k_r"),
    real("apf.d0", field!(apf.d0), REPULSION_RANGE, "m", "obstacle repulsion range d0"),
    real("apf.d0_drone", field!(apf.d0_drone), REPULSION_RANGE, "m", "inter-drone repulsion range"),
    real("apf.attraction_length", field!(apf.attraction_length), POSITIVE, "m", "linear attraction within this distance L of the slot, conical beyond"),
    real("apf.k_v", field!(apf.k_v), NON_NEGATIVE, "1/s", "velocity damping k_v"),
    real("apf.swirl", field!(apf.swirl), NON_NEGATIVE, "", "tangential share of the obstacle repulsion"),
    real("apf.alpha", field!(apf.alpha), NON_NEGATIVE, "", "FSA gain on repulsion: k_r (1 + α s)"),
    real("apf.beta", field!(apf.beta),
        NON_NEGATIVE.and_at_most(1.0, "in [0, 1] (k_a (1 − β s) must stay ≥ 0)"), "", "FSA gain on attraction: k_a (1 − β s)"),
    choice("apf.field", field!(apf.field), "the potential field of every APF-based controller"),
    // [metrics]: crate::world::separation::Separation
    real("metrics.body_radius", field!(metrics.body_radius), POSITIVE, "m", "body radius of a drone without one of its own (collision below r_i + r_j)"),
    real("metrics.conflict_distance", field!(metrics.conflict_distance), POSITIVE, "m", "drone–drone conflict below this separation"),
    real("metrics.obstacle_conflict_distance", field!(metrics.obstacle_conflict_distance), POSITIVE, "m", "drone–obstacle conflict below this clearance"),
    real("metrics.arrival_tolerance", field!(metrics.arrival_tolerance), POSITIVE, "m", "arrived within this distance of the final slot"),
    // guidance: per group, no file section
    guidance_cruise_speed(),
    // [optimiser]: crate::control::optimiser_params::OptimiserParams and its PioParams
    count("optimiser.population", field!(optimiser.pio.population),
        Range::at_least(3.0, "at least 3 (improved PIO keeps 3 pigeons in its landmark phase)").and_below(MAX_COUNT, BELOW_MAX_COUNT),
        "pigeons or particles N_p"),
    count("optimiser.map_compass_iters", field!(optimiser.pio.map_compass_iters),
        Range::at_least(1.0, "at least 1").and_below(MAX_COUNT, BELOW_MAX_COUNT),
        "map-and-compass iterations N_c1 (PSO: with the landmark ones)"),
    count("optimiser.landmark_iters", field!(optimiser.pio.landmark_iters), Range::below(MAX_COUNT, BELOW_MAX_COUNT), "landmark iterations N_c2"),
    real("optimiser.map_compass_factor", field!(optimiser.pio.map_compass_factor), NON_NEGATIVE, "", "factor r of the map-and-compass operator"),
    real("optimiser.init_spread", field!(optimiser.pio.init_spread), NON_NEGATIVE, "", "initial spread σ of the swarm around the APF direction"),
    real("optimiser.horizon", field!(optimiser.horizon), POSITIVE, "s", "look-ahead horizon H of the cost"),
    real("optimiser.trigger_horizon", field!(optimiser.trigger_horizon), POSITIVE, "s", "T_c: the conflict trigger of pio and pso and the look-ahead collision horizon"),
    real("optimiser.progress_weight", field!(optimiser.progress_weight), UNIT_INTERVAL, "", "weight w_p of the progress term of the ranked cost"),
    real("optimiser.tolerance", field!(optimiser.pio.tolerance), NON_NEGATIVE, "", "convergence tolerance of the repaired PIO (unit directions; 0: never stops early)"),
    choice("optimiser.cost", field!(optimiser.cost), "the look-ahead cost the optimiser minimises"),
    choice("optimiser.pio", field!(optimiser.pio.operators), "the PIO operators"),
    // [filter]: crate::filter::FilterParams
    flag("filter.cbf", field!(filter.cbf), "filter every controller's command (docs/method.md §4b)"),
    real("filter.margin", field!(filter.margin), NON_NEGATIVE, "m", "pair separation D_s = r_i + r_j + margin"),
    real("filter.obstacle_margin", field!(filter.obstacle_margin), NON_NEGATIVE, "m", "obstacle separation D_o = r_i + margin"),
    real("filter.gamma", field!(filter.gamma), POSITIVE, "s/m²", "class-K term γ h³ of the barrier"),
    real("filter.braking", field!(filter.braking),
        Range::above(0.0, BRAKING).and_at_most(0.5, BRAKING), "", "braking budget α = braking · a_max"),
    real("filter.range", field!(filter.range), NON_NEGATIVE, "m", "partner range (0: the braking distance at 2 v_max)"),
    // [sense]: crate::world::perception::SenseParams
    real("sense.position_noise", field!(sense.position_noise), NON_NEGATIVE, "m", "standard deviation σ_p per axis of every position observation and own estimate"),
    real("sense.velocity_noise", field!(sense.velocity_noise), NON_NEGATIVE, "m/s", "standard deviation σ_v per axis of every velocity observation and own estimate"),
    // [comms]: crate::world::perception::CommsParams
    real("comms.delay", field!(comms.delay), NON_NEGATIVE, "s", "delay of the neighbours' states (round(delay/Δt) steps)"),
    real("comms.loss", field!(comms.loss), Range::at_least(0.0, LOSS).and_below(1.0, LOSS), "", "probability that one message (pair, step) is lost"),
    // [wind]: crate::world::wind::WindParams
    real("wind.x", field!(wind.x), Range::FINITE, "m/s", "constant wind along world x"),
    real("wind.y", field!(wind.y), Range::FINITE, "m/s", "constant wind along world y"),
    real("wind.gust", field!(wind.gust), NON_NEGATIVE, "m/s", "gust standard deviation σ_g per axis (first-order Gauss–Markov)"),
    real("wind.drag", field!(wind.drag), NON_NEGATIVE, "1/s", "linear drag per unit mass c: the wind's disturbance is c (w + g)"),
    real("wind.gust_time", field!(wind.gust_time), POSITIVE, "s", "correlation time T_g of the gusts"),
];

const LOSS: &str = "in [0, 1) (a radio that loses every message tells nothing)";

const BRAKING: &str = "in (0, 0.5]: one drone alone must be able to brake a pair at 2·braking·a_max ≤ a_max";

/// `guidance.cruise_speed`: every group's cruise speed (reads the first group's; the
/// default with none). Setting it scales the initial velocities with it.
const fn guidance_cruise_speed() -> Parameter {
    fn get(s: &Scenario) -> Value<'static> {
        Value::Real(s.groups.first().map_or(DEFAULT_CRUISE_SPEED, |g| g.cruise_speed))
    }
    fn set(s: &mut Scenario, value: Value<'_>) -> Result<()> {
        let speed = f64::from_value(value)?;
        require_positive("guidance.cruise_speed", speed)?;
        for group in &mut s.groups {
            let ratio = speed / group.cruise_speed;
            for &i in &group.members {
                s.velocities[i] *= ratio;
            }
            group.cruise_speed = speed;
        }
        Ok(())
    }
    let field: Typed<f64> = Typed::new(get, set, |_| DEFAULT_CRUISE_SPEED);
    let doc = "cruise speed of every group (reads the first group's; scales the initial velocities)";
    Parameter { in_file: false, ..real("guidance.cruise_speed", field, POSITIVE, "m/s", doc) }
}
