//! Type aliases used throughout the crate, so that no module spells concrete
//! nalgebra types ad hoc (the convention of parry's `math` module).

/// The scalar type: 64-bit floats everywhere (positions in metres can reach 1e5 m
/// while floors are 0.1 m, and PCA standardisation needs the headroom).
pub type Real = f64;

/// A 3-D vector (position in m, velocity in m/s, acceleration in m/s²).
pub type Vector = nalgebra::Vector3<Real>;
