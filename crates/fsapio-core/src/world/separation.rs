//! The distances a scenario holds its drones to and counts them by (the `metrics.*`
//! parameters, m): the drones' body radius, the two separation standards and the
//! arrival tolerance.
//!
//! They live in the world because everything above reads them: the controllers steer
//! by them (the passing field keeps `conflict_distance` and `obstacle_conflict_distance`,
//! the optimisers' trigger and look-ahead test against them), the run metrics count
//! collisions and conflicts with them (docs/method.md §6), the frame's danger label is
//! "in conflict within T_c" (§2a), and the safety filter's default margins are chosen
//! to match them (§4b).

/// The separation settings (defaults documented in [`Default`]); the dotted parameter
/// names are `metrics.body_radius`, `metrics.conflict_distance`,
/// `metrics.obstacle_conflict_distance` and `metrics.arrival_tolerance`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Separation {
    /// The default drone body radius r_body (default 1 m), for every drone without a
    /// radius of its own (the scenario's `radii`): collisions at
    /// r_i + r_j (drone–drone) and r_i (obstacle).
    pub body_radius: f64,
    /// Drone–drone conflict distance (default 15 m): a separation standard between
    /// centres, the same for every pair whatever the drones' sizes (not a body size).
    pub conflict_distance: f64,
    /// Drone–obstacle conflict clearance (default 10 m): a separation standard from the
    /// surface, the same for every drone whatever its size.
    pub obstacle_conflict_distance: f64,
    /// Arrival tolerance (default 10 m): a drone this close to its final target has
    /// arrived.
    pub arrival_tolerance: f64,
}

impl Default for Separation {
    fn default() -> Self {
        Self {
            body_radius: 1.0,
            conflict_distance: 15.0,
            obstacle_conflict_distance: 10.0,
            arrival_tolerance: 10.0,
        }
    }
}
