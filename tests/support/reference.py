"""Independent NumPy reference for fsapio's safety indicators and PCA score.

Written from docs/method.md §1-§2 only; this module never imports fsapio. Two implementations of
the indicators live here:

* :func:`reference_indicators` — a plain per-drone loop that reads like the table of
  docs/method.md §1;
* :func:`vectorised_indicators` — dense NxN NumPy arrays, no Python loop over drones
  (used by the benchmarks), checked against the loop in ``test_reference.py``.

Conventions (docs/method.md §1 and the binding contract):

* ``N_i = { j ≠ i : d_ij² ≤ R² }`` with ``d_ij²`` finite; squared distances are compared
  with ``R²`` so a neighbour placed exactly at distance R along an axis is included.
* Every ``1/d`` uses ``d_eff = max(d, 0.1 m)``; unit directions use the true d and are the
  zero vector when d == 0.
* ``max_neighbors = k`` keeps each drone's k nearest (by d², ties by lower index); every
  indicator of drone i uses its capped list, and clustering's ``h ∈ N_j`` uses j's.

Barrat clustering in matrix form. With A the (possibly asymmetric, when capped) 0/1
adjacency, ``A_ij = 1`` iff ``j ∈ N_i``, and ``W = A ⊙ w`` (``w_ij = 1/d_eff``)::

    numerator_i = Σ_{j,h} (W_ij + W_ih)/2 · A_ij A_ih A_jh
                = ½ [ Σ_j W_ij (A Aᵀ)_ij + Σ_h W_ih (A A)_ih ]

because ``Σ_h A_ih A_jh = (A Aᵀ)_ij`` and ``Σ_j A_ij A_jh = (A A)_ih``; ``j ≠ h`` is
automatic since ``A_jj = 0``. For a symmetric A both halves equal ``(W ⊙ A²).sum(1)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

INDICATOR_NAMES = (
    "approach_rate",
    "potential_energy",
    "repulsive_force",
    "max_repulsive_force",
    "degree",
    "weighted_degree",
    "strength",
    "clustering",
)
DISTANCE_FLOOR = 0.1  # m; every 1/d uses max(d, DISTANCE_FLOOR)
CONSTANT_COLUMN_RTOL = 1e-12  # std ≤ this · |mean| ⇒ constant column (scale-free)
THRESHOLD_SLACK = 1e-12  # cumulative gamma ≥ μ - slack keeps enough components
ORIENTATION_TOL = 1e-9  # |Σ v| ≤ this ⇒ orient by the largest-magnitude component
DEGENERATE_RANGE_RTOL = 1e-12  # max - min ≤ this · max(1, |max|, |min|) ⇒ all scores 0


def _as_formation(positions, velocities):
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    velocities = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
    if positions.shape != velocities.shape:
        raise ValueError("positions and velocities must have the same shape")
    return positions, velocities


def squared_distances(positions):
    """NxN matrix of ``|p_i - p_j|²`` summed as dx² + dy² + dz² (symmetric bit-for-bit)."""
    diff = positions[:, None, :] - positions[None, :, :]
    return diff[..., 0] * diff[..., 0] + diff[..., 1] * diff[..., 1] + diff[..., 2] * diff[..., 2]


def neighbour_lists(positions, perception_radius=300.0, max_neighbors=None):
    """Sorted index arrays ``N_i`` (capped to the k nearest, ties by lower index)."""
    d2 = squared_distances(positions)
    radius_sq = perception_radius * perception_radius
    lists = []
    for i in range(len(positions)):
        candidates = [
            j
            for j in range(len(positions))
            if j != i and np.isfinite(d2[i, j]) and d2[i, j] <= radius_sq
        ]
        if max_neighbors is not None:
            candidates = sorted(candidates, key=lambda j: (d2[i, j], j))[:max_neighbors]
        lists.append(np.array(sorted(candidates), dtype=np.int64))
    return lists


def _formation_values(columns, n):
    return {
        "max_potential_energy": float(columns["potential_energy"].max()) if n else 0.0,
        "mean_clustering": float(columns["clustering"].mean()) if n else 0.0,
    }


def reference_indicators(
    positions,
    velocities,
    perception_radius=300.0,
    tau=2.0,
    k_r=15.0,
    d0=200.0,
    max_neighbors=None,
):
    """Per-drone loop over docs/method.md §1's table; returns the 8 columns and 2
    formation floats."""
    p, v = _as_formation(positions, velocities)
    n = len(p)
    d2 = squared_distances(p)
    lists = neighbour_lists(p, perception_radius, max_neighbors)
    members = [set(nbrs.tolist()) for nbrs in lists]
    columns = {name: np.zeros(n) for name in INDICATOR_NAMES}
    for i in range(n):
        nbrs = lists[i]
        if len(nbrs) == 0:
            continue
        closing_speeds, magnitudes = [], []
        energy, weighted, force = 0.0, 0.0, np.zeros(3)
        weight = {}
        for j in nbrs:
            d = float(np.sqrt(d2[i, j]))
            d_eff = max(d, DISTANCE_FLOOR)
            weight[j] = 1.0 / d_eff
            closing_speeds.append(0.0 if d == 0.0 else float(np.dot(v[i] - v[j], p[j] - p[i])) / d)
            energy += max(1.0 / d_eff - 1.0 / perception_radius, 0.0) ** tau
            weighted += 1.0 / d_eff
            if d < d0:
                magnitude = k_r * (1.0 / d_eff - 1.0 / d0) / d_eff**2
                magnitudes.append(magnitude)
                if d > 0.0:
                    force += magnitude * (p[i] - p[j]) / d
        k = len(nbrs)
        columns["approach_rate"][i] = max(closing_speeds)
        columns["potential_energy"][i] = energy
        columns["repulsive_force"][i] = float(np.linalg.norm(force))
        columns["max_repulsive_force"][i] = max(magnitudes) if magnitudes else 0.0
        columns["degree"][i] = k
        columns["weighted_degree"][i] = weighted
        columns["strength"][i] = weighted / n
        if k >= 2:
            triangle_weight = sum(
                (weight[j] + weight[h]) / 2.0
                for j in nbrs
                for h in nbrs
                if h != j and h in members[j]
            )
            columns["clustering"][i] = triangle_weight / (weighted * (k - 1))
    return {**columns, **_formation_values(columns, n)}


def _capped_adjacency(adjacency, d2, max_neighbors):
    """Keep each row's ``max_neighbors`` smallest d² (stable argsort ⇒ ties by lower index)."""
    n = len(adjacency)
    keys = np.where(adjacency, d2, np.inf)
    order = np.argsort(keys, axis=1, kind="stable")
    rank = np.empty_like(order)
    np.put_along_axis(rank, order, np.broadcast_to(np.arange(n), (n, n)), axis=1)
    return adjacency & (rank < max_neighbors)


def vectorised_indicators(
    positions,
    velocities,
    perception_radius=300.0,
    tau=2.0,
    k_r=15.0,
    d0=200.0,
    max_neighbors=None,
):
    """Same result as :func:`reference_indicators`, with dense NxN arrays and no drone loop."""
    p, v = _as_formation(positions, velocities)
    n = len(p)
    offset = p[None, :, :] - p[:, None, :]  # offset[i, j] = p_j - p_i
    d2 = offset[..., 0] * offset[..., 0] + offset[..., 1] * offset[..., 1]
    d2 = d2 + offset[..., 2] * offset[..., 2]
    adjacency = np.isfinite(d2) & (d2 <= perception_radius * perception_radius)
    np.fill_diagonal(adjacency, False)
    if max_neighbors is not None:
        adjacency = _capped_adjacency(adjacency, d2, max_neighbors)
    d = np.sqrt(d2)
    # 1/d for the unit directions (true d), 0 where d == 0 so the direction is the zero vector
    inverse_true = np.divide(1.0, d, out=np.zeros_like(d), where=d > 0.0)
    inverse = 1.0 / np.maximum(d, DISTANCE_FLOOR)
    degree = adjacency.sum(axis=1).astype(np.float64)
    has_neighbours = degree > 0

    relative_velocity = v[:, None, :] - v[None, :, :]
    closing = np.einsum("ijk,ijk->ij", relative_velocity, offset) * inverse_true
    approach = np.max(closing, axis=1, where=adjacency, initial=-np.inf)
    approach = np.where(has_neighbours, approach, 0.0)

    energy_terms = np.maximum(inverse - 1.0 / perception_radius, 0.0) ** tau
    energy = np.where(adjacency, energy_terms, 0.0).sum(axis=1)
    weighted = np.where(adjacency, inverse, 0.0).sum(axis=1)

    repelling = adjacency & (d < d0)
    magnitude = np.where(repelling, k_r * (inverse - 1.0 / d0) * inverse**2, 0.0)
    # Σ_j magnitude_ij (p_i - p_j)/d_ij = -Σ_j (magnitude_ij / d_ij) offset_ij
    force = np.linalg.norm(np.einsum("ij,ijk->ik", -magnitude * inverse_true, offset), axis=1)
    max_magnitude = np.max(magnitude, axis=1, where=repelling, initial=-np.inf)
    max_magnitude = np.where(repelling.any(axis=1), max_magnitude, 0.0)

    a = adjacency.astype(np.float64)
    w = a * inverse
    numerator = 0.5 * ((w * (a @ a.T)).sum(axis=1) + (w * (a @ a)).sum(axis=1))
    denominator = weighted * (degree - 1.0)
    clustering = np.divide(numerator, denominator, out=np.zeros(n), where=degree >= 2)

    columns = {
        "approach_rate": approach,
        "potential_energy": energy,
        "repulsive_force": force,
        "max_repulsive_force": max_magnitude,
        "degree": degree,
        "weighted_degree": weighted,
        "strength": weighted / n if n else weighted,
        "clustering": clustering,
    }
    return {**columns, **_formation_values(columns, n)}


def indicator_matrix(result):
    """(N, 8) matrix of a result dict, columns in INDICATOR_NAMES order."""
    return np.column_stack([result[name] for name in INDICATOR_NAMES]).reshape(-1, 8)


# --------------------------------------------------------------------------- PCA (§2)


@dataclass(frozen=True)
class ReferenceModel:
    """Frozen PCA frame of docs/method.md §2 (the reference counterpart of SafetyModel)."""

    means: np.ndarray
    stds: np.ndarray
    constant: np.ndarray  # bool mask of columns standardised to 0
    loadings: np.ndarray  # (M, M') oriented eigenvectors as columns
    explained_variance_ratio: np.ndarray  # (M,) descending
    n_components: int
    raw_scores: np.ndarray  # (K,) raw scores of the fitted rows
    score_min: float
    score_max: float
    degenerate: bool  # all λ = 0 or max - min negligible ⇒ every score is 0
    scores: np.ndarray  # (K,) min-max normalised fitted scores
    # A danger-calibrated frame (docs/method.md §2a): the raw score is ``standardised @ weights``
    # when weights are given, and the score is the piecewise-linear map through the
    # knots ``[raw, score]`` (constant beyond the end knots) instead of min-max.
    danger_weights: np.ndarray = field(default_factory=lambda: np.zeros(0))
    score_map: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


def constant_columns(means, stds):
    return stds <= CONSTANT_COLUMN_RTOL * np.abs(means)


def standardise(matrix, means, stds, constant):
    safe = np.where(constant, 1.0, stds)
    return np.where(constant, 0.0, (matrix - means) / safe)


def orient(vector):
    """Flip so the components sum to ≥ 0; near-zero sum ⇒ largest-magnitude entry > 0,
    magnitudes within 1e-9 of the largest counting as tied (the lowest index wins)."""
    total = vector.sum()
    if abs(total) <= ORIENTATION_TOL:
        magnitudes = np.abs(vector)
        first = int(np.nonzero(magnitudes >= magnitudes.max() - ORIENTATION_TOL)[0][0])
        return vector if vector[first] >= 0 else -vector
    return vector if total >= 0 else -vector


def components_to_keep(ratio, variance_threshold):
    cumulative = np.cumsum(ratio)
    reached = np.nonzero(cumulative >= variance_threshold - THRESHOLD_SLACK)[0]
    return int(reached[0]) + 1 if len(reached) else len(ratio)


def _range_is_degenerate(low, high):
    return high - low <= DEGENERATE_RANGE_RTOL * max(1.0, abs(high), abs(low))


def reference_fit(matrix, variance_threshold=0.9):
    """Fit the frozen frame on a KxM matrix (K ≥ 2)."""
    y = np.asarray(matrix, dtype=np.float64)
    k, m = y.shape
    if k < 2:
        raise ValueError("reference_fit needs at least 2 rows")
    means = y.mean(axis=0)
    stds = y.std(axis=0, ddof=1)
    constant = constant_columns(means, stds)
    standardised = standardise(y, means, stds, constant)
    covariance = standardised.T @ standardised / (k - 1)
    eigenvalues, eigenvectors = np.linalg.eigh(covariance)
    order = np.argsort(-eigenvalues, kind="stable")
    eigenvalues = np.clip(eigenvalues[order], 0.0, None)
    eigenvectors = eigenvectors[:, order]
    total = eigenvalues.sum()
    ratio = eigenvalues / total if total > 0 else np.zeros(m)
    n_components = components_to_keep(ratio, variance_threshold)
    loadings = np.column_stack([orient(eigenvectors[:, c]) for c in range(n_components)])
    raw = standardised @ loadings @ ratio[:n_components]
    low, high = float(raw.min()), float(raw.max())
    degenerate = bool(total <= 0 or _range_is_degenerate(low, high))
    scores = np.zeros(k) if degenerate else (raw - low) / (high - low)
    return ReferenceModel(
        means=means,
        stds=stds,
        constant=constant,
        loadings=loadings,
        explained_variance_ratio=ratio,
        n_components=n_components,
        raw_scores=raw,
        score_min=low,
        score_max=high,
        degenerate=degenerate,
        scores=scores,
    )


def reference_pca_score(matrix, variance_threshold=0.9):
    """Per-snapshot score of docs/method.md §2 steps 1-6 (K = 0 → empty, K = 1 → [0.0])."""
    y = np.asarray(matrix, dtype=np.float64)
    if len(y) < 2:
        return np.zeros(len(y))
    return reference_fit(y, variance_threshold).scores


def reference_model_score(model, matrix):
    """Score new rows in the frozen frame: min–max scaled and clipped to [0, 1], or
    through the frame's score map when it has one."""
    y = np.asarray(matrix, dtype=np.float64)
    standardised = standardise(y, model.means, model.stds, model.constant)
    if len(model.danger_weights):
        raw = standardised @ model.danger_weights
    else:
        raw = standardised @ model.loadings @ model.explained_variance_ratio[: model.n_components]
    if len(model.score_map):
        return np.interp(raw, model.score_map[:, 0], model.score_map[:, 1])
    if model.degenerate:
        return np.zeros(len(y))
    scaled = (raw - model.score_min) / (model.score_max - model.score_min)
    return np.clip(scaled, 0.0, 1.0)
