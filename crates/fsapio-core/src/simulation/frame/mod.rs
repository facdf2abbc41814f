//! The frozen safety frame's life cycle (docs/method.md §2, §2a): a frame is
//! *calibrated* on reference flights of the scenario ([`calibrate`], the score scale
//! fitted in [`scale`]) or taken from the general frames fitted once on a library
//! ([`general`], the default), *checked* against every scenario it is asked to score
//! ([`check`]), and *assessed*: does its high-risk zone flag danger ([`danger`] labels
//! the drone-steps, [`assess`] tests the zones on held-out flights). Every calibration
//! and test flies the one reference flight of [`flight`]: plain APF on the paper's
//! field, without the filter.

pub mod assess;
pub mod calibrate;
pub mod check;
pub mod danger;
pub mod flight;
pub mod general;
pub mod scale;
