//! What a run records, how often, and how much memory that takes.
//!
//! A run records every `every`-th step, the initial state included: steps 0, k, 2k, …
//! up to the last step of the duration, i.e. `⌊steps/k⌋ + 1` snapshots. `times` is
//! always recorded; each of the five per-drone arrays can be left out
//! ([`RecordedArrays`]), so a 100 000-drone run can keep positions only.
//!
//! # The memory budget
//! [`RecordOptions::estimate_bytes`] is the exact size of the recorded buffers: the
//! simulator reserves them to that size before the first step (no growth, no
//! over-allocation) and the Python binding hands them to numpy without a copy. A
//! snapshot costs `8 + N (24 p + 24 v + 8 s + 1 z + 8 M)` bytes for the arrays kept
//! (M = 8 indicator columns, 10 with obstacles). [`RecordOptions::check_budget`] fails
//! with the estimate and the budget when it exceeds `max_bytes`, before anything is
//! allocated; [`DEFAULT_MAX_RECORDING_BYTES`] is 2 GiB.

use crate::error::{FsapioError, Result};
use crate::math::Vector;
use crate::safety::assessment::Assessment;

/// The default recording budget: 2 GiB.
pub const DEFAULT_MAX_RECORDING_BYTES: u64 = 2 << 30;

/// The per-drone arrays a run records (times are always recorded).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordedArrays {
    /// Positions (T, N, 3).
    pub positions: bool,
    /// Velocities (T, N, 3).
    pub velocities: bool,
    /// Scores (T, N).
    pub scores: bool,
    /// Zone codes (T, N).
    pub zones: bool,
    /// Indicator rows (T, N, M).
    pub indicators: bool,
}

impl Default for RecordedArrays {
    fn default() -> Self {
        Self::ALL
    }
}

impl RecordedArrays {
    /// Every array.
    pub const ALL: Self =
        Self { positions: true, velocities: true, scores: true, zones: true, indicators: true };
    /// No per-drone array (times and metrics only).
    pub const NONE: Self =
        Self { positions: false, velocities: false, scores: false, zones: false, indicators: false };
    /// The array names, in this order: positions, velocities, scores, zones, indicators.
    pub const NAMES: [&'static str; 5] = ["positions", "velocities", "scores", "zones", "indicators"];

    /// The arrays named (each one of [`Self::NAMES`]).
    pub fn from_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<Self> {
        let mut out = Self::NONE;
        for name in names {
            match name {
                "positions" => out.positions = true,
                "velocities" => out.velocities = true,
                "scores" => out.scores = true,
                "zones" => out.zones = true,
                "indicators" => out.indicators = true,
                _ => {
                    return Err(FsapioError::Invalid {
                        name: "record",
                        problem: format!("unknown array {name:?}; the arrays are {}", Self::NAMES.join(", ")),
                    })
                }
            }
        }
        Ok(out)
    }

    /// Bytes of one snapshot of N drones with M indicator columns, times included.
    pub fn snapshot_bytes(&self, n: usize, m: usize) -> u64 {
        let per_drone = 24 * u64::from(self.positions)
            + 24 * u64::from(self.velocities)
            + 8 * u64::from(self.scores)
            + u64::from(self.zones)
            + 8 * m as u64 * u64::from(self.indicators);
        8 + n as u64 * per_drone
    }
}

/// How a run records: every `every`-th step (≥ 1), which arrays, within which budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordOptions {
    /// Record every this many steps (≥ 1; 0 is read as 1).
    pub every: usize,
    /// The arrays kept.
    pub arrays: RecordedArrays,
    /// Largest recording allowed, bytes.
    pub max_bytes: u64,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self { every: 1, arrays: RecordedArrays::ALL, max_bytes: DEFAULT_MAX_RECORDING_BYTES }
    }
}

impl RecordOptions {
    /// Only the initial time (no array, every [`usize::MAX`]-th step, no budget): for
    /// runs whose metrics are all that is kept.
    pub const NOTHING: Self = Self { every: usize::MAX, arrays: RecordedArrays::NONE, max_bytes: u64::MAX };

    /// Every `every`-th step, all arrays, the default budget.
    pub fn every(every: usize) -> Self {
        Self { every, ..Self::default() }
    }

    /// Number of snapshots of a run of `steps` steps: `⌊steps/every⌋ + 1`.
    pub fn snapshots(&self, steps: usize) -> usize {
        (steps / self.every.max(1)).saturating_add(1)
    }

    /// The exact size of the recording of a run of `steps` steps, N drones, M columns.
    pub fn estimate_bytes(&self, steps: usize, n: usize, m: usize) -> u64 {
        (self.snapshots(steps) as u64).saturating_mul(self.arrays.snapshot_bytes(n, m))
    }

    /// Fails when [`Self::estimate_bytes`] exceeds the budget.
    pub fn check_budget(&self, steps: usize, n: usize, m: usize) -> Result<()> {
        let estimate = self.estimate_bytes(steps, n, m);
        if estimate > self.max_bytes {
            return Err(FsapioError::Invalid {
                name: "max_recording_bytes",
                problem: format!(
                    "the recording would take {estimate} bytes ({}: {} snapshots of {n} drones) \
                     but the budget is {} bytes ({}); record fewer arrays, raise record_every, \
                     or raise max_recording_bytes",
                    human(estimate),
                    self.snapshots(steps),
                    self.max_bytes,
                    human(self.max_bytes)
                ),
            });
        }
        Ok(())
    }
}

/// "1.5 GiB" for a byte count.
fn human(bytes: u64) -> String {
    let mut value = bytes as f64;
    for unit in ["B", "KiB", "MiB", "GiB"] {
        if value < 1024.0 {
            return format!("{value:.1} {unit}");
        }
        value /= 1024.0;
    }
    format!("{value:.1} TiB")
}

/// What a run recorded (every `every`-th step, the initial state included). An array
/// not recorded is empty.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// Times, s (T).
    pub times: Vec<f64>,
    /// Positions, row-major (T, N, 3), m.
    pub positions: Vec<f64>,
    /// Velocities, row-major (T, N, 3), m/s.
    pub velocities: Vec<f64>,
    /// Scores (T, N).
    pub scores: Vec<f64>,
    /// Zone codes (T, N).
    pub zones: Vec<i8>,
    /// Indicator rows (T, N, M).
    pub indicators: Vec<f64>,
    /// M, the number of indicator columns.
    pub n_indicators: usize,
    /// The arrays recorded.
    pub arrays: RecordedArrays,
}

impl Recording {
    /// Appends one snapshot: the time, and of the arrays [`Self::arrays`] keeps the
    /// positions and velocities given and the assessment's scores, zones and indicator
    /// rows. The one place a snapshot is written, for simulated and evaluated runs.
    pub fn push(&mut self, time: f64, positions: &[Vector], velocities: &[Vector], assessment: &Assessment) {
        let arrays = self.arrays;
        self.times.push(time);
        if arrays.positions {
            self.positions.extend(positions.iter().flat_map(|p| [p.x, p.y, p.z]));
        }
        if arrays.velocities {
            self.velocities.extend(velocities.iter().flat_map(|v| [v.x, v.y, v.z]));
        }
        if arrays.scores {
            self.scores.extend_from_slice(&assessment.scores);
        }
        if arrays.zones {
            self.zones.extend(assessment.zones.iter().map(|z| z.code()));
        }
        if arrays.indicators {
            self.indicators.extend_from_slice(&assessment.rows);
        }
    }

    /// An empty recording with room for `snapshots` snapshots of N drones, M columns
    /// (exactly [`RecordOptions::estimate_bytes`]), reserved with `try_reserve_exact`:
    /// memory the system refuses (or a size that overflows) is
    /// [`FsapioError::Allocation`] naming `max_recording_bytes`, not an abort.
    pub fn try_with_capacity(arrays: RecordedArrays, snapshots: usize, n: usize, m: usize) -> Result<Self> {
        let mut recording = Self { n_indicators: m, arrays, ..Self::default() };
        let bytes = RecordOptions { every: 1, arrays, max_bytes: u64::MAX }.estimate_bytes(
            snapshots.saturating_sub(1),
            n,
            m,
        );
        let fail = || FsapioError::Allocation { name: "max_recording_bytes", bytes, what: "the recording" };
        let room = |keep: bool, per_drone: usize| {
            if keep {
                snapshots.checked_mul(n).and_then(|x| x.checked_mul(per_drone)).ok_or_else(fail)
            } else {
                Ok(0)
            }
        };
        let (p, v, s, z, i) = (
            room(arrays.positions, 3)?,
            room(arrays.velocities, 3)?,
            room(arrays.scores, 1)?,
            room(arrays.zones, 1)?,
            room(arrays.indicators, m)?,
        );
        recording.times.try_reserve_exact(snapshots).map_err(|_| fail())?;
        recording.positions.try_reserve_exact(p).map_err(|_| fail())?;
        recording.velocities.try_reserve_exact(v).map_err(|_| fail())?;
        recording.scores.try_reserve_exact(s).map_err(|_| fail())?;
        recording.zones.try_reserve_exact(z).map_err(|_| fail())?;
        recording.indicators.try_reserve_exact(i).map_err(|_| fail())?;
        Ok(recording)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_is_the_reserved_capacity() {
        let arrays = RecordedArrays { velocities: false, ..RecordedArrays::ALL };
        let options = RecordOptions { every: 3, arrays, max_bytes: u64::MAX };
        let (steps, n, m) = (100, 7, 10);
        let rec = Recording::try_with_capacity(arrays, options.snapshots(steps), n, m).unwrap();
        let bytes = 8
            * (rec.times.capacity()
                + rec.positions.capacity()
                + rec.velocities.capacity()
                + rec.scores.capacity()
                + rec.indicators.capacity())
            + rec.zones.capacity();
        assert_eq!(options.snapshots(steps), 34);
        assert_eq!(bytes as u64, options.estimate_bytes(steps, n, m));
    }

    #[test]
    fn the_budget_error_states_estimate_and_budget() {
        let options = RecordOptions { max_bytes: 1000, ..RecordOptions::default() };
        let message = options.check_budget(10, 100, 8).unwrap_err().to_string();
        // 11 snapshots of 8 + 100 (24 + 24 + 8 + 1 + 64) bytes.
        assert!(message.contains("would take 133188 bytes"), "{message}");
        assert!(message.contains("budget is 1000 bytes"), "{message}");
        assert!(options.check_budget(0, 1, 8).is_ok());
    }

    #[test]
    fn a_recording_too_large_for_memory_is_an_error_not_an_abort() {
        let err = Recording::try_with_capacity(RecordedArrays::ALL, usize::MAX / 2, 1000, 8).unwrap_err();
        assert!(matches!(err, FsapioError::Allocation { name: "max_recording_bytes", .. }), "{err}");
        let err = Recording::try_with_capacity(RecordedArrays::ALL, 1 << 40, 1, 8).unwrap_err();
        assert!(err.to_string().contains("cannot allocate"), "{err}");
    }

    #[test]
    fn unknown_array_names_are_rejected() {
        assert!(RecordedArrays::from_names(["positions", "bogus"]).is_err());
        assert_eq!(RecordedArrays::from_names(RecordedArrays::NAMES).unwrap(), RecordedArrays::ALL);
    }
}
