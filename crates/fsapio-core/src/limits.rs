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

/// The most steps one flight takes, round(`sim.duration` / `sim.dt`): a run, a
/// calibration flight, an environment's episode (10⁷, e.g. Δt = 10 µs for 100 s; the
/// paper flies 4 000). A time step so small that a flight would take more is refused
/// naming `sim.dt` before anything is allocated or flown; a step count computed in
/// floating point beyond it is never converted to an integer (it would saturate at
/// 2⁶⁴ − 1 and wrap the estimates made from it).
pub const MAX_STEPS: u64 = 10_000_000;

/// The most drone-steps, N · round(`sim.duration` / `sim.dt`), of one calibration
/// flight (10⁸): the danger labels keep about 2 bytes per drone-step (200 MB here), and
/// a flight at 1 µs per drone-step takes minutes. The calibration flies at most
/// `FLIGHT_BUDGET` = 4·10⁶ drone-steps in all, but never less than one whole flight;
/// a scenario whose one flight is beyond this limit is refused before anything flies
/// (pass a frame instead).
pub const MAX_CALIBRATION_DRONE_STEPS: u64 = 100_000_000;

/// The steps of a flight of `duration` s at `dt` s, round(duration/dt): `Err` naming
/// `sim.dt` when that is not finite or beyond [`MAX_STEPS`] (checked in floating point,
/// before any conversion to an integer).
pub fn flight_steps(duration: f64, dt: f64) -> Result<usize> {
    let steps = (duration / dt).round();
    if steps.is_finite() && steps <= MAX_STEPS as f64 {
        return Ok(steps.max(0.0) as usize);
    }
    Err(FsapioError::BeyondLimit {
        name: "sim.dt",
        problem: format!(
            "a flight of sim.duration = {} s at sim.dt = {} s takes round(duration/dt) = {steps:.3e} \
             steps, beyond the limit of {MAX_STEPS} steps per flight; raise sim.dt or shorten sim.duration",
            crate::error::shown(&duration),
            crate::error::shown(&dt),
        ),
    })
}

/// Checks that one calibration flight of `drones` drones and `steps` steps stays within
/// [`MAX_CALIBRATION_DRONE_STEPS`] (in checked arithmetic).
pub fn require_calibration_size(drones: usize, steps: usize) -> Result<()> {
    let drone_steps = (drones as u64).checked_mul(steps as u64);
    if drone_steps.is_some_and(|d| d <= MAX_CALIBRATION_DRONE_STEPS) {
        return Ok(());
    }
    Err(FsapioError::BeyondLimit {
        name: "sim.duration",
        problem: format!(
            "calibrating the frame would fly {drones} drones × {steps} steps = {} drone-steps in \
             one flight, beyond the limit of {MAX_CALIBRATION_DRONE_STEPS} drone-steps of a \
             calibration; pass a frame (safety_model=, e.g. one calibrated on a shorter \
             scenario) or shorten sim.duration",
            drone_steps.map_or_else(|| "more than 2^64".to_string(), |d| d.to_string()),
        ),
    })
}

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

    #[test]
    fn step_counts_are_checked_before_any_conversion() {
        assert_eq!(flight_steps(200.0, 0.05).unwrap(), 4000);
        assert_eq!(flight_steps(MAX_STEPS as f64, 1.0).unwrap(), MAX_STEPS as usize);
        for dt in [1e-300, 5e-324, 1e-5 / 2.0] {
            let err = flight_steps(100.0, dt).unwrap_err().to_string();
            assert!(err.starts_with("sim.dt: a flight of sim.duration = 100 s"), "{err}");
            assert!(err.contains("beyond the limit of 10000000 steps"), "{err}");
        }
        assert!(flight_steps(f64::MAX, 1e-300).is_err());
        assert!(require_calibration_size(10_000, 4_000).is_ok());
        let err = require_calibration_size(10_000, 10_001).unwrap_err().to_string();
        assert!(err.contains("10000 drones × 10001 steps = 100010000 drone-steps"), "{err}");
        assert!(require_calibration_size(usize::MAX, usize::MAX).unwrap_err().to_string().contains("2^64"));
    }
}
