//! Counter-based random numbers for the world's imperfections (docs/method.md §7):
//! sensing noise, lost messages and gusts.
//!
//! Every draw is a pure function of a key — the run's world seed, a stream tag (what
//! the number is for), the step, and one or two drone indices — hashed into 64 bits
//! (SplitMix64's finaliser, Steele, Lea and Flood, OOPSLA 2014, applied to each key word
//! in turn), from which a SplitMix64 sequence gives as many uniform words as the draw
//! needs. So a draw does not depend on which thread makes it, in which order, or how
//! many other draws were made: a simulation is reproducible by its seed at any number
//! of threads, and two consumers of the same observation (the controller and the
//! safety filter) see the same noise without sharing any state.
//!
//! Normals come from the Box–Muller transform of two uniforms of 53 bits each:
//! `√(−2 ln u₁) (cos 2πu₂, sin 2πu₂)` with u₁ ∈ (0, 1], exact in distribution up to the
//! 2⁻⁵³ resolution of u₁ (the largest normal it can give is √(2·53 ln 2) ≈ 8.6).

/// What a draw is for: part of its key, so that the streams are independent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// The noise of one observation (sensing, or one received message).
    Observation = 0x6f62_7365_7276_6521,
    /// Whether one message is lost.
    Loss = 0x6c6f_7374_6d73_6721,
    /// The gust innovation of one drone at one step.
    Gust = 0x6775_7374_7769_6e64,
}

/// SplitMix64's increment (the golden ratio in 64 bits).
const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's finaliser: a bijection of u64 whose outputs pass BigCrush.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The world seed of a run seeded with `seed` (the controller's seed): a stream of its
/// own, so that the world's draws and the controller's never coincide.
pub fn world_seed(seed: u64) -> u64 {
    mix(seed ^ 0x776f_726c_645f_7365)
}

/// A sequence of uniform words for one key.
#[derive(Debug, Clone, Copy)]
pub struct Draw {
    state: u64,
}

impl Draw {
    /// The draw keyed by (`seed`, `stream`, `step`, `a`, `b`).
    #[inline]
    pub fn new(seed: u64, stream: Stream, step: u64, a: u64, b: u64) -> Self {
        let mut h = mix(seed ^ stream as u64);
        for word in [step, a, b] {
            h = mix(h.wrapping_add(GOLDEN) ^ word);
        }
        Self { state: h }
    }

    /// The next uniform word (SplitMix64).
    #[inline]
    pub fn word(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN);
        mix(self.state)
    }

    /// A uniform number in [0, 1) (53 bits).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.word() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Two independent standard normals (Box–Muller, module docs).
    #[inline]
    pub fn normal_pair(&mut self) -> (f64, f64) {
        // u₁ ∈ (0, 1]: the logarithm stays finite.
        let u1 = ((self.word() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64);
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        (r * c, r * s)
    }

    /// Six independent standard normals: two 3-vectors' components.
    #[inline]
    pub fn normals6(&mut self) -> [f64; 6] {
        let (a, b) = self.normal_pair();
        let (c, d) = self.normal_pair();
        let (e, f) = self.normal_pair();
        [a, b, c, d, e, f]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_functions_of_their_key() {
        let a = Draw::new(7, Stream::Observation, 3, 1, 2).normals6();
        let b = Draw::new(7, Stream::Observation, 3, 1, 2).normals6();
        assert_eq!(a, b);
        for other in [
            Draw::new(8, Stream::Observation, 3, 1, 2),
            Draw::new(7, Stream::Loss, 3, 1, 2),
            Draw::new(7, Stream::Observation, 4, 1, 2),
            Draw::new(7, Stream::Observation, 3, 2, 1),
        ] {
            assert_ne!(a, { other }.normals6());
        }
    }

    /// Moments of 600 000 normals and of 200 000 uniforms: mean, variance, skewness and
    /// kurtosis within 5 standard errors of a standard normal's, and a uniform mean and
    /// variance within 5 standard errors of 1/2 and 1/12.
    #[test]
    fn the_normals_have_the_moments_of_a_standard_normal() {
        let mut samples = Vec::new();
        for k in 0..100_000u64 {
            samples.extend(Draw::new(1, Stream::Observation, k, k % 7, 3).normals6());
        }
        let n = samples.len() as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let moment = |p: i32| samples.iter().map(|x| (x - mean).powi(p)).sum::<f64>() / n;
        let (var, skew, kurt) = (moment(2), moment(3), moment(4));
        assert!(mean.abs() < 5.0 / n.sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * (2.0 / n).sqrt(), "variance {var}");
        assert!(skew.abs() < 5.0 * (6.0 / n).sqrt(), "skewness {skew}");
        assert!((kurt - 3.0).abs() < 5.0 * (24.0 / n).sqrt(), "kurtosis {kurt}");
        let uniforms: Vec<f64> =
            (0..200_000u64).map(|k| Draw::new(2, Stream::Loss, k, 0, 0).uniform()).collect();
        let m = uniforms.len() as f64;
        let u_mean = uniforms.iter().sum::<f64>() / m;
        let u_var = uniforms.iter().map(|u| (u - u_mean).powi(2)).sum::<f64>() / m;
        assert!((u_mean - 0.5).abs() < 5.0 * (1.0 / 12.0 / m).sqrt(), "uniform mean {u_mean}");
        assert!((u_var - 1.0 / 12.0).abs() < 5.0 * (1.0 / 180.0 / m).sqrt(), "uniform variance {u_var}");
    }
}
