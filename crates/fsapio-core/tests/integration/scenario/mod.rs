//! Scenario files.

mod file;
