//! [`Scenario::validate`]: the parameter structs check themselves (each `validate()`
//! sits beside its fields and names the dotted parameter), the scenario checks what
//! spans them: drones, groups and where the drones start (no two bodies overlapping,
//! [`first_overlap`]; none inside an obstacle).

use crate::error::{FsapioError, Result};
use crate::safety::indicators::require_bounded_vectors;
use crate::safety::zones::ZoneThresholds;
use crate::scenario::parameters::PARAMETERS;
use crate::scenario::SafetyParams;
use crate::scenario::Scenario;
use crate::world::obstacles::ObstacleField;

fn invalid(name: &'static str, problem: String) -> FsapioError {
    FsapioError::Invalid { name, problem }
}

impl Scenario {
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
        self.validate_parameters()?;
        self.validate_radii()?;
        self.validate_cooperative()?;
        self.validate_groups()?;
        self.validate_filter_range()?;
        self.validate_separation()?;
        self.validate_starts()?;
        self.validate_planar()
    }

    /// The cooperation flags: none, or one per drone.
    fn validate_cooperative(&self) -> Result<()> {
        let n = self.positions.len();
        if !self.cooperative.is_empty() && self.cooperative.len() != n {
            return Err(FsapioError::Shape {
                name: "cooperative",
                found: format!("({},)", self.cooperative.len()),
                expected: format!("({n},) to match positions, or none"),
            });
        }
        Ok(())
    }

    /// In planar flight (`sim.planar`) every drone holds its start altitude, so its
    /// targets must stay there and it must start without vertical velocity: the
    /// leader's route level (start and goal at one altitude) plus the slot's height
    /// is the drone's start altitude. Drones may fly at different altitudes (flight
    /// levels); the message names every drone that breaks the rule (up to five) and
    /// the altitudes.
    fn validate_planar(&self) -> Result<()> {
        if !self.sim.planar {
            return Ok(());
        }
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
        let mut problems = Vec::new();
        for group in &self.groups {
            for (&i, slot) in group.members.iter().zip(&group.slots) {
                let z = self.positions[i].z;
                let (from, to) = (group.start.z + slot.z, group.goal.z + slot.z);
                if !same(from, z) || !same(to, z) {
                    problems.push(format!(
                        "drone {i} starts at z = {z} m but its target goes from z = {from} m to z = {to} m"
                    ));
                } else if self.velocities[i].z != 0.0 {
                    problems.push(format!(
                        "drone {i} starts with a vertical velocity of {} m/s",
                        self.velocities[i].z
                    ));
                }
            }
        }
        if problems.is_empty() {
            return Ok(());
        }
        let shown = problems.len().min(5);
        let more = if problems.len() > shown {
            format!("; and {} more", problems.len() - shown)
        } else {
            String::new()
        };
        Err(invalid(
            "sim.planar",
            format!(
                "every drone must hold its start altitude (its goal or formation slot at that altitude, no vertical \
                 velocity): {}{more}",
                problems[..shown].join("; ")
            ),
        ))
    }

    /// A `filter.range` > 0 (it replaces both derived partner ranges, docs/method.md
    /// §4b) must be at least both at the fastest closing speeds the scenario allows
    /// (u = v_max: `2 r_max + margin + v_c²/(4α) + v_c Δt`, v_c = 2 (v_max + a_max Δt),
    /// and the surfaces' `r_max + obstacle_margin + u_c²/(2α) + u_c Δt`): a shorter
    /// range hides a pair that can no longer brake before D_s (a head-on `cbf` pair
    /// then collides).
    fn validate_filter_range(&self) -> Result<()> {
        let range = self.filter.range;
        if range <= 0.0 {
            return Ok(());
        }
        let derived = crate::filter::step::FilterParams { range: 0.0, ..self.filter };
        let r_max = self.radii().into_iter().fold(0.0, f64::max);
        let v = self.sim.v_max;
        let bound =
            derived.neighbor_range(r_max, v, &self.sim).max(derived.obstacle_range(r_max, v, &self.sim));
        if range < bound {
            return Err(invalid(
                "filter.range",
                format!(
                    "must be 0 (derived) or at least the braking range at the closing speeds this \
                     scenario allows, {bound:.3} m (2 r_max + filter.margin + v_c²/(4α) + v_c Δt, \
                     v_c = 2 (sim.v_max + sim.a_max Δt)); got {}",
                    crate::error::shown(&range)
                ),
            ));
        }
        Ok(())
    }

    /// No two bodies overlap at the start: |x_i − x_j| ≥ r_i + r_j ([`first_overlap`]).
    fn validate_separation(&self) -> Result<()> {
        match first_overlap(&self.positions, &self.radii()) {
            None => Ok(()),
            Some(overlap) => Err(invalid("positions", overlap.to_string())),
        }
    }

    /// Checks every parameter against its declaration ([`PARAMETERS`]: at most
    /// [`crate::math::COORDINATE_LIMIT`] in magnitude, in its range), then what spans
    /// several fields (Δt ≤ T, θ1 < θ2); the error names the dotted parameter (`sim.dt`,
    /// `safety.theta1`, …).
    pub fn validate_parameters(&self) -> Result<()> {
        for parameter in PARAMETERS {
            parameter.check(self)?;
        }
        self.sim.validate()?;
        self.flight_steps()?;
        self.safety.validate()
    }

    /// The steps of one flight, round(`sim.duration` / `sim.dt`), at most
    /// [`crate::limits::MAX_STEPS`] ([`crate::limits::flight_steps`]: the error names
    /// `sim.dt`; checked in floating point before any conversion).
    pub fn flight_steps(&self) -> Result<usize> {
        crate::limits::flight_steps(self.sim.duration, self.sim.dt)
    }

    /// Every group consistent (one slot per member, bounded route and slots, a cruise
    /// speed > 0) and every drone in exactly one group.
    fn validate_groups(&self) -> Result<()> {
        let n = self.positions.len();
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
        Ok(())
    }

    /// The per-drone radii: none, or one per drone, each finite, > 0 and at most
    /// [`crate::math::COORDINATE_LIMIT`] (m).
    fn validate_radii(&self) -> Result<()> {
        let n = self.positions.len();
        if !self.radii.is_empty() && self.radii.len() != n {
            return Err(FsapioError::Shape {
                name: "radii",
                found: format!("({},)", self.radii.len()),
                expected: format!("({n},) to match positions, or none"),
            });
        }
        for (i, r) in self.radii.iter().enumerate() {
            if let Some(r) = *r {
                if !(r.is_finite() && r > 0.0 && r <= crate::math::COORDINATE_LIMIT) {
                    return Err(invalid(
                        "radii",
                        format!(
                            "the radius of drone {i} must be finite, > 0 and at most 1e9 m; got {}",
                            crate::error::shown(&r)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// No drone starts inside (or touching) an obstacle: clearance > its body radius r_i.
    fn validate_starts(&self) -> Result<()> {
        let field = ObstacleField::new(self.obstacle_list()?);
        for (i, p) in self.positions.iter().enumerate() {
            let body = self.radius(i);
            if let Some((k, proximity)) = field.nearest_clearance(p) {
                if proximity.clearance <= body {
                    return Err(invalid(
                        "positions",
                        format!(
                            "drone {i} starts inside obstacle {k} (clearance {:.3} m ≤ body radius {body} m)",
                            proximity.clearance
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Two drones whose bodies overlap at the start (`i < j`), as [`first_overlap`] finds them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overlap {
    /// The lower index.
    pub i: usize,
    /// The higher index.
    pub j: usize,
    /// |x_i − x_j|, m.
    pub distance: f64,
    /// r_i + r_j, m.
    pub contact: f64,
}

impl std::fmt::Display for Overlap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Overlap { i, j, distance, contact } = *self;
        write!(
            f,
            "drone {j} starts {distance} m from drone {i}, closer than their body radii r_{i} + r_{j} ({contact} m)"
        )
    }
}

/// The start-geometry check every entry shares (constructors, builders, sweeps, files):
/// the first pair with |x_i − x_j| < r_i + r_j — the lowest j, then the lowest i < j,
/// as a loop over all pairs in that order finds it — or `None`. A hash grid of cells
/// 2·max r wide: each drone is compared with those in its own and the 26 adjacent
/// cells only, O(N) for bodies that do not overlap (a cell then holds a bounded number
/// of them when the radii are alike).
pub fn first_overlap(positions: &[crate::math::Vector], radii: &[f64]) -> Option<Overlap> {
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    if positions.len() < 2 || !(r_max > 0.0 && r_max.is_finite()) {
        return None;
    }
    let cell = 2.0 * r_max;
    let key = |p: &crate::math::Vector| {
        [p.x, p.y, p.z].map(|c| (c / cell).floor().clamp(i64::MIN as f64, i64::MAX as f64) as i64)
    };
    let mut grid: std::collections::HashMap<[i64; 3], Vec<usize>> = std::collections::HashMap::new();
    for (i, p) in positions.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    for (j, p) in positions.iter().enumerate() {
        let [x, y, z] = key(p);
        let mut lowest: Option<Overlap> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let at = [x.saturating_add(dx), y.saturating_add(dy), z.saturating_add(dz)];
                    for &i in grid.get(&at).map_or(&[][..], Vec::as_slice) {
                        if i >= j || lowest.is_some_and(|o| o.i < i) {
                            continue;
                        }
                        let (distance, contact) = ((p - positions[i]).norm(), radii[i] + radii[j]);
                        if distance < contact {
                            lowest = Some(Overlap { i, j, distance, contact });
                        }
                    }
                }
            }
        }
        if lowest.is_some() {
            return lowest;
        }
    }
    None
}

impl SafetyParams {
    /// Checks what spans several fields, θ1 < θ2, naming both dotted parameters (each
    /// one's range is checked by its declaration, [`crate::scenario::parameters`]).
    pub fn validate(&self) -> Result<()> {
        let safety = |e| crate::scenario::parameters::qualified("safety", e);
        let (theta1, theta2) = (self.theta1, self.theta2);
        ZoneThresholds::new(theta1, theta2).map_err(|e| match e {
            // both names dotted, so a user who set only safety.theta2 sees it named
            FsapioError::Invalid { name: "theta1", .. } => FsapioError::Invalid {
                name: "safety.theta1",
                problem: format!("must be below safety.theta2; got theta1 = {theta1}, theta2 = {theta2}"),
            },
            other => safety(other),
        })?;
        Ok(())
    }
}
