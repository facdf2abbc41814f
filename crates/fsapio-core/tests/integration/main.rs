//! The core's integration tests (public API of `fsapio_core` only), one folder per
//! concept of `src/`.
//!
//! They are one test binary, not one per file: every test binary of a release build is
//! a separate (thin-LTO) link, and CI builds the tests in the release profile it shares
//! with the wheel. `tests/allocations.rs` stays a binary of its own because it installs
//! a counting global allocator, which would count every other test's allocations.

mod control;
mod filter;
mod layers;
mod metrics;
mod optimizers;
mod safety;
mod scenario;
mod simulation;
mod world;
