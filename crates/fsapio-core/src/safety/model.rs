//! The frozen-frame safety model (docs/method.md §2, step 6 and "why both").
//!
//! [`SafetyModel::fit`] runs PCA on pooled indicator rows and stores the frame —
//! column means and stds, the oriented loadings, γ, M', and the min and max raw
//! score over the fitted rows. [`SafetyModel::score`] applies that frame to new rows:
//!
//! ```text
//! score = clip((raw − raw_min) / (raw_max − raw_min), 0, 1)
//! ```
//!
//! so a drone in open sky can score near 0 instead of being forced to 1 as in the
//! per-snapshot mode. A calibrated frame may replace the min–max by a monotone
//! piecewise-linear `score_map` ([`crate::safety::score_scale`]; fitted to danger
//! outcomes by the calibration flights of the simulation layer). A degenerate fitted range
//! (`raw_max − raw_min ≤ 1e-12·max(1, |raw_max|, |raw_min|)`) scores everything 0.

use crate::error::{FsapioError, Result};
use crate::matrix::RowMajorView;
use crate::safety::pca::{
    project, require_variance_threshold, standardise_row, PrincipalComponents, Standardisation,
};
use crate::safety::score_scale::Calibration;
use serde::{Deserialize, Serialize};

/// A fitted, frozen PCA frame that scores indicator rows in [0, 1].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SafetyModel {
    /// Number of indicator columns M.
    pub n_features: usize,
    /// The variance threshold μ used in the fit.
    pub variance_threshold: f64,
    /// Column means of the fitted rows.
    pub means: Vec<f64>,
    /// Column sample stds (ddof = 1) of the fitted rows.
    pub stds: Vec<f64>,
    /// γ_k of all M components, descending.
    pub explained_variance_ratio: Vec<f64>,
    /// The M' kept, oriented eigenvectors (each of length M).
    pub loadings: Vec<Vec<f64>>,
    /// Smallest raw score over the fitted rows.
    pub score_min: f64,
    /// Largest raw score over the fitted rows.
    pub score_max: f64,
    /// How the scale was set: `None` for the plain min–max of [`Self::fit`], else the
    /// [`Calibration`] that fitted it. Written as its name (`"min-max"`, or a
    /// [`Calibration`] name: [`Self::calibration_name`]); a frame written before this
    /// field existed reads as min–max.
    #[serde(default, with = "calibration_name")]
    pub calibration: Option<Calibration>,
    /// The monotone map raw → score as knots `[raw, score]` (raws strictly increasing,
    /// scores non-decreasing in [0, 1]), or empty for min–max
    /// ([`crate::safety::score_scale::apply_knots`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub score_map: Vec<[f64; 2]>,
    /// Danger-oriented weights w of the standardised row (length M): when present the
    /// raw score is `w · y'` instead of the γ-weighted PCA projection
    /// (a ridge-penalised logistic regression on danger, fitted by the danger-weighted
    /// calibration); empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub danger_weights: Vec<f64>,
    /// The names of the M columns the frame was fitted on, in order (for the frames
    /// fsapio calibrates: [`crate::safety::rows::row_names`]), or empty when unknown —
    /// a frame fitted on a bare matrix, or written before this field existed. When
    /// present, every entry point checks them against the scenario's columns
    /// (`simulation/frame/check.rs`): the width alone cannot tell two
    /// 10-column layouts apart.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub feature_names: Vec<String>,
    /// Which frame this is, for the people reading results: the general frame's name
    /// and version (`"general-1"`), `"scenario:NAME"` for a frame calibrated on the
    /// scenario NAME, or empty for a frame fitted on a matrix (shown as
    /// [`Self::display_name`]). It changes no score.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
}

/// The calibration name of a plain min–max frame.
pub const MIN_MAX: &str = "min-max";

/// The frame a run scores in when none is given (`safety.frame`, docs/method.md §2a
/// "The general frame").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrameChoice {
    /// The general frame shipped with fsapio, fitted once on a library of generated
    /// scenarios, when it fits the scenario's rows and parameters; otherwise, as
    /// [`FrameChoice::Scenario`].
    #[default]
    General,
    /// Calibrated on the scenario itself, as `safety.calibration` says.
    Scenario,
}

crate::error::named_choice!(FrameChoice, "safety.frame", { General => "general", Scenario => "scenario" });

/// The frame's `calibration` as JSON holds it: a name, [`MIN_MAX`] for none.
mod calibration_name {
    use super::{Calibration, MIN_MAX};
    use serde::{de::Error, Deserialize, Deserializer, Serializer};

    pub(super) fn serialize<S: Serializer>(value: &Option<Calibration>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(value.map_or(MIN_MAX, Calibration::as_str))
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Calibration>, D::Error> {
        let name = String::deserialize(d)?;
        if name == MIN_MAX {
            return Ok(None);
        }
        name.parse().map(Some).map_err(|_| {
            D::Error::custom(format!(
                "safety_model.calibration is {name:?}; known: {MIN_MAX}, {}",
                Calibration::NAMES.join(", ")
            ))
        })
    }
}

/// `Err(problem)` unless `names` are `m` distinct, non-empty (not blank) column names;
/// `problem` starts with `feature_names`.
fn feature_names_problem(names: &[String], m: usize) -> std::result::Result<(), String> {
    if names.len() != m {
        return Err(format!("feature_names has {} entries; n_features = {m} requires {m}", names.len()));
    }
    if let Some(j) = names.iter().position(|name| name.trim().is_empty()) {
        return Err(format!("feature_names[{j}] is empty; every column needs a name"));
    }
    if let Some(j) = (1..m).find(|&j| names[..j].contains(&names[j])) {
        return Err(format!("feature_names[{j}] = {:?} appears twice", names[j]));
    }
    Ok(())
}

impl SafetyModel {
    /// [`Self::fit`] that names the columns: `names` must be M distinct, non-empty
    /// names (the same rule as a frame's JSON), else [`FsapioError::Invalid`] naming
    /// `feature_names`.
    pub fn fit_named(y: RowMajorView<'_>, variance_threshold: f64, names: Vec<String>) -> Result<Self> {
        if let Err(problem) = feature_names_problem(&names, y.cols()) {
            let problem = problem.trim_start_matches("feature_names").trim_start().to_string();
            return Err(FsapioError::Invalid { name: "feature_names", problem });
        }
        Ok(Self::fit(y, variance_threshold)?.with_feature_names(names))
    }

    /// This frame with the names of its columns (see [`Self::feature_names`]); `names`
    /// must have [`Self::n_features`] entries (the callers pass the rows' own names).
    pub fn with_feature_names(mut self, names: Vec<String>) -> Self {
        debug_assert_eq!(names.len(), self.n_features);
        self.feature_names = names;
        self
    }

    /// Fits the frame on K ≥ 2 finite rows.
    pub fn fit(y: RowMajorView<'_>, variance_threshold: f64) -> Result<Self> {
        Self::fit_with_raw_scores(y, variance_threshold).map(|(model, _)| model)
    }

    /// Fits the frame and also returns the raw scores of the fitted rows.
    pub fn fit_with_raw_scores(y: RowMajorView<'_>, variance_threshold: f64) -> Result<(Self, Vec<f64>)> {
        require_variance_threshold(variance_threshold)?;
        if y.rows() < 2 {
            return Err(FsapioError::Invalid {
                name: "matrix",
                problem: format!("needs at least 2 rows to fit a safety model; got {}", y.rows()),
            });
        }
        if y.cols() == 0 {
            return Err(FsapioError::Invalid { name: "matrix", problem: "has no columns".into() });
        }
        y.require_finite("matrix")?;
        let (k, m) = (y.rows(), y.cols());
        let stats = Standardisation::fit(y);
        if let Some(j) = (0..m).find(|&j| !(stats.means[j].is_finite() && stats.stds[j].is_finite())) {
            return Err(FsapioError::Invalid {
                name: "matrix",
                problem: format!("column {j} is too large to standardise (its mean or spread overflows f64)"),
            });
        }
        let mut standardised = vec![0.0; k * m];
        for i in 0..k {
            stats.apply(y.row(i), &mut standardised[i * m..(i + 1) * m]);
        }
        let pcs = PrincipalComponents::fit(&standardised, k, m, variance_threshold)?;
        let raw: Vec<f64> = standardised.chunks_exact(m).map(|row| pcs.raw_score(row)).collect();
        let score_min = raw.iter().copied().fold(f64::INFINITY, f64::min);
        let score_max = raw.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let model = Self {
            n_features: m,
            variance_threshold,
            means: stats.means,
            stds: stats.stds,
            explained_variance_ratio: pcs.explained_variance_ratio,
            loadings: pcs.loadings,
            score_min,
            score_max,
            calibration: None,
            score_map: Vec::new(),
            danger_weights: Vec::new(),
            feature_names: Vec::new(),
            name: String::new(),
        };
        Ok((model, raw))
    }

    /// This frame named `name` (see [`Self::name`]).
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// [`Self::name`], or `"fitted"` for a frame without one.
    pub fn display_name(&self) -> &str {
        if self.name.is_empty() {
            "fitted"
        } else {
            &self.name
        }
    }

    /// The name of [`Self::calibration`]: [`MIN_MAX`] or the [`Calibration`]'s.
    pub fn calibration_name(&self) -> &'static str {
        self.calibration.map_or(MIN_MAX, Calibration::as_str)
    }

    /// Number of kept components M'.
    pub fn n_components(&self) -> usize {
        self.loadings.len()
    }

    /// The raw (un-normalised) score of one row of M indicators; `scratch` (length
    /// M) is overwritten, so a hot loop allocates nothing.
    pub fn raw_score_with(&self, row: &[f64], scratch: &mut [f64]) -> f64 {
        standardise_row(&self.means, &self.stds, row, scratch);
        if !self.danger_weights.is_empty() {
            return self.danger_weights.iter().zip(scratch.iter()).map(|(w, y)| w * y).sum();
        }
        project(&self.loadings, &self.explained_variance_ratio, scratch)
    }

    /// The score in [0, 1] of one row of M indicators (see [`Self::raw_score_with`]).
    pub fn score_row_with(&self, row: &[f64], scratch: &mut [f64]) -> f64 {
        self.normalise(self.raw_score_with(row, scratch))
    }

    /// Maps a raw score into [0, 1]: through the score map when there is one, else
    /// with the fitted min and max (clipped).
    pub fn normalise(&self, raw: f64) -> f64 {
        if !self.score_map.is_empty() {
            return crate::safety::score_scale::apply_knots(&self.score_map, raw);
        }
        let range = self.score_max - self.score_min;
        let scale = self.score_max.abs().max(self.score_min.abs()).max(1.0);
        if range <= 1e-12 * scale {
            0.0
        } else {
            ((raw - self.score_min) / range).clamp(0.0, 1.0)
        }
    }

    /// Scores K rows of M indicators in the frozen frame.
    pub fn score(&self, y: RowMajorView<'_>) -> Result<Vec<f64>> {
        if y.cols() != self.n_features {
            return Err(FsapioError::Shape {
                name: "matrix",
                found: format!("({}, {})", y.rows(), y.cols()),
                expected: format!("(K, {}) as in the fit", self.n_features),
            });
        }
        y.require_finite("matrix")?;
        let mut scratch = vec![0.0; self.n_features];
        Ok((0..y.rows()).map(|i| self.score_row_with(y.row(i), &mut scratch)).collect())
    }

    /// Serialises the frame to JSON; floats are written so that they read back exactly.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a SafetyModel of finite floats always serialises")
    }

    /// Reads a frame written by [`Self::to_json`], checking its consistency.
    pub fn from_json(json: &str) -> Result<Self> {
        let model: Self = serde_json::from_str(json).map_err(|e| FsapioError::ModelJson(e.to_string()))?;
        model.check_consistency()?;
        Ok(model)
    }

    /// Every field of a frame read from JSON, checked against what [`Self::fit`] and
    /// the calibrations write (module docs of [`crate::safety::pca`]); the first
    /// problem becomes [`FsapioError::ModelJson`] naming `safety_model.FIELD`:
    ///
    /// * `n_features` M ≥ 1; `means`, `stds`, `explained_variance_ratio` of length M;
    ///   every number finite, `stds` ≥ 0;
    /// * γ (`explained_variance_ratio`) each in [0, 1], descending, summing to 1 within
    ///   [`RATIO_SUM_TOLERANCE`] — or all 0 with no loadings, the frame of rows that do
    ///   not differ;
    /// * `loadings`: exactly the M' vectors the fit keeps for these γ and μ (the
    ///   smallest M' with γ₁ + … + γ_M' ≥ μ), each of length M, of unit length and
    ///   mutually orthogonal within [`LOADING_TOLERANCE`];
    /// * `score_min` ≤ `score_max` with a finite difference (equal is what a fit on
    ///   rows that do not differ writes: every score is then 0);
    /// * `danger_weights` empty or M numbers of magnitude ≤ [`MAX_DANGER_WEIGHT`];
    ///   `score_map` knots with strictly increasing raws (finite differences) and
    ///   non-decreasing scores in [0, 1]; μ in (0, 1] (an unknown `calibration` name is
    ///   refused while reading);
    /// * `feature_names` absent (empty) or M distinct, non-empty names.
    fn check_consistency(&self) -> Result<()> {
        let bad = |problem: String| Err(FsapioError::ModelJson(format!("safety_model.{problem}")));
        let m = self.n_features;
        if m == 0 {
            return bad("n_features must be at least 1; got 0".into());
        }
        if !self.feature_names.is_empty() {
            if let Err(problem) = feature_names_problem(&self.feature_names, m) {
                return bad(problem);
            }
        }
        for (name, values) in [
            ("means", &self.means),
            ("stds", &self.stds),
            ("explained_variance_ratio", &self.explained_variance_ratio),
        ] {
            if values.len() != m {
                return bad(format!("{name} has {} entries; n_features = {m} requires {m}", values.len()));
            }
            if let Some(j) = values.iter().position(|x| !x.is_finite()) {
                return bad(format!("{name}[{j}] is {}; every number must be finite", values[j]));
            }
        }
        if let Some(j) = self.stds.iter().position(|s| *s < 0.0) {
            return bad(format!("stds[{j}] is {}; a standard deviation is >= 0", self.stds[j]));
        }
        require_variance_threshold(self.variance_threshold).map_err(|_| {
            FsapioError::ModelJson(format!(
                "safety_model.variance_threshold must be in (0, 1]; got {}",
                self.variance_threshold
            ))
        })?;
        let ratios = &self.explained_variance_ratio;
        if let Some(j) = ratios.iter().position(|g| !(0.0..=1.0).contains(g)) {
            return bad(format!("explained_variance_ratio[{j}] is {}; a ratio is in [0, 1]", ratios[j]));
        }
        if let Some(j) = ratios.windows(2).position(|w| w[1] > w[0]) {
            return bad(format!(
                "explained_variance_ratio must be in descending order; entry {} ({}) exceeds entry {j} ({})",
                j + 1,
                ratios[j + 1],
                ratios[j]
            ));
        }
        let total: f64 = ratios.iter().sum();
        let degenerate = total == 0.0 && self.loadings.is_empty();
        if !degenerate && (total - 1.0).abs() > RATIO_SUM_TOLERANCE {
            return bad(format!(
                "explained_variance_ratio sums to {total}; the ratios of a fit sum to 1 (within {RATIO_SUM_TOLERANCE:e})"
            ));
        }
        let kept = if degenerate { 0 } else { kept_components(ratios, self.variance_threshold) };
        if self.loadings.len() != kept {
            return bad(format!(
                "loadings has {} vectors; explained_variance_ratio and variance_threshold = {} keep {kept} components",
                self.loadings.len(),
                self.variance_threshold
            ));
        }
        for (k, v) in self.loadings.iter().enumerate() {
            if v.len() != m {
                return bad(format!("loadings[{k}] has {} entries; n_features = {m} requires {m}", v.len()));
            }
            if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                return bad(format!("loadings[{k}][{j}] is {}; every number must be finite", v[j]));
            }
            for (l, w) in self.loadings[..=k].iter().enumerate() {
                let dot: f64 = v.iter().zip(w).map(|(a, b)| a * b).sum();
                let expected = if l == k { 1.0 } else { 0.0 };
                if (dot - expected).abs() > LOADING_TOLERANCE {
                    return bad(if l == k {
                        format!("loadings[{k}] has length {}; loadings are unit vectors (within {LOADING_TOLERANCE:e})", dot.sqrt())
                    } else {
                        format!("loadings[{l}] · loadings[{k}] = {dot}; loadings are orthogonal (within {LOADING_TOLERANCE:e})")
                    });
                }
            }
        }
        // A column the fit found constant (std ≤ 1e-12·|mean|) is standardised to 0, so no
        // kept loading with γ > 0 weighs it; one that does belongs to a frame whose std
        // was edited (a std set to 0 silently drops that indicator from every score).
        for j in (0..m).filter(|&j| !crate::safety::pca::informative(self.means[j], self.stds[j])) {
            let weighs = |k: &usize| {
                ratios.get(*k).is_some_and(|g| *g > 0.0)
                    && self.loadings[*k][j].abs() > CONSTANT_WEIGHT_TOLERANCE
            };
            if let Some(k) = (0..self.loadings.len()).find(weighs) {
                return bad(format!(
                    "stds[{j}] = {} makes column {j} constant (standardised to 0), but loadings[{k}][{j}] = {} \
                     weighs it; a fitted frame gives a constant column no weight",
                    self.stds[j], self.loadings[k][j]
                ));
            }
        }
        let (low, high) = (self.score_min, self.score_max);
        if !(low.is_finite() && high.is_finite() && low <= high && (high - low).is_finite()) {
            return bad(format!(
                "score_min = {low} and score_max = {high} must be finite, score_min <= score_max, with a finite difference"
            ));
        }
        if !(self.danger_weights.is_empty() || self.danger_weights.len() == m)
            || self.danger_weights.iter().any(|w| w.is_nan() || w.abs() > MAX_DANGER_WEIGHT)
        {
            return bad(format!(
                "danger_weights must be empty or {m} numbers of magnitude at most {MAX_DANGER_WEIGHT:e}"
            ));
        }
        let map = &self.score_map;
        if map.iter().flatten().any(|x| !x.is_finite())
            || map.iter().any(|[_, s]| !(0.0..=1.0).contains(s))
            || map
                .windows(2)
                .any(|w| !(w[1][0] > w[0][0] && (w[1][0] - w[0][0]).is_finite()) || w[1][1] < w[0][1])
        {
            return bad("score_map must be finite knots [raw, score] with strictly increasing raws and non-decreasing scores in [0, 1]".into());
        }
        Ok(())
    }
}

/// Tolerance on Σγ = 1 for a frame read from JSON (a fit's ratios sum to 1 within
/// M·2⁻⁵², a hand-edited file written with six decimals within 1e-6·M).
pub const RATIO_SUM_TOLERANCE: f64 = 1e-5;
/// The largest weight a loading of a frame read from JSON may give a constant column
/// (a fit's is ~1e-16: the standardised column is exactly 0).
const CONSTANT_WEIGHT_TOLERANCE: f64 = 1e-6;

/// Tolerance on |v| = 1 and vᵢ·vⱼ = 0 of the loadings of a frame read from JSON.
pub const LOADING_TOLERANCE: f64 = 1e-6;
/// The largest danger weight a frame read from JSON may hold: the weights multiply
/// standardised indicators (a few units), so a larger weight is a corrupted file,
/// and 1e300 would overflow the raw score to ±inf.
pub const MAX_DANGER_WEIGHT: f64 = 1e100;

/// M′ of step 3 of [`crate::safety::pca`]: the smallest count whose cumulative ratio
/// reaches μ (1e-12 slack), all M when none does — the rule [`SafetyModel::fit`] keeps by.
fn kept_components(ratios: &[f64], variance_threshold: f64) -> usize {
    let mut cumulative = 0.0;
    for (c, ratio) in ratios.iter().enumerate() {
        cumulative += ratio;
        if cumulative >= variance_threshold - crate::safety::pca::THRESHOLD_SLACK {
            return c + 1;
        }
    }
    ratios.len()
}

/// The per-snapshot safety score (docs/method.md §2 steps 1–6 on `y` itself): K scores in
/// [0, 1], min–max normalised over the rows of `y`.
///
/// A single row (K = 1) has no spread and scores 0; K = 0 gives an empty vector. All
/// scores are 0 when the rows do not differ. Note that for K ≥ 2 distinct rows one
/// drone always scores 0 and one 1, whatever the danger: use a frozen
/// [`SafetyModel`] to compare across snapshots.
pub fn pca_score(y: RowMajorView<'_>, variance_threshold: f64) -> Result<Vec<f64>> {
    require_variance_threshold(variance_threshold)?;
    y.require_finite("matrix")?;
    if y.rows() < 2 {
        return Ok(vec![0.0; y.rows()]);
    }
    let (model, raw) = SafetyModel::fit_with_raw_scores(y, variance_threshold)?;
    Ok(raw.into_iter().map(|r| model.normalise(r)).collect())
}
