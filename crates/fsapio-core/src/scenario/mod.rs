//! Scenarios: drones, their groups and routes, obstacles and every parameter of a run.
//!
//! The built-in scenarios (geometry in metres, z up; the formation's altitude is 60 m
//! and cylinders are 200 m tall, so nothing flies over them):
//!
//! * [`Scenario::paper`] — the paper's five-UAV case (SPEC.md §6; Table 2 values). The
//!   paper gives parameters, not geometry; fsapio's, fixed before any optimiser-based
//!   controller was run on it: a V formation of 5 (slots 30 m apart) flies 1 800 m
//!   east at 10 m/s through (a) a gate of two cylinders (r = 30 m) whose 300 m gap is
//!   narrower than the 2·d0 of obstacle repulsion, so the field squeezes the wings
//!   together; (b) a cylinder on the route at x = 1 000 m that splits the formation;
//!   (c) a second gate at x = 1 400 m with a 240 m gap; and (d) oncoming traffic: 3
//!   drones in trail flying west along y = 15 m from x = 2 800 m to 1 150 m, which
//!   meet the formation head-on inside gate (c) at about t = 140 s — spatial
//!   congestion, local conflicts and path intersections, the situations the paper
//!   names. 8 drones in all. Monte-Carlo: the seed shifts every cylinder by up to
//!   ±20 m in x and y, every start by up to ±5 m, and the oncoming group's start by
//!   up to ±50 m along its route.
//!
//!   Why this geometry: cross traffic flying perpendicular to the route gives plain
//!   APF zero conflicts — its 40 m inter-drone repulsion keeps perpendicular traffic
//!   20 m or more apart — so it would test nothing. The head-on meeting in a gap was
//!   chosen with only `apf` and `fsa-apf` run on it, so it favours no optimiser, and
//!   is kept fixed so results stay comparable.
//! * [`Scenario::antipodal`] — N drones on a horizontal circle fly to the opposite
//!   point (the classic ORCA benchmark); starts jittered by up to ±0.5 m × `noise`.
//! * [`Scenario::crossing`] — two V formations of n meet head-on (lateral offset 10 m).
//! * [`Scenario::forest`] — N drones abreast cross a random field of cylinders.
//! * [`Scenario::corridor`] — a V formation through a corridor between two rows of
//!   cylinders (`gap` m wide), where APF's narrow-passage oscillation shows.

pub mod file;
pub mod parameters;

use crate::control::apf::ApfParams;
use crate::control::controller::Limits;
use crate::control::refined::OptimiserParams;
use crate::error::{FsapioError, Result};
use crate::math::Vector;
use crate::metrics::run::MetricThresholds;
use crate::safety::indicators::{require_bounded_vectors, IndicatorParams};
use crate::safety::zones::ZoneThresholds;
use crate::scenario::parameters::qualified;
use crate::world::guidance::Group;
use crate::world::obstacles::{Cylinder, Obstacle, ObstacleField};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Time stepping and dynamic limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimParams {
    /// Δt, s (paper: 0.05).
    pub dt: f64,
    /// Duration T, s (paper: 200).
    pub duration: f64,
    /// Speed limit v_max, m/s (paper: 15).
    pub v_max: f64,
    /// Acceleration limit a_max, m/s² (paper: 10).
    pub a_max: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        Self { dt: 0.05, duration: 200.0, v_max: 15.0, a_max: 10.0 }
    }
}

impl SimParams {
    /// The dynamic limits a controller's commands are clipped to.
    pub fn limits(&self) -> Limits {
        Limits { v_max: self.v_max, a_max: self.a_max }
    }
}

/// Safety assessment parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyParams {
    /// Indicator parameters (R = 300 m, τ = 2, k_r = 15, d0 = 200 m).
    pub indicators: IndicatorParams,
    /// θ1 (paper: 0.3).
    pub theta1: f64,
    /// θ2 (paper: 0.7).
    pub theta2: f64,
    /// PCA variance threshold μ (0.9).
    pub variance_threshold: f64,
    /// Controllers act on per-snapshot scores instead of the frozen frame (default false).
    pub per_snapshot: bool,
    /// How the frozen frame's scale is calibrated (`safety.calibration`; default
    /// `"danger-weighted"`, see [`crate::simulation::danger_calibration`]).
    pub calibration: crate::simulation::danger_calibration::Calibration,
}

impl Default for SafetyParams {
    fn default() -> Self {
        Self {
            indicators: IndicatorParams::default(),
            theta1: 0.3,
            theta2: 0.7,
            variance_threshold: 0.9,
            per_snapshot: false,
            calibration: crate::simulation::danger_calibration::Calibration::default(),
        }
    }
}

/// Everything a run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name ("paper", "antipodal", … or the user's).
    pub name: String,
    /// Initial positions, m.
    pub positions: Vec<Vector>,
    /// Initial velocities, m/s.
    pub velocities: Vec<Vector>,
    /// Groups and their virtual leaders (every drone in exactly one).
    pub groups: Vec<Group>,
    /// Vertical cylinders.
    pub obstacles: Vec<Cylinder>,
    /// Time stepping and limits.
    pub sim: SimParams,
    /// Safety assessment.
    pub safety: SafetyParams,
    /// Potential field.
    pub apf: ApfParams,
    /// Metric thresholds.
    pub metrics: MetricThresholds,
    /// Optimiser-based controllers (PIO, PSO).
    pub optimiser: OptimiserParams,
    /// The safety filter (SPEC.md §4b).
    pub filter: crate::filter::FilterParams,
}

fn invalid(name: &'static str, problem: String) -> FsapioError {
    FsapioError::Invalid { name, problem }
}

impl Scenario {
    /// A scenario from drones and groups, with the default parameters.
    pub fn new(
        name: &str,
        positions: Vec<Vector>,
        velocities: Vec<Vector>,
        groups: Vec<Group>,
        obstacles: Vec<Cylinder>,
    ) -> Self {
        Self {
            name: name.to_string(),
            positions,
            velocities,
            groups,
            obstacles,
            sim: SimParams::default(),
            safety: SafetyParams::default(),
            apf: ApfParams::default(),
            metrics: MetricThresholds::default(),
            optimiser: OptimiserParams::default(),
            filter: crate::filter::FilterParams::default(),
        }
    }

    /// The obstacles as collision geometry.
    pub fn obstacle_list(&self) -> Result<Vec<Obstacle>> {
        self.obstacles
            .iter()
            .map(|c| Obstacle::cylinder(c.center_x, c.center_y, c.radius, c.height))
            .collect()
    }

    /// Checks every field; the message names the offending one. Every parameter must be
    /// at most [`crate::math::COORDINATE_LIMIT`] (1e9) in magnitude.
    pub fn validate(&self) -> Result<()> {
        let n = self.positions.len();
        if n == 0 {
            return Err(invalid("positions", "the scenario has no drones".into()));
        }
        if self.velocities.len() != n {
            return Err(FsapioError::Shape {
                name: "velocities",
                found: format!("({}, 3)", self.velocities.len()),
                expected: format!("({n}, 3) to match positions"),
            });
        }
        require_bounded_vectors("positions", &self.positions)?;
        require_bounded_vectors("velocities", &self.velocities)?;
        for (name, value) in self.parameters() {
            crate::error::require_within_limit(name, value)?;
        }
        let s = &self.sim;
        for (name, value) in
            [("sim.dt", s.dt), ("sim.duration", s.duration), ("sim.v_max", s.v_max), ("sim.a_max", s.a_max)]
        {
            crate::error::require_positive(name, value)?;
        }
        let safety = |e| qualified("safety", e);
        self.safety.indicators.validate().map_err(safety)?;
        let (theta1, theta2) = (self.safety.theta1, self.safety.theta2);
        ZoneThresholds::new(theta1, theta2).map_err(|e| match e {
            // both names dotted, so a user who set only safety.theta2 sees it named
            FsapioError::Invalid { name: "theta1", .. } => FsapioError::Invalid {
                name: "safety.theta1",
                problem: format!("must be below safety.theta2; got theta1 = {theta1}, theta2 = {theta2}"),
            },
            other => safety(other),
        })?;
        crate::safety::pca::require_variance_threshold(self.safety.variance_threshold).map_err(safety)?;
        let a = &self.apf;
        crate::error::require_repulsion_range("apf.d0", a.d0)?;
        crate::error::require_repulsion_range("apf.d0_drone", a.d0_drone)?;
        crate::error::require_positive("apf.attraction_length", a.attraction_length)?;
        for (name, value) in [
            ("apf.k_a", a.k_a),
            ("apf.k_r", a.k_r),
            ("apf.k_v", a.k_v),
            ("apf.swirl", a.swirl),
            ("apf.alpha", a.alpha),
            ("apf.beta", a.beta),
        ] {
            crate::error::require_non_negative(name, value)?;
        }
        if a.beta > 1.0 {
            return Err(FsapioError::OutOfRange {
                name: "apf.beta",
                value: a.beta,
                requirement: "in [0, 1] (k_a (1 − β s) must stay ≥ 0)",
            });
        }
        self.filter.validate()?;
        let m = &self.metrics;
        for (name, value) in [
            ("metrics.body_radius", m.body_radius),
            ("metrics.conflict_distance", m.conflict_distance),
            ("metrics.obstacle_conflict_distance", m.obstacle_conflict_distance),
            ("metrics.arrival_tolerance", m.arrival_tolerance),
        ] {
            crate::error::require_positive(name, value)?;
        }
        let o = &self.optimiser;
        for (name, value) in
            [("optimiser.population", o.population), ("optimiser.map_compass_iters", o.map_compass_iters)]
        {
            if value == 0 {
                return Err(FsapioError::OutOfRange { name, value: 0.0, requirement: "at least 1" });
            }
        }
        if o.population < 3 {
            return Err(FsapioError::OutOfRange {
                name: "optimiser.population",
                value: o.population as f64,
                requirement: "at least 3 (improved PIO keeps 3 pigeons in its landmark phase)",
            });
        }
        for (name, value) in
            [("optimiser.map_compass_factor", o.map_compass_factor), ("optimiser.init_spread", o.init_spread)]
        {
            crate::error::require_non_negative(name, value)?;
        }
        for (name, value) in
            [("optimiser.horizon", o.horizon), ("optimiser.trigger_horizon", o.trigger_horizon)]
        {
            crate::error::require_positive(name, value)?;
        }
        crate::error::require_non_negative("optimiser.tolerance", o.tolerance)?;
        if !(0.0..=1.0).contains(&o.progress_weight) {
            return Err(FsapioError::OutOfRange {
                name: "optimiser.progress_weight",
                value: o.progress_weight,
                requirement: "in [0, 1]",
            });
        }
        let mut owner = vec![None; n];
        for (g, group) in self.groups.iter().enumerate() {
            crate::error::require_positive("guidance.cruise_speed", group.cruise_speed)?;
            if group.slots.len() != group.members.len() {
                return Err(invalid(
                    "groups",
                    format!("group {g} has {} members but {} slots", group.members.len(), group.slots.len()),
                ));
            }
            require_bounded_vectors("slots", &group.slots)?;
            require_bounded_vectors("route", &[group.start, group.goal])?;
            for &i in &group.members {
                match owner.get(i) {
                    None => {
                        return Err(invalid(
                            "groups",
                            format!("group {g} names drone {i}, but there are {n} drones"),
                        ))
                    }
                    Some(Some(other)) => {
                        return Err(invalid("groups", format!("drone {i} is in groups {other} and {g}")))
                    }
                    Some(None) => owner[i] = Some(g),
                }
            }
        }
        if let Some(i) = owner.iter().position(Option::is_none) {
            return Err(invalid(
                "groups",
                format!("drone {i} belongs to no group (give it a goal or a formation slot)"),
            ));
        }
        let field = ObstacleField::new(self.obstacle_list()?);
        for (i, p) in self.positions.iter().enumerate() {
            if let Some((k, proximity)) = field.nearest_clearance(p) {
                if proximity.clearance <= m.body_radius {
                    return Err(invalid(
                        "positions",
                        format!(
                            "drone {i} starts inside obstacle {k} (clearance {:.3} m ≤ body radius {} m)",
                            proximity.clearance, m.body_radius
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The paper's scenario (see the module docs); `perturbation` scales the
    /// Monte-Carlo perturbations drawn from `seed` (0 gives the nominal geometry).
    pub fn paper(seed: u64, perturbation: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut jitter = |amplitude: f64| perturbation * amplitude * rng.random_range(-1.0..=1.0);
        let altitude = 60.0;
        let v_slots = [(0.0, 0.0), (-30.0, 30.0), (-30.0, -30.0), (-60.0, 60.0), (-60.0, -60.0)];
        let cylinders = [(500.0, 180.0), (500.0, -180.0), (1000.0, 0.0), (1400.0, 150.0), (1400.0, -150.0)];
        let obstacles = cylinders
            .iter()
            .map(|&(x, y)| Cylinder {
                center_x: x + jitter(20.0),
                center_y: y + jitter(20.0),
                radius: 30.0,
                height: 200.0,
            })
            .collect();
        let formation = Group {
            start: Vector::new(0.0, 0.0, altitude),
            goal: Vector::new(1800.0, 0.0, altitude),
            cruise_speed: 10.0,
            members: (0..5).collect(),
            slots: v_slots.iter().map(|&(x, y)| Vector::new(x, y, 0.0)).collect(),
        };
        let cross_start = 2800.0 + jitter(50.0);
        let cross = Group {
            start: Vector::new(cross_start, 15.0, altitude),
            goal: Vector::new(1150.0, 15.0, altitude),
            cruise_speed: 10.0,
            members: (5..8).collect(),
            slots: (0..3).map(|k| Vector::new(-30.0 * k as f64, 0.0, 0.0)).collect(),
        };
        let mut positions = Vec::new();
        let mut velocities = Vec::new();
        for group in [&formation, &cross] {
            let rotation = group.rotation();
            let heading = (group.goal - group.start).normalize();
            for slot in &group.slots {
                let p = group.start + rotation * slot;
                positions.push(Vector::new(p.x + jitter(5.0), p.y + jitter(5.0), p.z));
                velocities.push(heading * group.cruise_speed);
            }
        }
        Self::new("paper", positions, velocities, vec![formation, cross], obstacles)
    }

    /// N drones on a circle of `radius` m swap to the opposite points (own goals, 10 m/s).
    pub fn antipodal(n: usize, radius: f64, seed: u64, noise: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let altitude = 60.0;
        let mut positions = Vec::with_capacity(n);
        let mut groups = Vec::with_capacity(n);
        for i in 0..n {
            let angle = std::f64::consts::TAU * i as f64 / n as f64;
            let mut jitter = || noise * 0.5 * rng.random_range(-1.0..=1.0);
            let start =
                Vector::new(radius * angle.cos() + jitter(), radius * angle.sin() + jitter(), altitude);
            let goal = Vector::new(-radius * angle.cos(), -radius * angle.sin(), altitude);
            positions.push(start);
            groups.push(Group {
                start,
                goal,
                cruise_speed: 10.0,
                members: vec![i],
                slots: vec![Vector::zeros()],
            });
        }
        let mut scenario = Self::new("antipodal", positions, vec![Vector::zeros(); n], groups, Vec::new());
        scenario.sim.duration = 2.0 * radius / 10.0 + 60.0;
        scenario
    }

    /// Two V formations of `n` drones each meet head-on along x (10 m lateral offset).
    pub fn crossing(n: usize, seed: u64, perturbation: f64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let altitude = 60.0;
        let v_slot = |k: usize| {
            let rank = k.div_ceil(2) as f64;
            let side = if k % 2 == 1 { 1.0 } else { -1.0 };
            Vector::new(-30.0 * rank, side * 30.0 * rank, 0.0)
        };
        let mut positions = Vec::new();
        let mut velocities = Vec::new();
        let mut groups = Vec::new();
        for (g, (start, goal)) in
            [((-1000.0, 0.0), (1000.0, 0.0)), ((1000.0, 10.0), (-1000.0, 10.0))].into_iter().enumerate()
        {
            let group = Group {
                start: Vector::new(start.0, start.1, altitude),
                goal: Vector::new(goal.0, goal.1, altitude),
                cruise_speed: 10.0,
                members: (g * n..(g + 1) * n).collect(),
                slots: (0..n).map(v_slot).collect(),
            };
            let rotation = group.rotation();
            let heading = (group.goal - group.start).normalize();
            for slot in &group.slots {
                let p = group.start + rotation * slot;
                let mut jitter = || perturbation * 5.0 * rng.random_range(-1.0..=1.0);
                positions.push(Vector::new(p.x + jitter(), p.y + jitter(), p.z));
                velocities.push(heading * group.cruise_speed);
            }
            groups.push(group);
        }
        let mut scenario = Self::new("crossing", positions, velocities, groups, Vec::new());
        scenario.sim.duration = 240.0;
        scenario
    }

    /// The benchmarks' dense random crossing: `n` drones uniform in a square at 25 m
    /// spacing (one per 625 m², side 25√n m) at 60 m altitude, at rest, each bound for
    /// its mirror image through the centre at 10 m/s, R = 60 m (≈ 18 drones within R)
    /// and the 10 nearest kept (ORCA's maxNeighbors). `benchmarks/bench_swarm.py` builds
    /// the same geometry from NumPy's generator.
    pub fn dense_crossing(n: usize, seed: u64) -> Self {
        let side = 25.0 * (n as f64).sqrt();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let positions: Vec<Vector> = (0..n)
            .map(|_| Vector::new(rng.random_range(0.0..side), rng.random_range(0.0..side), 60.0))
            .collect();
        let centre = Vector::new(side / 2.0, side / 2.0, 60.0);
        let groups = positions
            .iter()
            .enumerate()
            .map(|(i, &p)| Group {
                start: p,
                goal: 2.0 * centre - p,
                cruise_speed: 10.0,
                members: vec![i],
                slots: vec![Vector::zeros()],
            })
            .collect();
        let mut scenario =
            Self::new("dense-crossing", positions, vec![Vector::zeros(); n], groups, Vec::new());
        scenario.safety.indicators.perception_radius = 60.0;
        scenario.safety.indicators.max_neighbors = Some(10);
        scenario
    }

    /// `n` drones abreast (40 m apart) fly 2 000 m east through `n_obstacles` random
    /// cylinders (r ∈ [10, 30] m, at least 60 m apart surface to surface) in
    /// x ∈ [300, 1700] m, |y| ≤ 20 n + 200 m.
    pub fn forest(n: usize, n_obstacles: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let altitude = 60.0;
        let half_width = 20.0 * n as f64 + 200.0;
        let mut obstacles: Vec<Cylinder> = Vec::new();
        let mut attempts = 0;
        while obstacles.len() < n_obstacles && attempts < 100 * n_obstacles.max(1) {
            attempts += 1;
            let c = Cylinder {
                center_x: rng.random_range(300.0..1700.0),
                center_y: rng.random_range(-half_width..half_width),
                radius: rng.random_range(10.0..30.0),
                height: 200.0,
            };
            let apart = obstacles.iter().all(|o| {
                ((o.center_x - c.center_x).powi(2) + (o.center_y - c.center_y).powi(2)).sqrt()
                    - o.radius
                    - c.radius
                    >= 60.0
            });
            if apart {
                obstacles.push(c);
            }
        }
        let mut positions = Vec::new();
        let mut groups = Vec::new();
        for i in 0..n {
            let y = 40.0 * (i as f64 - (n as f64 - 1.0) / 2.0);
            let start = Vector::new(0.0, y, altitude);
            positions.push(start);
            groups.push(Group {
                start,
                goal: Vector::new(2000.0, y, altitude),
                cruise_speed: 10.0,
                members: vec![i],
                slots: vec![Vector::zeros()],
            });
        }
        let velocities = vec![Vector::new(10.0, 0.0, 0.0); n];
        let mut scenario = Self::new("forest", positions, velocities, groups, obstacles);
        // The carrots reach the goals at 200 s; 60 s more to arrive behind them.
        scenario.sim.duration = 260.0;
        scenario
    }

    /// A V formation of `n` drones flies through a corridor `gap` m wide between two
    /// rows of cylinders (r = 20 m, 60 m apart) from x = 500 to 1 300 m.
    pub fn corridor(n: usize, gap: f64, seed: u64, perturbation: f64) -> Self {
        let mut scenario = Self::crossing(n, seed, perturbation);
        scenario.positions.truncate(n);
        scenario.velocities.truncate(n);
        scenario.groups.truncate(1);
        let group = &mut scenario.groups[0];
        let shift = Vector::new(1000.0, 0.0, 0.0);
        group.start += shift;
        group.goal = Vector::new(1800.0, 0.0, group.goal.z);
        for p in &mut scenario.positions {
            *p += shift;
        }
        let radius = 20.0;
        scenario.obstacles = (0..=13)
            .flat_map(|k| {
                let x = 500.0 + 60.0 * k as f64;
                [1.0, -1.0].map(|side| Cylinder {
                    center_x: x,
                    center_y: side * (gap / 2.0 + radius),
                    radius,
                    height: 200.0,
                })
            })
            .collect();
        scenario.name = "corridor".into();
        scenario.sim.duration = 200.0;
        scenario
    }
}
