//! Scenario files: arbitrary text is a scenario or a one-line error, never a panic; a
//! scenario that parses writes a file that parses back to the same scenario.
#![no_main]

use fsapio_core::scenario::Scenario;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match Scenario::from_toml(text) {
        Ok(scenario) => {
            let written = scenario.to_toml();
            let back = Scenario::from_toml(&written).expect("a written scenario parses");
            assert_eq!(back.to_toml(), written, "the round trip is exact");
        }
        Err(error) => assert!(!error.to_string().contains('\n'), "{error}"),
    }
});
