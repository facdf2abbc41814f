//! [`Scenario::validate`]: the parameter structs check themselves (each `validate()`
//! sits beside its fields and names the dotted parameter), the scenario checks what
//! spans them: drones, groups and where the drones start.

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

    /// Checks every parameter against its declaration ([`PARAMETERS`]: at most
    /// [`crate::math::COORDINATE_LIMIT`] in magnitude, in its range), then what spans
    /// several fields (Δt ≤ T, θ1 < θ2); the error names the dotted parameter (`sim.dt`,
    /// `safety.theta1`, …).
    pub fn validate_parameters(&self) -> Result<()> {
        for parameter in PARAMETERS {
            parameter.check(self)?;
        }
        self.sim.validate()?;
        self.safety.validate()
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
