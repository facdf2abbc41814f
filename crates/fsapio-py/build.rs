//! Does nothing: it exists so that `[build-dependencies]` in Cargo.toml can ask for a
//! host crate's features (see there).
fn main() {
    println!("cargo::rerun-if-changed=build.rs");
}
