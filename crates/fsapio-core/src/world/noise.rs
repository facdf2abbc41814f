//! Counter-based random numbers for the world's imperfections (docs/method.md §7):
//! sensing noise, lost messages and gusts.
//!
//! Every draw is a pure function of a key — the run's world seed, a stream tag (what
//! the number is for), the step, and two drone indices (packed in one word) — hashed
//! into 64 bits (SplitMix64's finaliser, Steele, Lea and Flood, OOPSLA 2014, applied to
//! each key word in turn), from which a SplitMix64 sequence gives as many uniform words
//! as the draw needs. So a draw does not depend on which thread makes it, in which order, or how
//! many other draws were made: a simulation is reproducible by its seed at any number
//! of threads, and two consumers of the same observation (the controller and the
//! safety filter) see the same noise without sharing any state.
//!
//! Normals come from the Ziggurat method of Marsaglia and Tsang ("The Ziggurat method
//! for generating random variables", J. Stat. Softw. 5(8), 2000) with 128 layers, its
//! tables computed here from their defining equations; each draw uses one uniform word,
//! the layer from its low 7 bits and the abscissa from its high 32 (independent bits, as
//! Doornik, "An improved Ziggurat method to generate normal random samples", 2005,
//! recommends over the original's shared bits). About 99% of draws are one multiply and
//! one compare; the others take the wedge or tail steps of the method, exact in
//! distribution up to the 2⁻³¹ resolution of the abscissa. (Box–Muller's logarithm and
//! sine cost a third of a 10 000-drone step with every effect of docs/method.md §7 on.)

/// What a draw is for: part of its key, so that the streams are independent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// One observation (sensing, or one message): the first word decides whether the
    /// message is lost, the next ones are its noise.
    Observation = 0x6f62_7365_7276_6521,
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
    /// The draw keyed by (`seed`, `stream`, `step`, `a`, `b`); `a` and `b` below 2³²
    /// (drone indices).
    #[inline]
    pub fn new(seed: u64, stream: Stream, step: u64, a: u64, b: u64) -> Self {
        let h = mix(seed ^ stream as u64);
        let h = mix(h.wrapping_add(GOLDEN) ^ step);
        Self { state: mix(h.wrapping_add(GOLDEN) ^ (a << 32 | b)) }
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

    /// A uniform number in (0, 1] (53 bits): a logarithm of it is finite.
    #[inline]
    fn positive_uniform(&mut self) -> f64 {
        ((self.word() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal (the Ziggurat method, module docs).
    #[inline]
    pub fn normal(&mut self) -> f64 {
        let t = tables();
        loop {
            let w = self.word();
            let layer = (w & 127) as usize;
            let h = (w >> 32) as u32 as i32;
            if h.unsigned_abs() < t.k[layer] {
                return f64::from(h) * t.w[layer];
            }
            let x = f64::from(h) * t.w[layer];
            if layer == 0 {
                // The tail beyond r (Marsaglia's 1964 method).
                loop {
                    let tail = -self.positive_uniform().ln() / ZIGGURAT_R;
                    let y = -self.positive_uniform().ln();
                    if y + y >= tail * tail {
                        return if h > 0 { ZIGGURAT_R + tail } else { -ZIGGURAT_R - tail };
                    }
                }
            }
            // The wedge between the layer's rectangle and the curve.
            if t.f[layer] + self.uniform() * (t.f[layer - 1] - t.f[layer]) < (-0.5 * x * x).exp() {
                return x;
            }
        }
    }

    /// Six independent standard normals: two 3-vectors' components.
    #[inline]
    pub fn normals6(&mut self) -> [f64; 6] {
        std::array::from_fn(|_| self.normal())
    }
}

/// The Ziggurat's r: where the tail of the 128-layer normal Ziggurat begins.
const ZIGGURAT_R: f64 = 3.442_619_855_899;
/// The area of each layer (Marsaglia and Tsang's v).
const ZIGGURAT_V: f64 = 9.912_563_035_262_17e-3;

/// The Ziggurat's tables: per layer the acceptance bound `k` (on |h|, h a signed 32-bit
/// integer), the scale `w` (x = h w) and the density `f` at the layer's edge.
struct Tables {
    k: [u32; 128],
    w: [f64; 128],
    f: [f64; 128],
}

/// The tables, computed once from Marsaglia and Tsang's recurrence.
fn tables() -> &'static Tables {
    static TABLES: std::sync::OnceLock<Tables> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let m = 2_147_483_648.0; // 2³¹
        let density = |x: f64| (-0.5 * x * x).exp();
        let (mut t, mut d) = (Tables { k: [0; 128], w: [0.0; 128], f: [0.0; 128] }, ZIGGURAT_R);
        let q = ZIGGURAT_V / density(d);
        t.k[0] = ((d / q) * m) as u32;
        t.k[1] = 0;
        t.w[0] = q / m;
        t.w[127] = d / m;
        t.f[0] = 1.0;
        t.f[127] = density(d);
        let mut previous = d;
        for i in (1..127).rev() {
            d = (-2.0 * (ZIGGURAT_V / d + density(d)).ln()).sqrt();
            t.k[i + 1] = ((d / previous) * m) as u32;
            previous = d;
            t.f[i] = density(d);
            t.w[i] = d / m;
        }
        t
    })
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
            Draw::new(7, Stream::Gust, 3, 1, 2),
            Draw::new(7, Stream::Observation, 4, 1, 2),
            Draw::new(7, Stream::Observation, 3, 2, 1),
        ] {
            assert_ne!(a, { other }.normals6());
        }
    }

    /// The standard normal distribution function, by Simpson's rule on the density (error
    /// below 1e-12 at this step).
    fn phi(x: f64) -> f64 {
        let (steps, a) = (20_000, 0.0);
        let h = (x - a) / steps as f64;
        let f = |t: f64| (-0.5 * t * t).exp() / (2.0 * std::f64::consts::PI).sqrt();
        let mut sum = f(a) + f(x);
        for k in 1..steps {
            sum += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        0.5 + sum * h / 3.0
    }

    /// 1 200 000 normals against Φ: the empirical distribution function at 41 points in
    /// [−4, 4] (and so the tails the filter's 99.9% quantile reads) within 5 standard
    /// errors of Φ, and the Kolmogorov distance below 2/√n.
    #[test]
    fn the_normals_follow_the_standard_normal_distribution() {
        let mut samples = Vec::new();
        for k in 0..200_000u64 {
            samples.extend(Draw::new(11, Stream::Gust, k, 5, 1).normals6());
        }
        samples.sort_by(f64::total_cmp);
        let n = samples.len() as f64;
        let mut kolmogorov: f64 = 0.0;
        for step in 0..=40 {
            let x = -4.0 + 0.2 * step as f64;
            let below = samples.partition_point(|&s| s <= x) as f64 / n;
            let p = phi(x);
            let error = 5.0 * (p * (1.0 - p) / n).sqrt() + 1e-9;
            assert!((below - p).abs() < error, "F({x}) = {below} vs Φ = {p}");
            kolmogorov = kolmogorov.max((below - p).abs());
        }
        assert!(kolmogorov < 2.0 / n.sqrt(), "{kolmogorov}");
        assert!(samples[0] < -4.0 && samples[samples.len() - 1] > 4.0, "the tails are reached");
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
            (0..200_000u64).map(|k| Draw::new(2, Stream::Observation, k, 0, 0).uniform()).collect();
        let m = uniforms.len() as f64;
        let u_mean = uniforms.iter().sum::<f64>() / m;
        let u_var = uniforms.iter().map(|u| (u - u_mean).powi(2)).sum::<f64>() / m;
        assert!((u_mean - 0.5).abs() < 5.0 * (1.0 / 12.0 / m).sqrt(), "uniform mean {u_mean}");
        assert!((u_var - 1.0 / 12.0).abs() < 5.0 * (1.0 / 180.0 / m).sqrt(), "uniform variance {u_var}");
    }
}
