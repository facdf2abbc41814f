//! PCA fit and score on arbitrary matrices: an error, or a frame whose scores are finite
//! and in [0, 1] and whose JSON round trip is exact.
#![no_main]

use fsapio_core::{pca_score, RowMajorView, SafetyModel};
use libfuzzer_sys::fuzz_target;

#[path = "bytes.rs"]
mod bytes;

fuzz_target!(|data: &[u8]| {
    let Some((&shape, rest)) = data.split_first() else { return };
    let cols = 1 + (shape % 9) as usize;
    let mut values = bytes::floats(rest);
    let rows = values.len() / cols;
    values.truncate(rows * cols);
    let Ok(y) = RowMajorView::new(&values, rows, cols) else { return };
    if let Ok(scores) = pca_score(y, 0.9) {
        assert!(scores.iter().all(|s| (0.0..=1.0).contains(s)), "{scores:?}");
    }
    if let Ok(model) = SafetyModel::fit(y, 0.9) {
        let scores = model.score(y).expect("a frame scores the rows it was fitted on");
        assert!(scores.iter().all(|s| (0.0..=1.0).contains(s)), "{scores:?}");
        let back = SafetyModel::from_json(&model.to_json()).expect("its own JSON");
        assert_eq!(back, model);
    }
});
