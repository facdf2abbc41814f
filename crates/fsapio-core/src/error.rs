//! Typed errors. Each variant carries the offending value and the name of the
//! argument it came from, so that the Python layer can raise a message a user can
//! act on ("positions has shape (5, 2); expected (N, 3)").

use thiserror::Error;

/// Result alias for the crate.
pub type Result<T> = std::result::Result<T, FsapioError>;

/// A number as an error message shows it: whole numbers below 1e15 without a
/// fraction (`0`, `-3`), everything else in Rust's shortest round-trip form (`1e-300`,
/// `0.1`, `NaN`) — never hundreds of digits.
pub(crate) fn shown(value: &f64) -> String {
    if value.fract() == 0.0 && value.abs() < 1e15 {
        format!("{value:.0}")
    } else {
        format!("{value:?}")
    }
}

/// Everything that can go wrong in fsapio-core.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FsapioError {
    /// An array argument has the wrong shape.
    #[error("{name} has shape {found}; expected {expected}")]
    Shape {
        /// Argument name.
        name: &'static str,
        /// Shape found, e.g. "(5, 2)".
        found: String,
        /// Shape expected, e.g. "(N, 3)".
        expected: String,
    },
    /// An array argument holds NaN or ±inf.
    #[error("{name} contains a non-finite value ({value}) at row {row}, column {column}")]
    NonFinite {
        /// Argument name.
        name: &'static str,
        /// Row of the first bad entry.
        row: usize,
        /// Column of the first bad entry.
        column: usize,
        /// The bad value.
        value: f64,
    },
    /// A coordinate (m) or velocity component (m/s) beyond [`crate::math::COORDINATE_LIMIT`]:
    /// finite, but so large that squared distances would overflow f64.
    #[error("{name} has {value:e} at row {row}, column {column}, beyond the limit ±{limit:e} (m, m/s)")]
    TooLarge {
        /// Argument name.
        name: &'static str,
        /// Row of the first bad entry.
        row: usize,
        /// Column of the first bad entry.
        column: usize,
        /// The bad value.
        value: f64,
        /// The limit it exceeds.
        limit: f64,
    },
    /// A scalar parameter is outside its allowed range.
    #[error("{name} must be {requirement}; got {}", shown(.value))]
    OutOfRange {
        /// Argument name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must be, e.g. "finite and > 0".
        requirement: &'static str,
    },
    /// Any other invalid argument, with a free-text explanation.
    #[error("{name}: {problem}")]
    Invalid {
        /// Argument name.
        name: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The eigensolver did not converge (never seen on finite input).
    #[error("the eigendecomposition of the indicator covariance failed: {0}")]
    Eigen(String),
    /// A serialised safety model could not be read.
    #[error("invalid safety model JSON: {0}")]
    ModelJson(String),
    /// A count (drones, obstacles, iterations, …) beyond its stated limit
    /// (`limits.rs`, above this module): refused before anything is allocated.
    #[error("{name} = {value} is beyond the limit of {limit} {what}")]
    TooMany {
        /// Argument name.
        name: &'static str,
        /// The count given.
        value: u64,
        /// The largest count allowed.
        limit: u64,
        /// What is counted and why it is limited.
        what: &'static str,
    },
    /// A size derived from several arguments (a flight's steps, a calibration's
    /// drone-steps) beyond its stated limit (`limits.rs`): refused before anything is
    /// allocated or flown; `problem` gives the numbers and what to change.
    #[error("{name}: {problem}")]
    BeyondLimit {
        /// The argument to change.
        name: &'static str,
        /// The sizes and the limit.
        problem: String,
    },
    /// Memory sized by the input that could not be reserved (the allocation failed, or
    /// its size overflows): refused instead of aborting the process.
    #[error("{name}: cannot allocate {bytes} bytes for {what}")]
    Allocation {
        /// The argument that sized it.
        name: &'static str,
        /// The bytes asked for (saturated at 2⁶⁴ − 1).
        bytes: u64,
        /// What the memory was for.
        what: &'static str,
    },
    /// Drones so densely packed that their neighbour lists would pass the stated limit
    /// on entries (`limits::MAX_NEIGHBOR_ENTRIES`): refused before the lists are built.
    #[error(
        "{name}: {drones} drones have {entries} neighbours in all within {radius_name} = {radius} m \
         (neighbour lists of about {megabytes} MB), beyond the limit of {limit} entries; {advice}"
    )]
    TooManyNeighbors {
        /// The argument holding the positions.
        name: &'static str,
        /// The parameter that sets the radius.
        radius_name: &'static str,
        /// Number of drones.
        drones: u64,
        /// The radius, m.
        radius: f64,
        /// Σᵢ |Nᵢ|, the entries the lists would hold.
        entries: u64,
        /// The memory those entries would take at the build's peak, MB.
        megabytes: u64,
        /// The largest total allowed.
        limit: u64,
        /// How to stay under it.
        advice: &'static str,
    },
    /// The caller asked the work to stop (a `Cancel` test, in `cancel.rs` above this module) before it finished.
    #[error("interrupted before the work finished")]
    Interrupted,
}

/// The error of an unknown value for the named choice `name` (a string-valued
/// parameter such as `"apf.field"`): names the parameter and lists the allowed values.
/// Each choice enum's `FromStr` returns it, so the message is the same for every one.
pub(crate) fn unknown_choice_value(name: &'static str, value: &str, allowed: &[&str]) -> FsapioError {
    FsapioError::Invalid {
        name,
        problem: format!("unknown value {value:?}; the values are {}", allowed.join(", ")),
    }
}

/// An enum whose values have names (`apf.field = "paper"`): the one table of names
/// that parsing, writing and listing the values all read. Implemented by
/// `named_choice!` (in this module).
pub trait NamedChoice: Copy + std::str::FromStr<Err = FsapioError> + 'static {
    /// The parameter (or argument) the value is given as, named in the errors.
    const PARAMETER: &'static str;
    /// The names, in variant order.
    const NAMES: &'static [&'static str];
    /// The value's name.
    fn name(self) -> &'static str;
}

/// Gives a fieldless enum one table of names: the inherent `NAMES` (in variant order)
/// and `as_str`, [`FromStr`](std::str::FromStr) whose error for an unknown name names
/// `parameter` and lists the values ([`unknown_choice_value`]), and [`NamedChoice`].
///
/// ```ignore
/// named_choice!(ApfField, "apf.field", { Passing => "passing", Paper => "paper" });
/// ```
macro_rules! named_choice {
    ($enum:ty, $parameter:literal, { $($variant:ident => $name:literal),+ $(,)? }) => {
        impl $enum {
            #[doc = concat!("The names, in variant order: the values of `", $parameter, "`.")]
            pub const NAMES: [&'static str; [$($name),+].len()] = [$($name),+];

            /// The value's name.
            pub fn as_str(self) -> &'static str {
                match self {
                    $(Self::$variant => $name,)+
                }
            }
        }

        impl std::str::FromStr for $enum {
            type Err = $crate::error::FsapioError;

            fn from_str(name: &str) -> std::result::Result<Self, Self::Err> {
                match name {
                    $($name => Ok(Self::$variant),)+
                    _ => Err($crate::error::unknown_choice_value($parameter, name, &Self::NAMES)),
                }
            }
        }

        impl $crate::error::NamedChoice for $enum {
            const PARAMETER: &'static str = $parameter;
            const NAMES: &'static [&'static str] = &<$enum>::NAMES;

            fn name(self) -> &'static str {
                self.as_str()
            }
        }
    };
}
pub(crate) use named_choice;

/// Checks that a scalar is finite and strictly positive.
pub(crate) fn require_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FsapioError::OutOfRange { name, value, requirement: "finite and > 0" })
    }
}

/// Checks that a repulsion range is finite and above the 0.1 m distance floor
/// ([`crate::math::MIN_DISTANCE`]): with d0 ≤ d̂ the Khatib factor `1/d̂ − 1/d0` is ≤ 0 (repulsion
/// turned attraction), and for a subnormal d0 `1/d0` overflows.
pub(crate) fn require_repulsion_range(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > crate::math::MIN_DISTANCE {
        Ok(())
    } else {
        Err(FsapioError::OutOfRange { name, value, requirement: "finite and > 0.1 m (the distance floor)" })
    }
}

/// Checks that a parameter's magnitude is at most [`crate::math::COORDINATE_LIMIT`] (1e9): a
/// larger gain or range overflows the repulsion `k_r (1/ρ − 1)/ρ²` at the 0.1 m floor to
/// ±inf and the a_max clip of an infinite command to NaN (e.g. `apf.d0_drone = 1e300`
/// with `k_r = 1e300`).
pub(crate) fn require_within_limit(name: &'static str, value: f64) -> Result<()> {
    if value.abs() <= crate::math::COORDINATE_LIMIT || value.is_nan() {
        Ok(())
    } else {
        Err(FsapioError::OutOfRange {
            name,
            value,
            requirement: "at most 1e9 in magnitude (fsapio.COORDINATE_LIMIT)",
        })
    }
}

/// Checks the times of a run's snapshots, s: finite and strictly increasing (a step
/// whose time does not advance has no Δt to integrate or to time a conflict over). The
/// error names the first bad step.
pub(crate) fn require_snapshot_times(name: &'static str, times: &[f64]) -> Result<()> {
    if let Some(t) = times.iter().position(|t| !t.is_finite()) {
        return Err(FsapioError::NonFinite { name, row: t, column: 0, value: times[t] });
    }
    if let Some(t) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(FsapioError::Invalid {
            name,
            problem: format!("must increase strictly; step {} does not", t + 1),
        });
    }
    Ok(())
}

/// Checks that a scalar is finite and non-negative.
pub(crate) fn require_non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(FsapioError::OutOfRange { name, value, requirement: "finite and >= 0" })
    }
}
