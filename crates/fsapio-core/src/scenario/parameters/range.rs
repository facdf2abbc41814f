//! The range of a numeric parameter: its bounds and what each one's error says.

use std::fmt;

/// One end of a [`Range`]: the bound, whether it is allowed, and the requirement an
/// error states when a value falls beyond it (`"finite and > 0"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// The bound.
    pub value: f64,
    /// Whether the bound itself is allowed.
    pub inclusive: bool,
    /// What the value must be, as the error says it.
    pub requirement: &'static str,
}

/// The values a numeric parameter may take: finite, within its bounds. A value beyond
/// the lower bound (or not finite) fails with the lower bound's requirement, one beyond
/// the upper bound with the upper's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The lower bound, if any.
    pub low: Option<Bound>,
    /// The upper bound, if any.
    pub high: Option<Bound>,
}

const fn bound(value: f64, inclusive: bool, requirement: &'static str) -> Option<Bound> {
    Some(Bound { value, inclusive, requirement })
}

impl Range {
    /// Every finite value (a count's own rule, ≥ 0, is the only one).
    pub const ANY: Range = Range { low: None, high: None };
    /// Any finite value (a signed component, such as a wind velocity).
    pub const FINITE: Range = Range::at_least(f64::NEG_INFINITY, "finite");
    /// Finite and > 0.
    pub const POSITIVE: Range = Range::above(0.0, "finite and > 0");
    /// Finite and ≥ 0.
    pub const NON_NEGATIVE: Range = Range::at_least(0.0, "finite and >= 0");
    /// A repulsion range: finite and above the 0.1 m distance floor
    /// ([`crate::math::MIN_DISTANCE`]): with d0 ≤ d̂ the Khatib factor `1/d̂ − 1/d0` is
    /// ≤ 0 (repulsion turned attraction), and for a subnormal d0 `1/d0` overflows.
    pub const REPULSION_RANGE: Range =
        Range::above(crate::math::MIN_DISTANCE, "finite and > 0.1 m (the distance floor)");

    /// Values ≥ `value`.
    pub const fn at_least(value: f64, requirement: &'static str) -> Range {
        Range { low: bound(value, true, requirement), high: None }
    }

    /// Values > `value`.
    pub const fn above(value: f64, requirement: &'static str) -> Range {
        Range { low: bound(value, false, requirement), high: None }
    }

    /// Values ≤ `value`, no lower bound.
    pub const fn at_most(value: f64, requirement: &'static str) -> Range {
        Range { low: None, high: bound(value, true, requirement) }
    }

    /// Values < `value`, no lower bound.
    pub const fn below(value: f64, requirement: &'static str) -> Range {
        Range { low: None, high: bound(value, false, requirement) }
    }

    /// [low, high], one requirement for both ends (`"in [0, 1]"`).
    pub const fn within(low: f64, high: f64, requirement: &'static str) -> Range {
        Range { low: bound(low, true, requirement), high: bound(high, true, requirement) }
    }

    /// This range with the upper bound ≤ `value`.
    pub const fn and_at_most(self, value: f64, requirement: &'static str) -> Range {
        Range { high: bound(value, true, requirement), ..self }
    }

    /// This range with the upper bound < `value`.
    pub const fn and_below(self, value: f64, requirement: &'static str) -> Range {
        Range { high: bound(value, false, requirement), ..self }
    }

    /// `Err(requirement)` of the bound `value` falls beyond (the lower one for a value
    /// that is not finite).
    pub fn check(&self, value: f64) -> Result<(), &'static str> {
        let fails_low =
            |b: &Bound| !value.is_finite() || if b.inclusive { value < b.value } else { value <= b.value };
        let fails_high =
            |b: &Bound| !value.is_finite() || if b.inclusive { value > b.value } else { value >= b.value };
        if let Some(low) = self.low.filter(fails_low) {
            return Err(low.requirement);
        }
        if let Some(high) = self.high.filter(fails_high) {
            return Err(high.requirement);
        }
        Ok(())
    }
}

/// A number as the docs write a bound: `0`, `0.5`, `1e7`.
fn shown(x: f64) -> String {
    if x.abs() >= 1e6 && x.fract() == 0.0 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The range as an interval: `> 0`, `≥ 0`, `(0, 100]`, `[0, 1]`, `< 1e7`, `any`.
impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.low, self.high) {
            (None, None) => f.write_str("any"),
            (Some(l), None) if l.value == f64::NEG_INFINITY => f.write_str("finite"),
            (Some(l), None) => write!(f, "{} {}", if l.inclusive { "≥" } else { ">" }, shown(l.value)),
            (None, Some(h)) => write!(f, "{} {}", if h.inclusive { "≤" } else { "<" }, shown(h.value)),
            (Some(l), Some(h)) => write!(
                f,
                "{}{}, {}{}",
                if l.inclusive { "[" } else { "(" },
                shown(l.value),
                shown(h.value),
                if h.inclusive { "]" } else { ")" }
            ),
        }
    }
}
