//! The potential field the APF-based controllers fly, by `apf.field`: the dispatcher
//! above the two fields, the paper's ([`crate::control::apf`], `"paper"`) and the
//! default passing field ([`crate::control::passing`], `"passing"`), which shares the
//! paper field's terms and primitives.

use crate::control::apf::{paper_acceleration, ApfField, ApfParams, DroneState, Gains};
use crate::control::passing::{passing_acceleration, passing_acceleration_at};
use crate::math::Vector;
use crate::world::neighbors::Neighbor;
use crate::world::obstacles::ObstacleField;

/// The APF acceleration of one drone (before the a_max clip), m/s², in the field
/// `params.field` selects.
pub fn apf_acceleration(
    state: &DroneState<'_>,
    neighbours: &[Neighbor],
    obstacles: &ObstacleField,
    params: &ApfParams,
    gains: Gains,
) -> Vector {
    match params.field {
        ApfField::Passing => passing_acceleration(state, neighbours, obstacles, params, gains),
        ApfField::Paper => paper_acceleration(state, neighbours, obstacles, params, gains),
    }
}

/// [`apf_acceleration`] given the neighbours' distances too (m, `distances[a]` =
/// `√d²` of `neighbours[a]`, as the neighbour lists carry them): the same bits.
pub fn apf_acceleration_at(
    state: &DroneState<'_>,
    neighbours: &[Neighbor],
    distances: &[f64],
    obstacles: &ObstacleField,
    params: &ApfParams,
    gains: Gains,
) -> Vector {
    debug_assert_eq!(neighbours.len(), distances.len());
    match params.field {
        ApfField::Passing => {
            let pairs = neighbours.iter().zip(distances).map(|(nb, &d)| (nb.index, d));
            passing_acceleration_at(state, pairs, obstacles, params, gains)
        }
        ApfField::Paper => paper_acceleration(state, neighbours, obstacles, params, gains),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::apf::FieldLimits;

    /// A drone held in the high-risk zone (s = 1) 10 m from its goal, alone, at rest:
    /// with the fixed damping it is still ≈ 2 m off after 60 s (time constant
    /// k_v L/k_a^i = 36 s); with the damping ratio kept, within 0.5 m.
    #[test]
    fn a_high_risk_drone_next_to_its_goal_reaches_it() {
        for field in [ApfField::Passing, ApfField::Paper] {
            let params = ApfParams { field, ..ApfParams::default() };
            let gains = params.adaptive_gains(1.0);
            let target = Vector::zeros();
            let (mut p, mut v) = (Vector::new(10.0, 0.0, 0.0), Vector::zeros());
            let dt = 0.05;
            for _ in 0..1200 {
                let positions = [p];
                let velocities = [v];
                let state = DroneState {
                    index: 0,
                    positions: &positions,
                    velocities: &velocities,
                    targets: &[target],
                    target_velocities: &[Vector::zeros()],
                    limits: FieldLimits::default(),
                    radii: &[],
                    velocity: v,
                    target,
                    target_velocity: Vector::zeros(),
                };
                let a = apf_acceleration(&state, &[], &ObstacleField::new(vec![]), &params, gains);
                v += a * dt;
                p += v * dt;
            }
            assert!(p.norm() < 0.5, "{field:?}: {} m from the goal after 60 s", p.norm());
        }
    }
}
