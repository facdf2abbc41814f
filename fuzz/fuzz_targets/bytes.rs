//! Turning fuzzer bytes into floats: every 8 bytes are one f64 (any bit pattern, so
//! NaN, ±inf, subnormals and 1e300 all appear), with a bias toward ordinary values so
//! that the fuzzer also reaches the code behind validation.

/// Reads f64 values from `data`: a selector byte, then either a raw 8-byte f64 or a
/// small ordinary number.
pub fn floats(data: &[u8]) -> Vec<f64> {
    let mut out = Vec::new();
    let mut rest = data;
    while let Some((&selector, tail)) = rest.split_first() {
        if selector & 1 == 0 && tail.len() >= 8 {
            out.push(f64::from_le_bytes(tail[..8].try_into().unwrap()));
            rest = &tail[8..];
        } else if let Some((&b, tail2)) = tail.split_first() {
            out.push((b as f64 - 128.0) * if selector & 2 == 0 { 1.0 } else { 0.01 });
            rest = tail2;
        } else {
            break;
        }
    }
    out
}
