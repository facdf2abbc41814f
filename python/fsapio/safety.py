"""The composite safety score (PCA, docs/method.md §2) and the safety zones."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float, as_float_array
from fsapio.indicators import INDICATOR_NAMES, OBSTACLE_INDICATOR_NAMES

#: Zone codes returned by [`zones`][fsapio.zones].
SAFE, ALERT, HIGH_RISK = 0, 1, 2


def pca_score(matrix: ArrayLike, variance_threshold: float = 0.9) -> NDArray[np.float64]:
    """The per-snapshot safety score of each row of a (K, M) indicator matrix.

    docs/method.md §2 steps 1–6 on ``matrix`` itself: standardise (ddof = 1; constant columns
    to 0), eigen-decompose the covariance, keep the smallest number of components whose
    explained variance reaches ``variance_threshold``, orient them so that a higher score
    means more danger, project all M columns, weight by the explained variance, and min–max
    the result to [0, 1].

    With two or more distinct rows one row always scores 0 and one 1; use
    [`SafetyModel`][fsapio.SafetyModel] to score snapshots in a common, frozen frame.

    Parameters
    ----------
    matrix
        (K, M) indicator rows, finite.
    variance_threshold
        The share of the variance the kept components explain, in (0, 1].

    Returns
    -------
    numpy.ndarray
        (K,) scores in [0, 1]; K = 1 scores ``[0.0]`` and K = 0 gives an empty array.

    Raises
    ------
    ValueError
        A matrix that is not 2-D or not finite, or a threshold out of range, naming it.

    Examples
    --------
    >>> import numpy as np, fsapio
    >>> rows = np.random.default_rng(0).random((50, 8))
    >>> scores = fsapio.pca_score(rows)
    >>> float(scores.min()), float(scores.max())
    (0.0, 1.0)
    """
    return _fsapio.pca_score(
        as_float_array(matrix, "matrix"),
        as_float(variance_threshold, "variance_threshold"),
    )


class SafetyModel:
    """A frozen PCA frame: fitted once on pooled indicator rows, then used to score new rows
    on a common scale (docs/method.md §2, "why both").

    ``score = clip((raw − score_min) / (score_max − score_min), 0, 1)`` where ``raw`` is the
    γ-weighted projection in the fitted frame and ``score_min`` / ``score_max`` are the
    extreme raw scores of the fitted rows. A frame calibrated on danger
    (``safety.calibration``, docs/zones.md) replaces the min–max by a monotone
    [`score_map`][fsapio.SafetyModel.score_map] and, for ``"danger-weighted"``, the
    projection by [`danger_weights`][fsapio.SafetyModel.danger_weights];
    [`describe`][fsapio.SafetyModel.describe] prints all of it.

    Build one with [`fit`][fsapio.SafetyModel.fit] or
    [`from_json`][fsapio.SafetyModel.from_json], or take a run's
    (``SimResult.safety_model``).

    Parameters
    ----------
    native
        The compiled frame (``fsapio._fsapio.SafetyModel``) this object wraps.

    Examples
    --------
    >>> import numpy as np, fsapio
    >>> rows = np.random.default_rng(0).random((50, 8))
    >>> frame = fsapio.SafetyModel.fit(rows, feature_names=fsapio.INDICATOR_NAMES)
    >>> frame.score(rows[:3]).shape
    (3,)
    >>> fsapio.SafetyModel.from_json(frame.to_json()).feature_names == frame.feature_names
    True
    """

    __slots__ = ("_native",)

    def __init__(self, native: _fsapio.SafetyModel) -> None:
        if not isinstance(native, _fsapio.SafetyModel):
            raise TypeError("use SafetyModel.fit(matrix) or SafetyModel.from_json(text)")
        self._native = native

    @classmethod
    def fit(
        cls,
        matrix: ArrayLike,
        variance_threshold: float = 0.9,
        *,
        feature_names: Sequence[str] | None = None,
    ) -> SafetyModel:
        """Fits the frame on a (K, M) matrix with K ≥ 2 finite rows.

        Parameters
        ----------
        matrix
            (K, M) indicator rows, K ≥ 2, finite.
        variance_threshold
            The share of the variance the kept components explain, in (0, 1].
        feature_names
            M distinct non-empty strings, e.g. [`fsapio.INDICATOR_NAMES`][fsapio.INDICATOR_NAMES]
            for rows of [`fsapio.indicators`][fsapio.indicators]: stored in the frame
            ([`feature_names`][fsapio.SafetyModel.feature_names], the JSON) and checked wherever
            the frame is used; without it only the width is.

        Returns
        -------
        SafetyModel
            The fitted frame.

        Raises
        ------
        ValueError
            Fewer than 2 rows, non-finite values, a threshold out of range or names that do
            not match the width; each names the argument.
        """
        names = None if feature_names is None else _feature_names(feature_names)
        return cls(
            _fsapio.SafetyModel.fit(
                as_float_array(matrix, "matrix"),
                as_float(variance_threshold, "variance_threshold"),
                names,
            )
        )

    def score(self, matrix: ArrayLike) -> NDArray[np.float64]:
        """Scores the rows of a (K, M) matrix in the frozen frame, clipped to [0, 1].

        Parameters
        ----------
        matrix
            (K, M) indicator rows of the frame's width M, finite.

        Returns
        -------
        numpy.ndarray
            (K,) scores in [0, 1].
        """
        return self._native.score(as_float_array(matrix, "matrix"))

    def to_json(self) -> str:
        """The frame as JSON; [`from_json`][fsapio.SafetyModel.from_json] reads it back exactly.

        Returns
        -------
        str
            JSON text.
        """
        return self._native.to_json()

    @classmethod
    def from_json(cls, text: str) -> SafetyModel:
        """Reads a frame written by [`to_json`][fsapio.SafetyModel.to_json] (checked for
        consistency).

        Parameters
        ----------
        text
            The JSON text.

        Returns
        -------
        SafetyModel
            The frame.

        Raises
        ------
        SafetyModelJsonError
            Text that does not parse or a field that is inconsistent, naming
            ``safety_model.FIELD``.
        """
        if not isinstance(text, str):
            raise TypeError(f"text must be a str; got {type(text).__name__}")
        return cls(_fsapio.SafetyModel.from_json(text))

    @property
    def n_features(self) -> int:
        """Number of indicator columns M."""
        return self._native.n_features

    @property
    def n_components(self) -> int:
        """Number of kept components M'."""
        return self._native.n_components

    @property
    def variance_threshold(self) -> float:
        """The explained-variance threshold μ of the fit."""
        return self._native.variance_threshold

    @property
    def means(self) -> NDArray[np.float64]:
        """(M,) column means of the fitted rows."""
        return self._native.means

    @property
    def stds(self) -> NDArray[np.float64]:
        """(M,) column sample standard deviations (ddof = 1) of the fitted rows."""
        return self._native.stds

    @property
    def explained_variance_ratio(self) -> NDArray[np.float64]:
        """(M,) explained-variance ratios γ of all components, descending."""
        return self._native.explained_variance_ratio

    @property
    def loadings(self) -> NDArray[np.float64]:
        """(M, n_components): the kept, oriented eigenvectors as columns."""
        return self._native.loadings

    @property
    def score_min(self) -> float:
        """Smallest raw score over the fitted rows."""
        return self._native.score_min

    @property
    def score_max(self) -> float:
        """Largest raw score over the fitted rows."""
        return self._native.score_max

    @property
    def calibration(self) -> str:
        """How the score scale was set: ``"min-max"`` ([`fit`][fsapio.SafetyModel.fit], and frames
        written before calibrations had names), ``"apf-range"``, ``"danger-anchored"`` or
        ``"danger-weighted"`` (``safety.calibration``; docs/zones.md)."""
        return self._native.calibration

    @property
    def name(self) -> str:
        """Which frame this is: the general frame's name and version (``"general-1"``,
        [`fsapio.general_frame`][fsapio.general_frame]), ``"scenario:NAME"`` for a frame calibrated
        on the scenario NAME ([`fsapio.calibrate`][fsapio.calibrate]), or ``"fitted"``
        ([`fit`][fsapio.SafetyModel.fit]). Stored in the JSON; it changes no score."""
        return self._native.name

    def with_name(self, name: str) -> SafetyModel:
        """This frame under another [`name`][fsapio.SafetyModel.name] (the same scores).

        Parameters
        ----------
        name
            The new name.

        Returns
        -------
        SafetyModel
            A copy named ``name``.

        Raises
        ------
        TypeError
            ``name`` is not a str.
        """
        if not isinstance(name, str):
            raise TypeError(f"name must be a str; got {type(name).__name__}")
        return SafetyModel(self._native.with_name(name))

    @property
    def feature_names(self) -> tuple[str, ...]:
        """The names of the columns the frame was fitted on, in order — for the frames
        fsapio calibrates, [`fsapio.INDICATOR_NAMES`][fsapio.INDICATOR_NAMES], with obstacles the
        two obstacle columns, then the closest-approach columns (``safety.columns``) — or ``()``
        when unknown (a frame fitted on a bare matrix, or written before frames stored names). When
        present, every simulation, evaluation and frame assessment checks them against its
        scenario's columns (an ``InvalidArgumentError`` naming ``safety_model``); otherwise only the
        width is checked."""
        return tuple(self._native.feature_names)

    @property
    def score_map(self) -> NDArray[np.float64]:
        """(K, 2) knots ``[raw, score]`` of the monotone piecewise-linear map from the
        raw score to [0, 1] (clipped outside); empty (0, 2) for min–max."""
        return self._native.score_map

    @property
    def danger_weights(self) -> NDArray[np.float64]:
        """(M,) danger-oriented weights w: when not empty the raw score is ``w · y'``
        (``y'`` the standardised row) instead of the γ-weighted PCA projection."""
        return self._native.danger_weights

    def raw_score(self, matrix: ArrayLike) -> NDArray[np.float64]:
        """The raw (un-normalised) scores of the rows of a (K, M) matrix.

        Parameters
        ----------
        matrix
            (K, M) indicator rows of the frame's width M, finite.

        Returns
        -------
        numpy.ndarray
            (K,) raw scores (before the min–max or the score map).
        """
        return self._native.raw_score(as_float_array(matrix, "matrix"))

    def describe(self) -> str:
        """A few lines for a person: calibration, components, explained variance, the
        weight of each indicator in the raw score, and the map's knots.

        Returns
        -------
        str
            The text, one item a line.
        """
        names = (
            list(self.feature_names)
            or [
                *INDICATOR_NAMES,
                *OBSTACLE_INDICATOR_NAMES,
                *(f"column {j}" for j in range(10, self.n_features)),
            ][: self.n_features]
        )
        gamma = self.explained_variance_ratio
        if len(self.danger_weights):
            weights, kind = self.danger_weights, "danger weights w"
        else:
            weights = self.loadings @ gamma[: self.n_components]
            kind = "PCA weights Σ γ_k v_k"
        lines = [
            f"frame {self.name}; calibration {self.calibration}; {self.n_components} of "
            f"{self.n_features} "
            f"components kept (explained variance {gamma[: self.n_components].sum():.3f})",
            f"raw score = {kind} · standardised row:",
            *(f"  {name:28s} {w:+.4f}" for name, w in zip(names, weights, strict=True)),
        ]
        if len(self.score_map):
            knots = ", ".join(f"{r:.4g} → {s:g}" for r, s in self.score_map)
            lines.append(f"score map (raw → score): {knots}")
        else:
            lines.append(
                f"score = min–max of raw over [{self.score_min:.4g}, {self.score_max:.4g}]"
            )
        return "\n".join(lines)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SafetyModel) and self.to_json() == other.to_json()

    def __hash__(self) -> int:
        return hash(self.to_json())

    def __reduce__(self) -> tuple[object, tuple[str]]:
        return (SafetyModel.from_json, (self.to_json(),))

    def __repr__(self) -> str:
        return (
            f"SafetyModel(name={self.name!r}, n_features={self.n_features}, "
            f"n_components={self.n_components}, variance_threshold={self.variance_threshold}, "
            f"calibration={self.calibration!r})"
        )


def zones(scores: ArrayLike, theta1: float = 0.3, theta2: float = 0.7) -> NDArray[np.int8]:
    """Zone codes of 1-D safety scores: 0 safe (score ≤ θ1), 1 alert, 2 high-risk
    (score ≥ θ2).

    Parameters
    ----------
    scores
        (K,) safety scores.
    theta1
        θ1, the safe zone's upper bound; 0 ≤ θ1 < θ2.
    theta2
        θ2, the high-risk zone's lower bound; θ2 ≤ 1.

    Returns
    -------
    numpy.ndarray
        (K,) int8 zone codes.

    Raises
    ------
    ValueError
        A NaN score, or thresholds out of order or out of [0, 1].

    Examples
    --------
    >>> import fsapio
    >>> fsapio.zones([0.1, 0.3, 0.5, 0.7, 0.9]).tolist()
    [0, 0, 1, 2, 2]
    """
    return _fsapio.zones(
        as_float_array(scores, "scores"),
        as_float(theta1, "theta1"),
        as_float(theta2, "theta2"),
    )


def _feature_names(names: object) -> list[str]:
    """``names`` as a list of str, else a ``TypeError`` naming it (the core checks that
    there is one per column, none blank, no two alike)."""
    if isinstance(names, str) or not isinstance(names, Sequence):
        raise TypeError(f"feature_names must be a sequence of str; got {type(names).__name__}")
    listed = list(names)
    for name in listed:
        if not isinstance(name, str):
            raise TypeError(f"feature_names must hold str; got {type(name).__name__}")
    return listed
