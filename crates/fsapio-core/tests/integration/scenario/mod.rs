//! Scenario files, parameters by name and body radii.

mod file;
mod parameters;
mod radii;
