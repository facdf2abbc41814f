//! Scenario files and body radii.

mod file;
mod radii;
