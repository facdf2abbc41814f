//! Standard test functions for the optimisers, plain, shifted and rotated.
//!
//! Every problem has its global minimum 0 at a known point `optimum`:
//! `f(x) = g(z)` with `z = Q (x − o) + z*`, where g is the sphere, Rosenbrock or
//! Rastrigin function, z* its minimiser (0, or 1 for Rosenbrock), o a seeded shift
//! uniform in [−1, 1]ⁿ and Q a seeded random orthogonal matrix (Gram–Schmidt on a
//! Gaussian matrix). The optimisers start from x0 = 0.

#![allow(dead_code)]

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// The base function g.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// `Σ z²`.
    Sphere,
    /// `Σ 100 (z_{k+1} − z_k²)² + (1 − z_k)²`, minimum at z = 1.
    Rosenbrock,
    /// `10 n + Σ (z² − 10 cos 2πz)`.
    Rastrigin,
}

/// How x maps to z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transform {
    /// z = x + z*.
    Plain,
    /// z = x − o + z*.
    Shifted,
    /// z = Q (x − o) + z*.
    Rotated,
}

/// One test problem.
#[derive(Debug, Clone)]
pub struct Problem {
    pub kind: Kind,
    pub optimum: Vec<f64>,
    rotation: Option<Vec<Vec<f64>>>,
}

impl Problem {
    pub fn new(kind: Kind, dim: usize, transform: Transform, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let optimum = match transform {
            Transform::Plain => vec![0.0; dim],
            _ => (0..dim).map(|_| rng.random_range(-1.0..1.0)).collect(),
        };
        let rotation = (transform == Transform::Rotated).then(|| random_orthogonal(dim, &mut rng));
        Self { kind, optimum, rotation }
    }

    /// The problem's f(x).
    pub fn value(&self, x: &[f64]) -> f64 {
        let d: Vec<f64> = x.iter().zip(&self.optimum).map(|(a, o)| a - o).collect();
        let mut z = match &self.rotation {
            Some(q) => q.iter().map(|row| row.iter().zip(&d).map(|(a, b)| a * b).sum()).collect(),
            None => d,
        };
        match self.kind {
            Kind::Sphere => z.iter().map(|v| v * v).sum(),
            Kind::Rosenbrock => {
                z.iter_mut().for_each(|v| *v += 1.0);
                z.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum()
            }
            Kind::Rastrigin => {
                10.0 * z.len() as f64 + z.iter().map(|v| v * v - 10.0 * (TAU * v).cos()).sum::<f64>()
            }
        }
    }
}

/// A random orthogonal n×n matrix: modified Gram–Schmidt on standard normal rows.
pub fn random_orthogonal(n: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n);
    while rows.len() < n {
        let mut v: Vec<f64> = (0..n).map(|_| normal(rng)).collect();
        for q in &rows {
            let dot: f64 = q.iter().zip(&v).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(q).for_each(|(a, b)| *a -= dot * b);
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-6 {
            rows.push(v.into_iter().map(|a| a / norm).collect());
        }
    }
    rows
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u1, u2) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}
