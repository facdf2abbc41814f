//! The indicator kernel on arbitrary swarms: it returns an error or finite rows, never
//! panics, never NaN. The first floats are the parameters (R, τ, k_r, d0, cap); the
//! rest are positions and velocities in triples.
#![no_main]

use fsapio_core::{compute_indicators, IndicatorParams, Vector};
use libfuzzer_sys::fuzz_target;

#[path = "bytes.rs"]
mod bytes;

fuzz_target!(|data: &[u8]| {
    let values = bytes::floats(data);
    if values.len() < 5 {
        return;
    }
    let (head, body) = values.split_at(5);
    let params = IndicatorParams {
        perception_radius: head[0],
        tau: head[1],
        k_r: head[2],
        d0: head[3],
        max_neighbors: if head[4].is_finite() && head[4] > 0.0 { Some((head[4] as usize).min(64)) } else { None },
        ..IndicatorParams::default()
    };
    let vectors: Vec<Vector> = body.chunks_exact(3).map(|c| Vector::new(c[0], c[1], c[2])).collect();
    let n = vectors.len() / 2;
    let (positions, velocities) = (&vectors[..n], &vectors[n..2 * n]);
    if let Ok(indicators) = compute_indicators(positions, velocities, &params) {
        let matrix = indicators.matrix();
        assert_eq!((matrix.rows, matrix.cols), (n, fsapio_core::safety::indicators::INDICATOR_NAMES.len()));
        assert!(matrix.data.iter().all(|x| x.is_finite()), "non-finite indicator: {params:?}");
    }
});
