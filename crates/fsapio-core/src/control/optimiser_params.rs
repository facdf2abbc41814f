//! The parameters of the optimiser-based controllers (`optimiser.*`, docs/method.md
//! §4–5): the PIO run on a triggered drone and the look-ahead cost it minimises.
//! The ranges of the scalars are declared with their dotted names in
//! `scenario/parameters/table.rs`.

use crate::control::lookahead::CostKind;
use crate::optimizers::pio::{pio_evaluations, PioParams, PioVariant};
use crate::optimizers::pso::PsoParams;
use crate::optimizers::search_space::Projection;

/// W of the repaired PIO's stall stop in the controllers ([`PioParams::stall_iterations`],
/// with `optimiser.tolerance`; `tolerance = 0` turns both stops off): a flock whose best
/// direction has not moved in W iterations has converged for the controllers' purpose,
/// so the stop saves evaluations without widening the gap to a dense search of the
/// directions (`benchmarks/DESIGN_CHOICES.md`).
pub const STALL_ITERATIONS: usize = 10;

/// The largest population or iteration count accepted (exclusive), as for every count
/// set by name: N_p (1 + N_c1) cost evaluations per triggered drone and step must stay
/// a count a run can finish, and N_p pigeons an allocation that cannot abort.
pub const MAX_OPTIMISER_COUNT: usize = 10_000_000;

/// Parameters of the optimiser-based controllers, with the paper's Table 2 values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimiserParams {
    /// The PIO run on a triggered drone: N_p = `optimiser.population` (paper: 20),
    /// N_c1 = `optimiser.map_compass_iters` (100), N_c2 = `optimiser.landmark_iters`
    /// (80), r = `optimiser.map_compass_factor` (0.02), σ = `optimiser.init_spread`
    /// (fsapio: 0.3), the operators `optimiser.pio` (fsapio: repaired, paper: literal)
    /// and `optimiser.tolerance` (fsapio: 1e-3 on unit directions: a direction within
    /// 1e-3 of u_best moves the predicted position by at most ½ a_max H² · 1e-3 ≈ 5 mm,
    /// far below any distance that matters), with the stall window
    /// [`STALL_ITERATIONS`] and the search on the unit sphere. Its `variant` is the
    /// controller's ([`Self::pio`]); PSO takes its population, spread and evaluation
    /// budget ([`Self::pso`]).
    pub pio: PioParams,
    /// Look-ahead horizon H of the cost, s (fsapio: 1).
    pub horizon: f64,
    /// T_c, s (fsapio: 3, the danger label's horizon): the baselines' conflict trigger
    /// looks this far ahead, and so does the ranked cost's collision term
    /// ([`crate::control::lookahead::LookAhead::collision_term`]).
    pub trigger_horizon: f64,
    /// The look-ahead cost (`optimiser.cost`; fsapio: ranked, paper: score).
    pub cost: CostKind,
    /// w_p, the weight of the progress term of the ranked cost, in [0, 1] (fsapio: 0.5).
    pub progress_weight: f64,
}

impl Default for OptimiserParams {
    fn default() -> Self {
        Self {
            pio: PioParams {
                tolerance: 1e-3,
                stall_iterations: STALL_ITERATIONS,
                projection: Projection::UnitSphere,
                ..PioParams::default()
            },
            horizon: 1.0,
            trigger_horizon: 3.0,
            cost: CostKind::Ranked,
            progress_weight: 0.5,
        }
    }
}

impl OptimiserParams {
    /// PIO parameters of the given variant, searching unit directions.
    pub fn pio(&self, variant: PioVariant) -> PioParams {
        PioParams { variant, ..self.pio }
    }

    /// PSO parameters with (at most) improved PIO's evaluation budget.
    pub fn pso(&self) -> PsoParams {
        let budget = pio_evaluations(&self.pio(PioVariant::Improved));
        let population = self.pio.population.max(1);
        PsoParams {
            population,
            iters: budget.saturating_sub(population) / population,
            init_spread: self.pio.init_spread,
            projection: Projection::UnitSphere,
        }
    }
}
