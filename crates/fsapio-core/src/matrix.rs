//! A minimal row-major matrix (K rows × M columns) for indicator matrices: rows are
//! drones (or drone × time samples), columns are indicators.

use crate::error::{FsapioError, Result};

/// A borrowed row-major K×M matrix.
#[derive(Debug, Clone, Copy)]
pub struct RowMajorView<'a> {
    data: &'a [f64],
    rows: usize,
    cols: usize,
}

impl<'a> RowMajorView<'a> {
    /// Wraps `data` (length `rows * cols`) as a row-major matrix.
    pub fn new(data: &'a [f64], rows: usize, cols: usize) -> Result<Self> {
        if data.len() != rows * cols {
            return Err(FsapioError::Invalid {
                name: "matrix",
                problem: format!("{} values cannot form a {rows}×{cols} matrix", data.len()),
            });
        }
        Ok(Self { data, rows, cols })
    }

    /// Number of rows K.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns M.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row `i` as a slice of length M.
    pub fn row(&self, i: usize) -> &'a [f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    /// The entry at row `i`, column `j`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[i * self.cols + j]
    }

    /// The underlying row-major data.
    pub fn as_slice(&self) -> &'a [f64] {
        self.data
    }

    /// Fails with [`FsapioError::NonFinite`] at the first NaN or ±inf entry.
    pub fn require_finite(&self, name: &'static str) -> Result<()> {
        match self.data.iter().position(|x| !x.is_finite()) {
            None => Ok(()),
            Some(at) => Err(FsapioError::NonFinite {
                name,
                row: at / self.cols.max(1),
                column: at % self.cols.max(1),
                value: self.data[at],
            }),
        }
    }
}

/// An owned row-major K×M matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct RowMajor {
    /// Row-major values, length `rows * cols`.
    pub data: Vec<f64>,
    /// Number of rows K.
    pub rows: usize,
    /// Number of columns M.
    pub cols: usize,
}

impl RowMajor {
    /// Borrows the matrix.
    pub fn view(&self) -> RowMajorView<'_> {
        RowMajorView { data: &self.data, rows: self.rows, cols: self.cols }
    }
}
