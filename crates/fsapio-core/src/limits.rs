//! The stated limits of the counts a user gives, checked before anything is allocated.
//!
//! A count sizes memory: a scenario of N drones holds a few hundred bytes per drone in
//! the simulator (state, targets, neighbour lists, indicator rows) before its first
//! step; an optimiser keeps `population × dimension` floats and one history entry per
//! iteration. Beyond these limits the request is refused with
//! [`FsapioError::TooMany`] naming the argument (in Python a `TooLargeError`, a
//! `ValueError`), instead of an allocation that aborts the process. The limits are a
//! hundred times the largest runs fsapio is benchmarked at (10 000 drones, the
//! defaults' few thousand evaluations), so they refuse only what no machine could fly.
//! Recordings are sized by a byte budget instead (`simulation/recording.rs`).

use crate::error::{FsapioError, Result};

/// The largest seed: seeds are `u64` everywhere.
pub const MAX_SEED: u64 = u64::MAX;
/// The most drones a built-in scenario is built with.
pub const MAX_DRONES: usize = 1_000_000;
/// The most obstacles a built-in scenario is built with.
pub const MAX_OBSTACLES: usize = 1_000_000;
/// The most iterations of an optimiser phase (one history entry, 8 bytes, each).
pub const MAX_ITERATIONS: usize = 10_000_000;
/// The most individuals (pigeons, particles) of an optimiser.
pub const MAX_POPULATION: usize = 1_000_000;
/// The most floats an optimiser's swarm holds, `population × dimension` (800 MB).
pub const MAX_SWARM_FLOATS: usize = 100_000_000;

/// The most entries (Σᵢ |Nᵢ|, drone–neighbour pairs) the neighbour lists of one
/// snapshot may hold: about 1.8 GB at the build's peak ([`NEIGHBOR_ENTRY_BYTES`]
/// each). A swarm denser than that (20 000 drones within R of one another: 4·10⁸) is
/// refused before its lists are built (`world/neighbors.rs`); fsapio's largest
/// benchmarked swarms hold a few million. Capping the lists
/// (`safety.max_neighbors` = k: at most N·k entries) keeps any swarm under it.
pub const MAX_NEIGHBOR_ENTRIES: usize = 50_000_000;
/// Bytes one neighbour entry takes at the build's peak: the candidate (16), the
/// stored neighbour (16) and its slot (4).
pub const NEIGHBOR_ENTRY_BYTES: u64 = 36;

/// The refusal of neighbour lists beyond [`MAX_NEIGHBOR_ENTRIES`]: `drones` drones
/// whose lists within `radius` (m, the parameter `radius_name`) would hold `entries`
/// entries, [`NEIGHBOR_ENTRY_BYTES`] each; `advice` says what to set instead.
pub fn too_many_neighbors(
    radius_name: &'static str,
    drones: usize,
    radius: f64,
    entries: u64,
    advice: &'static str,
) -> FsapioError {
    FsapioError::TooManyNeighbors {
        name: "positions",
        radius_name,
        drones: drones as u64,
        radius,
        entries,
        megabytes: entries.saturating_mul(NEIGHBOR_ENTRY_BYTES) / 1_000_000,
        limit: MAX_NEIGHBOR_ENTRIES as u64,
        advice,
    }
}

/// `Err(TooMany)` when `value` exceeds `limit`; `what` says what is counted.
pub fn require_count(name: &'static str, value: usize, limit: usize, what: &'static str) -> Result<()> {
    if value <= limit {
        Ok(())
    } else {
        Err(FsapioError::TooMany { name, value: value as u64, limit: limit as u64, what })
    }
}

/// Checks an optimiser's population, iterations and swarm size against the limits.
pub fn require_optimiser_size(
    population: usize,
    dimension: usize,
    iterations: &[(&'static str, usize)],
) -> Result<()> {
    require_count("population", population, MAX_POPULATION, "individuals")?;
    for &(name, value) in iterations {
        require_count(name, value, MAX_ITERATIONS, "iterations (one history entry each)")?;
    }
    let floats = population.saturating_mul(dimension);
    require_count("population", floats, MAX_SWARM_FLOATS, "floats in the swarm (population × len(x0))")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_at_the_limit_pass_and_beyond_are_named() {
        assert!(require_count("n", MAX_DRONES, MAX_DRONES, "drones").is_ok());
        let err = require_count("n", MAX_DRONES + 1, MAX_DRONES, "drones").unwrap_err().to_string();
        assert_eq!(err, "n = 1000001 is beyond the limit of 1000000 drones");
        let err = require_optimiser_size(20, 3, &[("landmark_iters", usize::MAX)]).unwrap_err();
        assert!(err.to_string().starts_with("landmark_iters = "), "{err}");
        assert!(require_optimiser_size(1_000_000, 101, &[]).is_err());
    }
}
