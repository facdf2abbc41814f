//! The registry of controllers: names → controllers.

use crate::control::apf::ApfParams;
use crate::control::controller::{Apf, Cbf, Controller, FsaApf};
use crate::control::refined::{OptimisedApf, OptimiserParams};
use crate::error::{FsapioError, Result};

/// The names [`controller_by_name`] knows.
pub const CONTROLLER_NAMES: [&str; 7] = ["apf", "fsa-apf", "pso", "pio", "fsa-pso", "fsa-pio", "cbf"];

/// A registered controller with the APF parameters `params` and, for the
/// optimiser-based ones, the optimiser parameters `optimiser` (a scenario's `apf` and
/// `optimiser`).
pub fn controller_by_name(
    name: &str,
    params: ApfParams,
    optimiser: &OptimiserParams,
) -> Result<Box<dyn Controller>> {
    if let Some(optimised) = OptimisedApf::named(name, params, optimiser) {
        return Ok(Box::new(optimised));
    }
    match name {
        "apf" => Ok(Box::new(Apf { params })),
        "fsa-apf" => Ok(Box::new(FsaApf { params })),
        "cbf" => Ok(Box::new(Cbf { apf: Apf { params } })),
        _ => Err(FsapioError::Invalid {
            name: "controller",
            problem: format!(
                "unknown controller {name:?}; the controllers are {}",
                CONTROLLER_NAMES.join(", ")
            ),
        }),
    }
}
