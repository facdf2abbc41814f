//! Type aliases used throughout the crate, so that no module spells concrete
//! nalgebra types ad hoc (the convention of parry's `math` module).

/// The scalar type: 64-bit floats everywhere (positions in metres can reach 1e5 m
/// while floors are 0.1 m, and PCA standardisation needs the headroom).
pub type Real = f64;

/// A 3-D vector (position in m, velocity in m/s, acceleration in m/s²).
pub type Vector = nalgebra::Vector3<Real>;

/// The distance floor d̂ = max(d, 0.1 m) used in every 1/d.
pub const MIN_DISTANCE: f64 = 0.1;

/// The largest magnitude accepted for a coordinate (m) or a velocity component (m/s):
/// 1e9 (six times the Earth–Moon distance). Far beyond any flight, and far enough below
/// f64's range that every squared distance, potential and metric of a swarm stays finite.
/// Larger finite values are refused (`FsapioError::TooLarge`, which the error module defines) rather than turned into
/// an infinite metric. Departure from the paper: it states no such bound.
pub const COORDINATE_LIMIT: f64 = 1e9;

/// Clips a vector's norm: `x·min(1, limit/|x|)`.
pub fn clip_norm(x: Vector, limit: f64) -> Vector {
    let norm = x.norm();
    if norm > limit {
        x * (limit / norm)
    } else {
        x
    }
}

/// `n` unit vectors spread evenly over the sphere (the Fibonacci lattice: z_k =
/// 1 − 2(k + ½)/n, azimuth k·π(3 − √5)); the dense reference set of directions the
/// optimisers are compared against.
pub fn fibonacci_sphere(n: usize) -> Vec<Vector> {
    let golden = std::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = golden * k as f64;
            Vector::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}
