//! What each drone knows of itself and of its neighbours (docs/method.md §7): sensing
//! noise (`[sense]`) and a lossy, late radio (`[comms]`).
//!
//! # The model
//! - **Who is a neighbour** is decided by the true distance: drone j is in i's lists
//!   when it is within the perception radius R (`safety.perception_radius`) of i, as
//!   with perfect information. R is the physical range of the sensors and radios, so a
//!   drone knows *that* a neighbour is there; *what* it knows about it is noisy and late.
//! - **Own state**: drone i's estimate of its own position and velocity is the truth
//!   plus Gaussian noise of standard deviations σ_p = `sense.position_noise` (m) and
//!   σ_v = `sense.velocity_noise` (m/s) per axis, drawn afresh every step.
//! - **Messages**: every drone broadcasts its true state every step; the broadcast of
//!   step s reaches the others d = round(`comms.delay`/Δt) steps later, and each message
//!   (sender, receiver, step) is lost independently with probability `comms.loss`.
//!   Drone i's knowledge of j at step t is j's latest message it received: the
//!   broadcast of s* = max{ s ≤ t − d : message (j → i, s) not lost }, with the
//!   observation noise (σ_p, σ_v per axis, drawn for that message and receiver: the
//!   receiver's tracking error of that report), extrapolated at its (noisy) velocity
//!   over its age τ = (t − s*) Δt:
//!
//!   ```text
//!   ṽ_j = v_j(s*) + ε_v,     p̃_j = p_j(s*) + ε_p + ṽ_j τ
//!   ```
//!
//!   With `comms.delay = 0` and `comms.loss = 0` this is a direct noisy observation of
//!   the current state (τ = 0).
//! - **The history.** Each drone's broadcasts are kept in a ring buffer of the last
//!   H = d + ⌈1 s/Δt⌉ + 1 steps ([`History`]: one row per step, not a copy of the
//!   swarm's lists). A neighbour none of whose messages within the history arrived is
//!   **unseen**: it is left out of the receiver's lists (controller, indicators and safety
//!   filter alike) until a message arrives. With 10% loss that happens with probability
//!   0.1²¹ per pair and step at Δt = 0.05 s. Before the first step the history holds the
//!   initial state extrapolated backwards at the initial velocity (as if the swarm had
//!   been flying that way), so the first messages are not missing.
//! - **Planar flight** (`sim.planar`): altitudes are the drones' assigned flight levels,
//!   known exactly; the noise is horizontal only.
//!
//! Every draw is counter-based ([`crate::world::noise`]): one draw per observation,
//! keyed by the run's seed, the step of the observation (of the message, with a radio),
//! the observer and the observed; its first word decides whether the message is lost,
//! the next ones are the noise. So the result does not depend on threads.

use crate::math::Vector;
use crate::world::noise::{Draw, Stream};

/// Sensing noise (`sense.*`): standard deviations per axis of every observation and of
/// each drone's own state estimate. Default 0: perfect sensing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SenseParams {
    /// σ_p, m (`sense.position_noise`, default 0).
    pub position_noise: f64,
    /// σ_v, m/s (`sense.velocity_noise`, default 0).
    pub velocity_noise: f64,
}

impl SenseParams {
    /// True without noise.
    pub fn is_perfect(&self) -> bool {
        self.position_noise == 0.0 && self.velocity_noise == 0.0
    }
}

/// The radio (`comms.*`): how late and how reliably the neighbours' states arrive.
/// Default 0 and 0: every neighbour's current state, always.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CommsParams {
    /// Delay of every message, s (`comms.delay`, default 0; quantised to whole steps,
    /// round(delay/Δt)).
    pub delay: f64,
    /// Probability that one message is lost, in [0, 1) (`comms.loss`, default 0).
    pub loss: f64,
}

/// How far back the history reaches beyond the delay, s: a neighbour with no message
/// received over this long is unseen (module docs).
pub const HISTORY_SPAN: f64 = 1.0;

impl CommsParams {
    /// True with neither delay nor loss.
    pub fn is_perfect(&self) -> bool {
        self.delay == 0.0 && self.loss == 0.0
    }

    /// d = round(delay/Δt), steps.
    pub fn delay_steps(&self, dt: f64) -> usize {
        (self.delay / dt).round() as usize
    }

    /// H, the steps the history keeps: d + ⌈[`HISTORY_SPAN`]/Δt⌉ + 1.
    pub fn history_steps(&self, dt: f64) -> usize {
        self.delay_steps(dt) + (HISTORY_SPAN / dt).ceil() as usize + 1
    }
}

/// The broadcast history: the last H states of every drone, row `s mod H` holding the
/// broadcast of step s. Steps are signed: before the first step the rows hold the
/// backward extrapolation of the initial state (steps −1, −2, …).
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    steps: usize,
    n: usize,
    /// The newest step held.
    newest: i64,
    positions: Vec<Vector>,
    velocities: Vec<Vector>,
}

impl History {
    /// A history of `steps` rows (H ≥ 1) for the drones at (`positions`, `velocities`)
    /// at step `step`, the rows before it filled with that state extrapolated backwards
    /// at constant velocity, Δt = `dt` per row (module docs).
    pub fn new(steps: usize, step: i64, positions: &[Vector], velocities: &[Vector], dt: f64) -> Self {
        let n = positions.len();
        let steps = steps.max(1);
        let mut history = Self {
            steps,
            n,
            newest: step,
            positions: vec![Vector::zeros(); steps * n],
            velocities: vec![Vector::zeros(); steps * n],
        };
        for back in 0..steps as i64 {
            let row = history.row(step - back);
            for (i, (p, v)) in positions.iter().zip(velocities).enumerate() {
                history.positions[row + i] = p - v * (back as f64 * dt);
                history.velocities[row + i] = *v;
            }
        }
        history
    }

    /// The rows it keeps (H).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The number of drones.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True for a history of no drones.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The newest step held.
    pub fn newest(&self) -> i64 {
        self.newest
    }

    /// The oldest step held.
    pub fn oldest(&self) -> i64 {
        self.newest - self.steps as i64 + 1
    }

    fn row(&self, step: i64) -> usize {
        step.rem_euclid(self.steps as i64) as usize * self.n
    }

    /// Records the broadcast of `step` (the next one after [`Self::newest`]).
    pub fn push(&mut self, step: i64, positions: &[Vector], velocities: &[Vector]) {
        debug_assert_eq!(positions.len(), self.n);
        let row = self.row(step);
        self.positions[row..row + self.n].copy_from_slice(positions);
        self.velocities[row..row + self.n].copy_from_slice(velocities);
        self.newest = step;
    }

    /// Whether the broadcast of `step` is still held.
    pub fn holds(&self, step: i64) -> bool {
        (self.oldest()..=self.newest).contains(&step)
    }

    /// Drone `j`'s broadcast of `step` (which must be held).
    #[inline]
    pub fn at(&self, step: i64, j: usize) -> (Vector, Vector) {
        debug_assert!(self.holds(step));
        let k = self.row(step) + j;
        (self.positions[k], self.velocities[k])
    }

    /// Every row in step order, oldest first: what a saved state holds.
    pub fn rows(&self) -> impl Iterator<Item = (&[Vector], &[Vector])> + '_ {
        (self.oldest()..=self.newest).map(move |s| {
            let row = self.row(s);
            (&self.positions[row..row + self.n], &self.velocities[row..row + self.n])
        })
    }

    /// The history whose [`Self::rows`] are `rows` (oldest first, H of them, each of the
    /// same length) and whose newest step is `newest`.
    pub fn restored(newest: i64, rows: &[(Vec<Vector>, Vec<Vector>)]) -> Self {
        let steps = rows.len().max(1);
        let n = rows.first().map_or(0, |(p, _)| p.len());
        let mut history = Self {
            steps,
            n,
            newest,
            positions: vec![Vector::zeros(); steps * n],
            velocities: vec![Vector::zeros(); steps * n],
        };
        for (k, (p, v)) in rows.iter().enumerate() {
            let row = history.row(history.oldest() + k as i64);
            history.positions[row..row + n].copy_from_slice(p);
            history.velocities[row..row + n].copy_from_slice(v);
        }
        history
    }
}

/// What drone i believes about one drone (itself or a neighbour) at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Belief {
    /// Believed position, m.
    pub position: Vector,
    /// Believed velocity, m/s.
    pub velocity: Vector,
    /// Age of the information, s: 0 for an own estimate or a direct observation,
    /// (t − s*) Δt for a received message.
    pub age: f64,
}

/// The imperfect information of one step: the parameters, the history, and the step.
/// [`Self::own`] and [`Self::observe`] are pure functions of their arguments, the step
/// and the history, so every consumer of the same observation sees the same belief.
#[derive(Debug, Clone, PartialEq)]
pub struct Perception {
    seed: u64,
    sense: SenseParams,
    comms: CommsParams,
    planar: bool,
    dt: f64,
    delay: i64,
    /// The step t the beliefs are of.
    step: i64,
    history: Option<History>,
}

impl Perception {
    /// The perception of a run with world seed `seed` ([`crate::world::noise::world_seed`])
    /// at step `step`, its drones at (`positions`, `velocities`), Δt = `dt`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        seed: u64,
        sense: SenseParams,
        comms: CommsParams,
        planar: bool,
        dt: f64,
        step: i64,
        positions: &[Vector],
        velocities: &[Vector],
    ) -> Self {
        let history = (!comms.is_perfect())
            .then(|| History::new(comms.history_steps(dt), step, positions, velocities, dt));
        Self { seed, sense, comms, planar, dt, delay: comms.delay_steps(dt) as i64, step, history }
    }

    /// True when some drone's information is imperfect.
    pub fn is_imperfect(sense: &SenseParams, comms: &CommsParams) -> bool {
        !(sense.is_perfect() && comms.is_perfect())
    }

    /// The smallest age (s) that a received message exceeds with probability at most
    /// `probability` per pair and step: the delay d Δt plus k Δt, where k + 1 consecutive
    /// losses, loss^{k+1}, are that unlikely (capped at the history's span).
    pub fn age_bound(&self, probability: f64) -> f64 {
        let Some(history) = &self.history else { return 0.0 };
        let loss = self.comms.loss;
        let extra = if loss > 0.0 { (probability.ln() / loss.ln()).ceil().max(1.0) as i64 - 1 } else { 0 };
        let oldest = history.steps() as i64 - 1;
        (self.delay + extra).min(oldest) as f64 * self.dt
    }

    /// The sensing parameters.
    pub fn sense(&self) -> &SenseParams {
        &self.sense
    }

    /// The step the beliefs are of.
    pub fn step(&self) -> i64 {
        self.step
    }

    /// The broadcast history (`None` with a perfect radio).
    pub fn history(&self) -> Option<&History> {
        self.history.as_ref()
    }

    /// Replaces the history (a restored state's).
    pub fn set_history(&mut self, history: History) {
        self.step = history.newest();
        self.history = Some(history);
    }

    /// Moves to step `step`, the drones now at (`positions`, `velocities`): their
    /// broadcast of this step enters the history.
    pub fn advance(&mut self, step: i64, positions: &[Vector], velocities: &[Vector]) {
        self.step = step;
        if let Some(history) = &mut self.history {
            history.push(step, positions, velocities);
        }
    }

    /// The noise (position, velocity) of one observation from `draw` (its key: the
    /// observation's step, observer and observed; module docs), horizontal in planar
    /// flight.
    #[inline]
    fn noise(&self, draw: &mut Draw) -> (Vector, Vector) {
        let SenseParams { position_noise: sp, velocity_noise: sv } = self.sense;
        if sp == 0.0 && sv == 0.0 {
            return (Vector::zeros(), Vector::zeros());
        }
        if self.planar {
            let z: [f64; 4] = std::array::from_fn(|_| draw.normal());
            (Vector::new(z[0], z[1], 0.0) * sp, Vector::new(z[2], z[3], 0.0) * sv)
        } else {
            let z = draw.normals6();
            (Vector::new(z[0], z[1], z[2]) * sp, Vector::new(z[3], z[4], z[5]) * sv)
        }
    }

    /// The draw of the observation of `observed` by `observer` at `step`: its first word
    /// decides whether that message is lost ([`Self::lost`]), the next ones are its noise.
    #[inline]
    fn draw(&self, step: i64, observer: usize, observed: usize) -> Draw {
        Draw::new(self.seed, Stream::Observation, step as u64, observer as u64, observed as u64)
    }

    /// Drone `i`'s estimate of its own state, now at (`position`, `velocity`).
    #[inline]
    pub fn own(&self, i: usize, position: Vector, velocity: Vector) -> Belief {
        let mut draw = self.draw(self.step, i, i);
        draw.word();
        let (ep, ev) = self.noise(&mut draw);
        Belief { position: position + ep, velocity: velocity + ev, age: 0.0 }
    }

    /// Whether the message of `step` from `sender` to `receiver` is lost: the first word
    /// of its draw, as a uniform in [0, 1), below `comms.loss`.
    pub fn lost(&self, step: i64, sender: usize, receiver: usize) -> bool {
        self.comms.loss > 0.0 && self.draw(step, receiver, sender).uniform() < self.comms.loss
    }

    /// What drone `i` believes about neighbour `j`, whose true state now is
    /// (`position`, `velocity`) (used without a history); `None` when no message of j
    /// within the history reached i (unseen, module docs).
    #[inline]
    pub fn observe(&self, i: usize, j: usize, position: Vector, velocity: Vector) -> Option<Belief> {
        let Some(history) = &self.history else {
            let mut draw = self.draw(self.step, i, j);
            draw.word();
            let (ep, ev) = self.noise(&mut draw);
            return Some(Belief { position: position + ep, velocity: velocity + ev, age: 0.0 });
        };
        let oldest = history.oldest();
        let loss = self.comms.loss;
        let mut s = self.step - self.delay;
        loop {
            if s < oldest {
                return None;
            }
            let mut draw = self.draw(s, i, j);
            let fate = draw.uniform();
            if !(loss > 0.0 && fate < loss) {
                let (p, v) = history.at(s, j);
                let (ep, ev) = self.noise(&mut draw);
                let age = (self.step - s) as f64 * self.dt;
                let velocity = v + ev;
                return Some(Belief { position: p + ep + velocity * age, velocity, age });
            }
            s -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_perfect_radio_with_noise_observes_the_current_state() {
        let sense = SenseParams { position_noise: 0.5, velocity_noise: 0.2 };
        let p = [Vector::new(0.0, 0.0, 10.0), Vector::new(5.0, 0.0, 10.0)];
        let v = [Vector::x(), -Vector::x()];
        let perception = Perception::new(3, sense, CommsParams::default(), true, 0.05, 0, &p, &v);
        let b = perception.observe(0, 1, p[1], v[1]).unwrap();
        assert_eq!(b.age, 0.0);
        assert_eq!(b.position.z, 10.0, "planar: altitudes are known");
        assert!((b.position - p[1]).norm() > 0.0);
        assert_eq!(perception.observe(0, 1, p[1], v[1]), Some(b), "reproducible");
        assert_ne!(perception.own(1, p[1], v[1]).position, b.position, "own and observed noise differ");
    }

    #[test]
    fn a_late_radio_extrapolates_the_delayed_broadcast() {
        let comms = CommsParams { delay: 0.2, loss: 0.0 };
        let (p0, v0) = ([Vector::zeros(), Vector::new(100.0, 0.0, 0.0)], [Vector::x(), -Vector::x()]);
        let mut perception = Perception::new(1, SenseParams::default(), comms, false, 0.05, 0, &p0, &v0);
        // The initial state's backward extrapolation: the first belief is exact.
        let b = perception.observe(0, 1, p0[1], v0[1]).unwrap();
        assert!((b.position - p0[1]).norm() < 1e-12 && (b.age - 0.2).abs() < 1e-12);
        // Drone 1 turns around at step 1: drone 0 learns it 4 steps later.
        let turned = [Vector::zeros(), Vector::new(99.95, 0.0, 0.0)];
        let back = [Vector::x(), Vector::x()];
        perception.advance(1, &turned, &back);
        for step in 2..=4 {
            perception.advance(step, &turned, &back);
            let b = perception.observe(0, 1, turned[1], back[1]).unwrap();
            assert_eq!(b.velocity, -Vector::x(), "step {step}: still the old velocity");
        }
        perception.advance(5, &turned, &back);
        assert_eq!(perception.observe(0, 1, turned[1], back[1]).unwrap().velocity, Vector::x());
    }

    #[test]
    fn a_radio_that_loses_everything_leaves_its_neighbours_unseen() {
        let comms = CommsParams { delay: 0.0, loss: 1.0 - 1e-12 };
        let p = [Vector::zeros(), Vector::x()];
        let perception = Perception::new(1, SenseParams::default(), comms, false, 0.05, 100, &p, &p);
        assert_eq!(perception.observe(0, 1, p[1], p[1]), None);
    }

    #[test]
    fn a_restored_history_reads_as_the_saved_one() {
        let p: Vec<Vector> = (0..3).map(|i| Vector::new(i as f64, 0.0, 0.0)).collect();
        let mut history = History::new(5, 0, &p, &p, 0.1);
        for step in 1..8i64 {
            let q: Vec<Vector> = p.iter().map(|x| x * step as f64).collect();
            history.push(step, &q, &p);
        }
        let rows: Vec<(Vec<Vector>, Vec<Vector>)> =
            history.rows().map(|(p, v)| (p.to_vec(), v.to_vec())).collect();
        assert_eq!(History::restored(history.newest(), &rows), history);
    }
}
