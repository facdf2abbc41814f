//! A simulation's state as data: what [`Simulation::state`](crate::simulation::engine::Simulation::state) saves and
//! [`Simulation::restore_state`](crate::simulation::engine::Simulation::restore_state) puts back, so that stepping a restored simulation gives
//! bit for bit what stepping the original would have given.
//!
//! # What the future of a run depends on
//! Step k + 1 is a function of the positions, velocities, the step index (time =
//! k Δt, which gives the targets through the guidance), the controller's random stream,
//! the commands set for the next step (and whether they go through the filter) and
//! the body radii. Everything else the engine holds is recomputed from those: the
//! neighbour lists, indicators, scores and zones of the assessment, the filter's
//! partner lists; the controllers keep no state between steps. The snapshot also keeps
//! the accelerations of the last step and the filter's per-drone flags and counters, so
//! that `accelerations()`, `filter_active()` and the filter shares of `metrics()` read
//! the same after a restore.
//!
//! In a world with the effects of docs/method.md §7 the future also depends on the
//! delivered accelerations (the actuator lag's state), the gusts, and the broadcast
//! history the drones' beliefs are read from: the optional `world` field holds them.
//! A state without it (saved by a version before it existed, or from the ideal world)
//! restores them as at the start of a run: delivered accelerations 0, gusts drawn anew,
//! the history extrapolated backwards from the restored state.
//!
//! The run metrics accumulated before the snapshot are *not* in it: a restored
//! simulation's `metrics()` cover the steps from the snapshot's state on (that state
//! is their first observation). Saving the accumulator would tie the format to every
//! metric's internals, for numbers that do not change the trajectory.
//!
//! # Format
//! [`SimulationState::to_json`]: JSON with `format` = [`STATE_FORMAT`]; every float
//! is finite and prints in its shortest round-trip form, which serde_json (with
//! `float_roundtrip`) reads back to the same bits. The random stream is stored as its
//! ChaCha8 seed, stream and word position (the position is a u128, stored as two u64
//! halves).

use crate::error::{FsapioError, Result};
pub use crate::filter::step::FilterState;
use crate::math::Vector;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// The version of the state format; [`SimulationState::from_json`] refuses others.
pub const STATE_FORMAT: u32 = 1;

/// Everything a simulation's future steps depend on (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationState {
    /// [`STATE_FORMAT`].
    pub format: u32,
    /// Steps taken (time = `step_index` · Δt).
    pub step_index: usize,
    /// Positions, m.
    pub positions: Vec<[f64; 3]>,
    /// Velocities, m/s.
    pub velocities: Vec<[f64; 3]>,
    /// The accelerations integrated by the last step, m/s² (before the a_max clip).
    pub accelerations: Vec<[f64; 3]>,
    /// Commands set for the next step, m/s², and whether they go through the filter.
    pub external_accelerations: Option<Vec<[f64; 3]>>,
    /// Whether `external_accelerations` go through the safety filter.
    pub filter_external: bool,
    /// Body radius per drone, m.
    pub radii: Vec<f64>,
    /// The controller's random stream.
    pub rng: RngState,
    /// The safety filter's per-drone flags of its last step and its counters.
    pub filter: FilterState,
    /// The state of the world beyond the ideal one (docs/method.md §7), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<WorldState>,
}

/// One row of the broadcast history: every drone's position (m) and velocity (m/s).
pub type BroadcastRow = (Vec<[f64; 3]>, Vec<[f64; 3]>);

/// The part of a simulation's state that the world of docs/method.md §7 adds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldState {
    /// Every drone's delivered acceleration, m/s² (the actuator lag's state).
    pub delivered: Vec<[f64; 3]>,
    /// Every drone's gust velocity, m/s (empty without wind).
    pub gusts: Vec<[f64; 3]>,
    /// The broadcast history, oldest row first, each row every drone's position (m) and
    /// velocity (m/s) (empty with a perfect radio).
    pub history: Vec<BroadcastRow>,
    /// The step of the newest history row.
    pub history_newest: i64,
}

/// A ChaCha8 stream's position: seed, stream number and word position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RngState {
    /// The 32-byte key.
    pub seed: [u8; 32],
    /// The stream number.
    pub stream: u64,
    /// The word position, low and high 64 bits.
    pub word_pos: [u64; 2],
}

impl RngState {
    /// The state of `rng`.
    pub fn of(rng: &ChaCha8Rng) -> Self {
        let pos = rng.get_word_pos();
        Self { seed: rng.get_seed(), stream: rng.get_stream(), word_pos: [pos as u64, (pos >> 64) as u64] }
    }

    /// The stream at this state: the same numbers from here on as the saved one.
    pub fn to_rng(&self) -> ChaCha8Rng {
        use rand::SeedableRng;
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(u128::from(self.word_pos[0]) | (u128::from(self.word_pos[1]) << 64));
        rng
    }
}

impl SimulationState {
    /// The state as JSON (see the module docs).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a state of plain numbers serialises")
    }

    /// Reads a state written by [`Self::to_json`]; a malformed text or another format
    /// version is an error naming `state`. The values are checked against a
    /// simulation by [`Self::validate`] when restored.
    pub fn from_json(text: &str) -> Result<Self> {
        let state: Self = serde_json::from_str(text).map_err(|e| FsapioError::Invalid {
            name: "state",
            problem: format!("not a simulation state: {e}"),
        })?;
        if state.format != STATE_FORMAT {
            return Err(FsapioError::Invalid {
                name: "state",
                problem: format!("format {} is not the supported format {STATE_FORMAT}", state.format),
            });
        }
        Ok(state)
    }

    /// Checks the state fits a simulation of `n` drones: every per-drone array has n
    /// rows, every number is finite and within [`crate::math::COORDINATE_LIMIT`], the
    /// radii are > 0 and the filter flags are empty or n long.
    pub fn validate(&self, n: usize) -> Result<()> {
        let rows = |name: &'static str, len: usize| {
            if len == n {
                Ok(())
            } else {
                Err(FsapioError::Shape {
                    name,
                    found: format!("({len}, 3)"),
                    expected: format!("({n}, 3), one row per drone of the simulation"),
                })
            }
        };
        let vectors = |name: &'static str, rows_of: &[[f64; 3]]| -> Result<()> {
            rows(name, rows_of.len())?;
            let v: Vec<Vector> = rows_of.iter().map(|r| Vector::new(r[0], r[1], r[2])).collect();
            crate::safety::indicators::require_bounded_vectors(name, &v)
        };
        vectors("state.positions", &self.positions)?;
        vectors("state.velocities", &self.velocities)?;
        vectors("state.accelerations", &self.accelerations)?;
        if let Some(external) = &self.external_accelerations {
            vectors("state.external_accelerations", external)?;
        }
        rows("state.radii", self.radii.len())?;
        for &r in &self.radii {
            crate::error::require_positive("state.radii", r)?;
            crate::error::require_within_limit("state.radii", r)?;
        }
        if !self.filter.flags.is_empty() {
            rows("state.filter.flags", self.filter.flags.len())?;
        }
        if let Some(world) = &self.world {
            vectors("state.world.delivered", &world.delivered)?;
            if !world.gusts.is_empty() {
                vectors("state.world.gusts", &world.gusts)?;
            }
            for (p, v) in &world.history {
                vectors("state.world.history", p)?;
                vectors("state.world.history", v)?;
            }
        }
        Ok(())
    }
}

/// `v` as `[x, y, z]`.
pub(crate) fn row(v: &Vector) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// `[x, y, z]` as a vector.
pub(crate) fn vector(r: &[f64; 3]) -> Vector {
    Vector::new(r[0], r[1], r[2])
}
