//! What the drones perceive (docs/method.md §7): the broadcast history and delay against
//! a plain reference written from the definition, the noise reproducible by seed and
//! independent of the number of threads.

use fsapio_core::control::registry::controller_by_name;
use fsapio_core::scenario::Scenario;
use fsapio_core::simulation::engine::Simulation;
use fsapio_core::simulation::frame::calibrate::snapshot_frame;
use fsapio_core::world::noise::{Draw, Stream};
use fsapio_core::world::perception::{Belief, CommsParams, Perception, SenseParams};
use fsapio_core::Vector;
use proptest::prelude::*;

/// The reference: every broadcast ever made kept in full (no ring), the latest message
/// that reached the receiver found by scanning from t − d back to the oldest step the
/// history keeps, the noise and the loss drawn from their definitions.
struct Reference {
    seed: u64,
    sense: SenseParams,
    comms: CommsParams,
    dt: f64,
    /// `broadcasts[s + offset]`: every drone's (p, v) at step s, s from −H + 1 on.
    broadcasts: Vec<Vec<(Vector, Vector)>>,
    offset: i64,
}

impl Reference {
    fn new(seed: u64, sense: SenseParams, comms: CommsParams, dt: f64, p: &[Vector], v: &[Vector]) -> Self {
        let h = comms.history_steps(dt) as i64;
        // Before step 0: the initial state extrapolated backwards at constant velocity.
        let broadcasts = (0..h)
            .rev()
            .map(|back| p.iter().zip(v).map(|(p, v)| (p - v * (back as f64 * dt), *v)).collect())
            .collect();
        Self { seed, sense, comms, dt, broadcasts, offset: h - 1 }
    }

    fn push(&mut self, p: &[Vector], v: &[Vector]) {
        self.broadcasts.push(p.iter().zip(v).map(|(p, v)| (*p, *v)).collect());
    }

    fn now(&self) -> i64 {
        self.broadcasts.len() as i64 - 1 - self.offset
    }

    fn observe(&self, i: usize, j: usize) -> Option<Belief> {
        let t = self.now();
        let d = (self.comms.delay / self.dt).round() as i64;
        let h = self.comms.history_steps(self.dt) as i64;
        for s in (t - h + 1..=t - d).rev() {
            // One draw per message: its first word decides the loss, the rest the noise.
            let mut draw = Draw::new(self.seed, Stream::Observation, s as u64, i as u64, j as u64);
            if draw.uniform() < self.comms.loss {
                continue;
            }
            let (p, v) = self.broadcasts[(s + self.offset) as usize][j];
            let z = draw.normals6();
            let (sp, sv) = (self.sense.position_noise, self.sense.velocity_noise);
            let (ep, ev) = if sp == 0.0 && sv == 0.0 {
                (Vector::zeros(), Vector::zeros())
            } else {
                (Vector::new(z[0], z[1], z[2]) * sp, Vector::new(z[3], z[4], z[5]) * sv)
            };
            let age = (t - s) as f64 * self.dt;
            let velocity = v + ev;
            return Some(Belief { position: p + ep + velocity * age, velocity, age });
        }
        None
    }
}

fn close(a: &Option<Belief>, b: &Option<Belief>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            (a.position - b.position).norm() <= 1e-9 * (1.0 + b.position.norm())
                && (a.velocity - b.velocity).norm() <= 1e-12 * (1.0 + b.velocity.norm())
                && (a.age - b.age).abs() <= 1e-12
        }
        _ => false,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random delays, losses, noise and trajectories: every drone's belief about every
    /// other, at every step, is the reference's.
    #[test]
    fn the_history_gives_the_reference_s_beliefs(
        seed in 0u64..1000,
        delay_steps in 0usize..6,
        loss in prop_oneof![Just(0.0), 0.0f64..0.95],
        noise in prop_oneof![Just(0.0), 0.01f64..2.0],
        dt in prop_oneof![Just(0.05), Just(0.1), Just(0.2)],
        steps in 1usize..40,
        moves in proptest::collection::vec(-5.0f64..5.0, 3 * 4 * 40),
    ) {
        let n = 4;
        let comms = CommsParams { delay: delay_steps as f64 * dt, loss };
        let sense = SenseParams { position_noise: noise, velocity_noise: noise / 3.0 };
        let mut p: Vec<Vector> = (0..n).map(|i| Vector::new(10.0 * i as f64, 0.0, 60.0)).collect();
        let mut v: Vec<Vector> = (0..n).map(|i| Vector::new(1.0, i as f64, 0.0)).collect();
        let mut perception = Perception::new(seed, sense, comms, false, dt, 0, &p, &v);
        let mut reference = Reference::new(seed, sense, comms, dt, &p, &v);
        for step in 0..=steps {
            if step > 0 {
                for (i, (p, v)) in p.iter_mut().zip(v.iter_mut()).enumerate() {
                    let k = 3 * (4 * (step - 1) + i);
                    *v = Vector::new(moves[k], moves[k + 1], moves[k + 2]);
                    *p += *v * dt;
                }
                perception.advance(step as i64, &p, &v);
                reference.push(&p, &v);
            }
            for i in 0..n {
                for j in (0..n).filter(|&j| j != i) {
                    let got = perception.observe(i, j, p[j], v[j]);
                    let expected = reference.observe(i, j);
                    prop_assert!(close(&got, &expected), "step {step}, {i} sees {j}: {got:?} vs {expected:?}");
                }
            }
        }
    }
}

/// All of §7's effects on a swarm big enough for every parallel pass.
fn noisy_crossing() -> Scenario {
    let mut scenario = Scenario::dense_crossing(2100, 4);
    scenario.sense = SenseParams { position_noise: 0.5, velocity_noise: 0.2 };
    scenario.comms = CommsParams { delay: 0.2, loss: 0.1 };
    scenario.sim.actuator_lag = 0.1;
    scenario.wind.x = 3.0;
    scenario.wind.gust = 1.0;
    scenario.cooperative = (0..2100).map(|i| i % 5 != 0).collect();
    scenario
}

fn final_state(scenario: &Scenario, seed: u64, threads: usize, steps: usize) -> (Vec<Vector>, Vec<f64>) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let controller = controller_by_name("cbf", scenario.apf, &scenario.optimiser).unwrap();
        let frame = snapshot_frame(scenario).unwrap();
        let mut sim = Simulation::new(scenario, controller.as_ref(), frame, seed).unwrap();
        for _ in 0..steps {
            sim.step();
        }
        let metrics: Vec<f64> = sim.metrics().into_values().collect();
        (sim.positions().to_vec(), metrics)
    })
}

#[test]
fn an_imperfect_world_is_reproducible_by_seed_at_any_number_of_threads() {
    let scenario = noisy_crossing();
    let one = final_state(&scenario, 7, 1, 6);
    assert_eq!(one, final_state(&scenario, 7, 3, 6), "1 thread against 3");
    assert_eq!(one, final_state(&scenario, 7, 1, 6), "the same seed again");
    assert_ne!(one.0, final_state(&scenario, 8, 1, 6).0, "another seed draws other noise");
}
