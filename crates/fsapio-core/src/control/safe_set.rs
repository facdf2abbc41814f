//! The safety filter's constraints as the optimiser sees them (docs/method.md §4b): when a
//! step's commands go through the filter, drone i's command will be projected onto the
//! half-spaces `nₖᵀ a ≤ bₖ` of [`crate::filter::barrier`] (one per partner and surface)
//! intersected with the a_max ball. A direction outside that set is one the filter will
//! change, so it is not the direction the optimiser should pick: the look-ahead charges
//! it ([`crate::control::lookahead::LookAhead::with_safe_set`]) and the optimiser-based
//! controllers also refine a drone whose APF command lies outside
//! ([`crate::control::refined`]).
//!
//! The half-spaces are built with the filter's own function ([`crate::filter::half_spaces`])
//! from the drone's state, its partners' states, the radii, `filter.margin`,
//! `filter.obstacle_margin`, `filter.braking` and `filter.gamma`, each partner braking at
//! the same α. Approximations, documented: the partners are the drone's neighbours
//! within the perception radius R (the filter finds its own, within its partner range,
//! which at the defaults is below R, 100 m against 300 m; a neighbour beyond the filter's
//! range has a constraint that cannot bind, so the extra partners change nothing), and
//! with `safety.max_neighbors` only the listed neighbours are seen; the surfaces are those
//! within the filter's obstacle range for a drone at v_max. Under imperfect information
//! (docs/method.md §7) the half-spaces are built from the drone's beliefs without the
//! filter's robust margins ([`crate::filter::robust`]): the filter's own set is then
//! smaller, and it still has the last word.

use crate::control::controller::StepContext;
use crate::filter::{half_spaces, DroneLimits, FilterParams, HalfSpace, Margins, Partner, Surface};
use crate::math::Vector;
use crate::world::dynamics::SimParams;

/// A violation below this, m/s², counts as inside (the filter's QP resolves its
/// constraints to 1e-10 after normalisation; this leaves room for the rounding of a
/// direction scaled by |a^APF|).
pub const INSIDE_TOLERANCE: f64 = 1e-9;

/// Drone i's filter half-spaces at one step, and what each one is against.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SafeSet {
    /// The half-spaces `nₖᵀ a ≤ bₖ`: one per partner, then one per surface.
    pub constraints: Vec<HalfSpace>,
    /// Per constraint: the partner's position and the pair's D_s, m (`None` for a
    /// surface).
    pub partners: Vec<Option<(Vector, f64)>>,
}

impl SafeSet {
    /// Drone `i`'s filter half-spaces at the step of `ctx` under `filter` (module docs).
    pub fn of(ctx: &StepContext<'_>, i: usize, filter: &FilterParams) -> Self {
        let sim = SimParams {
            dt: ctx.dt,
            duration: ctx.dt,
            v_max: ctx.limits.v_max,
            a_max: ctx.limits.a_max,
            planar: ctx.limits.planar,
            ..SimParams::default()
        };
        let alpha = filter.alpha(&sim);
        let limits = DroneLimits { braking: alpha, a_max: ctx.limits.a_max, gamma: filter.gamma };
        let r_i = ctx.radius(i);
        let partners: Vec<Partner> = ctx
            .neighbors
            .of(i)
            .iter()
            .map(|nb| Partner {
                position: ctx.positions[nb.index],
                velocity: ctx.velocities[nb.index],
                separation: r_i + ctx.radius(nb.index) + filter.margin,
                braking: alpha,
                margins: Margins::NONE,
            })
            .collect();
        let mut surfaces = Vec::new();
        let p = ctx.positions[i];
        let range = filter.obstacle_range(r_i, ctx.limits.v_max, &sim);
        ctx.obstacles.for_each_within(&p, range, |_, proximity| {
            surfaces.push(Surface {
                clearance: proximity.clearance,
                outward: proximity.outward,
                separation: r_i + filter.obstacle_margin,
                margins: Margins::NONE,
            });
        });
        let mut info: Vec<Option<(Vector, f64)>> =
            partners.iter().map(|partner| Some((partner.position, partner.separation))).collect();
        info.resize(partners.len() + surfaces.len(), None);
        let mut constraints = Vec::with_capacity(info.len());
        half_spaces(p, ctx.velocities[i], partners, surfaces, &limits, &mut constraints);
        Self { constraints, partners: info }
    }

    /// The largest violation by the command `a` clipped to `a_max`, m/s² (0 inside): how
    /// far the filter would have to move it at least.
    pub fn violation(&self, a: &Vector, a_max: f64) -> f64 {
        violation(&self.constraints, a, a_max)
    }
}

/// The largest violation of `constraints` by the command `a` clipped to `a_max`, m/s²
/// (0 inside).
pub fn violation(constraints: &[HalfSpace], a: &Vector, a_max: f64) -> f64 {
    let a = crate::math::clip_norm(*a, a_max);
    constraints.iter().map(|h| h.violation(&a)).fold(0.0, f64::max)
}
