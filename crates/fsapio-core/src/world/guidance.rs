//! Where each drone is told to be: formation slots around virtual leaders.
//!
//! Drones belong to groups. A group's virtual leader flies in a straight line from
//! `start` to `goal` at `cruise_speed` (m/s) and stops there; its heading ψ is the
//! direction of travel. Member i's target is its slot
//! `x_g,i(t) = p_L(t) + Rot_z(ψ) δ_i`, with δ_i given in the leader's frame
//! (x forward, y left, z up), and the target moves with the leader's velocity.
//!
//! A scenario without a formation gives each drone a group of its own with δ = 0, so
//! the target is a carrot moving from the drone's start to its goal at cruise speed:
//! one mechanism serves both cases. The leader does not wait for its members
//! (documented choice: its motion is a function of time only, so every controller
//! is chased by the same reference).

use crate::math::Vector;
use nalgebra::Rotation3;

/// One group: a virtual leader and the slots of its members.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Leader start, m.
    pub start: Vector,
    /// Leader goal, m.
    pub goal: Vector,
    /// Leader speed, m/s (> 0).
    pub cruise_speed: f64,
    /// Member drone indices.
    pub members: Vec<usize>,
    /// Slot offsets δ in the leader's frame (x forward, y left, z up), one per member, m.
    pub slots: Vec<Vector>,
}

impl Group {
    fn direction(&self) -> Vector {
        let route = self.goal - self.start;
        let length = route.norm();
        if length > 0.0 {
            route / length
        } else {
            Vector::x()
        }
    }

    /// Rotation from the leader frame to the world (about z by the heading ψ).
    pub fn rotation(&self) -> Rotation3<f64> {
        let d = self.direction();
        let heading = if d.x == 0.0 && d.y == 0.0 { 0.0 } else { d.y.atan2(d.x) };
        Rotation3::from_axis_angle(&Vector::z_axis(), heading)
    }

    /// Leader position and velocity at time t, s.
    pub fn leader_at(&self, time: f64) -> (Vector, Vector) {
        let length = (self.goal - self.start).norm();
        let travelled = self.cruise_speed * time.max(0.0);
        if travelled >= length {
            (self.goal, Vector::zeros())
        } else {
            let d = self.direction();
            (self.start + d * travelled, d * self.cruise_speed)
        }
    }

    /// Time at which the leader reaches its goal, s.
    pub fn leader_arrival_time(&self) -> f64 {
        (self.goal - self.start).norm() / self.cruise_speed
    }
}

/// All groups, and for every drone its target at any time.
#[derive(Debug, Clone, PartialEq)]
pub struct Guidance {
    groups: Vec<Group>,
    /// Each group's [`Group::rotation`], computed once: it is constant, and an atan2
    /// plus a sine and cosine per group and step showed in the profile of a 100 000-drone
    /// swarm of single-drone groups.
    rotations: Vec<Rotation3<f64>>,
}

impl Guidance {
    /// The groups; every drone must be a member of exactly one (checked by the scenario).
    pub fn new(groups: Vec<Group>) -> Self {
        let rotations = groups.iter().map(Group::rotation).collect();
        Self { groups, rotations }
    }

    /// The groups.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// Writes every drone's target position and velocity at time t.
    pub fn targets_at(&self, time: f64, targets: &mut [Vector], velocities: &mut [Vector]) {
        for (group, rotation) in self.groups.iter().zip(&self.rotations) {
            let (leader, leader_velocity) = group.leader_at(time);
            for (&i, slot) in group.members.iter().zip(&group.slots) {
                targets[i] = leader + rotation * slot;
                velocities[i] = leader_velocity;
            }
        }
    }

    /// The targets once every leader has arrived.
    pub fn final_targets(&self, n: usize) -> Vec<Vector> {
        let mut targets = vec![Vector::zeros(); n];
        let mut velocities = vec![Vector::zeros(); n];
        self.targets_at(f64::INFINITY, &mut targets, &mut velocities);
        targets
    }
}
