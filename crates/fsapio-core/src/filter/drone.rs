//! One drone's filter: its command â, its partners and nearby surfaces in plain data
//! (so it depends on no neighbour-list type), the half-spaces of [`super::barrier`], and
//! the QP of [`super::solver`].

use super::barrier::{pair_half_space, surface_half_space};
use super::robust::{robust_pair_half_space, robust_surface_half_space, Margins};
use super::solver::{solve_with, HalfSpace, Scratch};
use crate::math::Vector;

/// Another drone as the filter sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Partner {
    /// Position, m.
    pub position: Vector,
    /// Velocity, m/s.
    pub velocity: Vector,
    /// D_s of the pair, m (rᵢ + rⱼ + `filter.margin`).
    pub separation: f64,
    /// The partner's braking budget αⱼ, m/s²; the own share of the pair's constraint is
    /// αᵢ/(αᵢ + αⱼ) (½ for equal drones; 1 for a partner that does not brake, αⱼ = 0).
    pub braking: f64,
    /// What the drone does not know about the pair ([`super::robust`]; none with perfect
    /// information).
    pub margins: Margins,
}

/// A static surface near the drone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Clearance to the surface, m.
    pub clearance: f64,
    /// Unit outward normal at the closest point.
    pub outward: Vector,
    /// D_o, m (rᵢ + `filter.obstacle_margin`).
    pub separation: f64,
    /// What the drone does not know about its clearance ([`super::robust`]).
    pub margins: Margins,
}

/// The drone's own filter constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DroneLimits {
    /// Own braking budget αᵢ, m/s².
    pub braking: f64,
    /// Acceleration bound a_max, m/s² (the QP's ball).
    pub a_max: f64,
    /// γ of the class-K term γh³, s/m².
    pub gamma: f64,
}

/// What [`filter_drone`] decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Filtered {
    /// The filtered command (inside the a_max ball).
    pub acceleration: Vector,
    /// The command differs from the nominal one clipped to a_max.
    pub changed: bool,
    /// The half-spaces and the ball intersected (else least maximal violation).
    pub feasible: bool,
    /// Partners and surfaces inside their separation.
    pub inside: usize,
}

/// Drone i's half-spaces at state (`position`, `velocity`): one per partner
/// ([`pair_half_space`]) then one per surface ([`surface_half_space`]), written into
/// `constraints` (cleared first), in that order. Returns how many partners and surfaces
/// are inside their separation. These are the constraints [`filter_drone`] projects on,
/// and what the look-ahead of the optimiser-based controllers plans against.
pub fn half_spaces(
    position: Vector,
    velocity: Vector,
    partners: impl IntoIterator<Item = Partner>,
    surfaces: impl IntoIterator<Item = Surface>,
    limits: &DroneLimits,
    constraints: &mut Vec<HalfSpace>,
) -> usize {
    constraints.clear();
    let mut inside = 0;
    for partner in partners {
        let (dp, dv) = (position - partner.position, velocity - partner.velocity);
        let (h, is_inside) = if partner.margins.is_none() {
            pair_half_space(dp, dv, partner.separation, limits.braking, partner.braking, limits.gamma)
        } else {
            let m = &partner.margins;
            robust_pair_half_space(
                dp,
                dv,
                partner.separation,
                limits.braking,
                partner.braking,
                limits.gamma,
                m,
            )
        };
        inside += usize::from(is_inside);
        constraints.push(h);
    }
    for surface in surfaces {
        let (c, n, d) = (surface.clearance, surface.outward, surface.separation);
        let (h, is_inside) = if surface.margins.is_none() {
            surface_half_space(c, n, velocity, d, limits.braking, limits.gamma)
        } else {
            robust_surface_half_space(c, n, velocity, d, limits.braking, limits.gamma, &surface.margins)
        };
        inside += usize::from(is_inside);
        constraints.push(h);
    }
    inside
}

/// Filters drone i's command `nominal` at state (`position`, `velocity`).
#[allow(clippy::too_many_arguments)] // the drone's state, its command, its world and two reused buffers
pub fn filter_drone(
    position: Vector,
    velocity: Vector,
    nominal: Vector,
    partners: impl IntoIterator<Item = Partner>,
    surfaces: impl IntoIterator<Item = Surface>,
    limits: &DroneLimits,
    constraints: &mut Vec<HalfSpace>,
    scratch: &mut Scratch,
) -> Filtered {
    let inside = half_spaces(position, velocity, partners, surfaces, limits, constraints);
    let clipped = crate::math::clip_norm(nominal, limits.a_max);
    let solution = solve_with(nominal, constraints, limits.a_max, scratch);
    Filtered {
        acceleration: solution.point,
        changed: solution.point != clipped,
        feasible: solution.feasible,
        inside,
    }
}
