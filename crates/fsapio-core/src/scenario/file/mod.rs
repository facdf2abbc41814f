//! Scenario files: a [`Scenario`](crate::scenario::Scenario) written as TOML and read back, every field checked.
//!
//! The format (documented for users in `docs/scenario-format.md`; lengths in m, speeds
//! in m/s, times in s):
//!
//! ```toml
//! format = 1                  # optional; the only version so far
//! name = "mine"               # default "custom"
//!
//! [sim]                       # any parameter of a file section (`sim.*`,
//! duration = 250.0            # `safety.*`, …: `crate::scenario::parameters`) by
//! [safety]                    # its last part; the others keep the paper's values
//! theta2 = 0.75
//! [apf]                       # a named choice is a string
//! field = "paper"
//! [optimiser]                 # a named choice is a string
//! cost = "score"
//!
//! [[drones]]                  # explicit drones, indexed 0, 1, … in file order
//! position = [0.0, 0.0, 60.0]
//! velocity = [10.0, 0.0, 0.0] # default [0, 0, 0]
//! goal = [2000.0, 0.0, 60.0]  # a drone of its own: its carrot flies position → goal
//! cruise_speed = 10.0         # with `goal` only (default 10)
//! radius = 3.0                # body radius, m (default `metrics.body_radius`)
//! cooperative = false         # flies its route and avoids no one (default true)
//!
//! [[formations]]              # a virtual leader flying start → goal with slots
//! start = [0.0, 100.0, 60.0]
//! goal = [2000.0, 100.0, 60.0]
//! cruise_speed = 10.0         # default 10
//! slots = [[0.0, 0.0, 0.0], [-30.0, 30.0, 0.0]]   # leader frame: x forward, y left
//! members = [1, 2]            # drone indices; without `members` the formation
//!                             # creates its drones at the slots, flying at cruise speed
//! # radii = [3.0, 2.0]        # without `members`: its drones' body radii, one per
//!                             # slot (a member's radius is its [[drones]] `radius`)
//! # cooperative = [true, false]  # without `members`: one flag per slot (default true)
//!
//! [[obstacles]]               # vertical cylinders standing on z = 0
//! center = [900.0, 10.0]
//! radius = 40.0
//! height = 200.0
//! ```
//!
//! Groups are built in this order: the formations in file order, then one group per
//! drone with a `goal`, in drone order. Drones a formation creates come after the
//! explicit ones, formation by formation. [`Scenario::to_toml`](crate::scenario::Scenario::to_toml) writes every field
//! (floats shortest-round-trip, so [`Scenario::from_toml`](crate::scenario::Scenario::from_toml) gives back an equal
//! scenario, bit for bit; a drone's `radius` only when it has one of its own and its
//! `cooperative = false` only when it does not cooperate, so a scenario without radii or
//! non-cooperative drones writes the file it always did) and falls back to formations only when the scenario's group
//! order cannot be expressed with per-drone goals.
//!
//! Reading goes in three steps: `read` parses the text into typed entries (the
//! parameter sections through the parameters' declarations, `sections`; the rest by
//! serde derive; unknown keys refused, each value's type and finiteness checked), `build`
//! makes the scenario from them, and the validation here runs the parameter structs'
//! own checks ([`Scenario::validate_parameters`](crate::scenario::Scenario::validate_parameters)), then the geometry (two drones i, j
//! closer than r_i + r_j at the start, or a drone whose clearance from a cylinder is
//! at most its r_i; r the body radii, [`Scenario::radii`](crate::scenario::Scenario::radii)), then the rest of
//! [`Scenario::validate`](crate::scenario::Scenario::validate). Every error names the key as a dotted path with 0-based
//! indices (`drones[2].position`, `formations[0].members[3]`, `safety.theta1`).

mod build;
mod format;
mod load;
mod read;
mod sections;
mod value;
mod write;

pub use format::{ScenarioFileError, SCENARIO_FORMAT_VERSION};
