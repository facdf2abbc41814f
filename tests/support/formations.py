"""Seeded test data (formations, indicator-like matrices) and the indicator tolerance rule."""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.reference import INDICATOR_NAMES

DEFAULT_RADIUS = 300.0
DEFAULT_D0 = 200.0


def random_formation(rng, n, radius=DEFAULT_RADIUS, d0=DEFAULT_D0):
    """Clusters of various spreads, isolated drones and exact-boundary pairs.

    About a tenth of the drones are isolated (far from everything); if n ≥ 6 the formation
    also holds a pair exactly d0 apart and a pair exactly R apart along an axis (integer
    coordinates, so the distance is exact in floating point), a coincident pair and a pair
    closer than the 0.1 m distance floor.
    """
    n_clusters = int(rng.integers(1, 5))
    centres = rng.uniform(-1500.0, 1500.0, size=(n_clusters, 3))
    spreads = rng.uniform(15.0, 250.0, size=n_clusters)
    labels = rng.integers(0, n_clusters, size=n)
    positions = centres[labels] + rng.standard_normal((n, 3)) * spreads[labels, None]
    n_isolated = n // 10
    for k in range(n_isolated):
        positions[k] = np.array([20_000.0 + 5_000.0 * k, -20_000.0, 9_000.0])
    if n >= 6:
        axes = np.eye(3)
        first = n_isolated
        for offset, distance in enumerate((d0, radius)):
            anchor, partner = first + 2 * offset, first + 2 * offset + 1
            positions[anchor] = np.round(positions[anchor])
            sign = rng.choice([-1.0, 1.0])
            positions[partner] = positions[anchor] + sign * distance * axes[offset]
        positions[first + 4] = positions[first + 5]  # coincident pair
    if n >= 8:
        positions[first + 6] = positions[first + 7] + np.array([0.0, 0.03, 0.04])  # 0.05 m
    velocities = rng.standard_normal((n, 3)) * rng.uniform(1.0, 15.0)
    order = rng.permutation(n)
    return positions[order], velocities[order]


def boundary_formation():
    """Hand-built formation with every boundary case at default R = 300 m, d0 = 200 m."""
    positions = np.array(
        [
            [0.0, 0.0, 0.0],
            [200.0, 0.0, 0.0],  # exactly d0 from drone 0: neighbour, no repulsion
            [0.0, 300.0, 0.0],  # exactly R from drone 0: neighbour
            [0.0, 0.0, np.nextafter(300.0, np.inf)],  # just beyond R from drone 0
            [150.0, 0.0, 0.0],  # 50 m from drones 0 and 1
            [150.0, 0.0, 0.0],  # coincident with drone 4
            [150.0, 0.05, 0.0],  # below the 0.1 m floor from drones 4 and 5
            [5_000.0, 5_000.0, 5_000.0],  # isolated
            [-300.0, 300.0, 0.0],  # exactly R from drone 2 (and far from the rest)
        ]
    )
    velocities = np.array(
        [
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, -2.0, 0.0],
            [0.0, 0.0, 3.0],  # receding
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.0],
            [0.0, 0.0, 0.0],
            [7.0, 7.0, 7.0],
            [1.0, 0.0, 0.0],
        ]
    )
    return positions, velocities


def correlated_matrix(rng, k, m):
    """KxM matrix with correlated columns of different scales and offsets (generic spectrum)."""
    mixing = rng.standard_normal((m, m))
    scales, offsets = rng.uniform(0.1, 100.0, m), rng.normal(0.0, 50.0, m)
    return (rng.standard_normal((k, m)) @ mixing) * scales + offsets


def as_dict(result):
    """Indicator columns of an fsapio result (or a reference dict) as a plain dict."""
    if isinstance(result, dict):
        return result
    columns = {name: np.asarray(getattr(result, name)) for name in INDICATOR_NAMES}
    columns["max_potential_energy"] = result.max_potential_energy
    columns["mean_clustering"] = result.mean_clustering
    return columns


def assert_indicators_close(actual, expected, rtol=1e-9, extra_atol=None):
    """Column-wise ``allclose`` with an absolute slack for round-off in cancelling sums.

    The slack is 1e-12 of the column's largest magnitude; for ``repulsive_force`` (a vector
    sum that may cancel) it also allows 1e-10 of each drone's ``degree · max magnitude``;
    ``extra_atol`` maps indicator names to further absolute slack.
    """
    actual, expected = as_dict(actual), as_dict(expected)
    extra_atol = extra_atol or {}
    for name in INDICATOR_NAMES:
        got, want = np.asarray(actual[name]), np.asarray(expected[name])
        assert got.shape == want.shape, name
        atol = 1e-12 * np.max(np.abs(want), initial=0.0) + extra_atol.get(name, 0.0)
        if name == "repulsive_force":
            atol = atol + 1e-10 * expected["degree"] * expected["max_repulsive_force"]
        bad = ~(np.abs(got - want) <= atol + rtol * np.abs(want))
        assert not bad.any(), (
            f"{name}: drones {np.flatnonzero(bad).tolist()} differ: "
            f"got {got[bad].tolist()}, expected {want[bad].tolist()}"
        )
    for name in ("max_potential_energy", "mean_clustering"):
        want = expected[name]
        assert actual[name] == pytest.approx(want, rel=rtol, abs=1e-300), name
