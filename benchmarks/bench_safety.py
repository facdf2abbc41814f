"""fsapio vs NumPy: the safety indicators and the per-snapshot PCA score.

Times ``fsapio.pca_score(fsapio.indicators(p, v).matrix())`` against the vectorised NumPy
implementation of ``tests/support/reference.py`` (``vectorised_indicators`` +
``reference_pca_score``) on the same seeded swarms, checks once per N that both give the
same indicator matrix and scores, and prints a table with the ratio numpy / fsapio.

Run: ``.venv/bin/python benchmarks/bench_safety.py [--quick] [--repeats K]``.

Swarms have a constant density, as in the Rust benchmark (``crates/fsapio-core/benches/
safety.rs``): positions uniform in a cube whose side grows as N^(1/3), so that a drone in
the bulk has about 15 neighbours within R = 300 m; velocities uniform in ±10 m/s per axis.

The reference holds dense NxN arrays: ~130 bytes per drone pair at its peak (measured at
start-up with tracemalloc), ~13 GB at N = 10 000. When that estimate exceeds the memory
budget (4 GB) the benchmark times a row-chunked NumPy variant of the same formulas
(``chunked_indicators`` below), which keeps only the NxN adjacency whole (for the
clustering product), and says so in its output.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import tracemalloc
from pathlib import Path

import numpy as np
from timing import WORST, Timing, measured, ratio

import fsapio

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository root: tests.support
from tests.support.reference import (  # after the sys.path entry above
    DISTANCE_FLOOR,
    INDICATOR_NAMES,
    indicator_matrix,
    reference_pca_score,
    vectorised_indicators,
)

SIZES = (5, 100, 1_000, 10_000)
QUICK_MAX = 1_000
RADIUS = 300.0  # m, the paper's perception radius (fsapio's default)
MEAN_NEIGHBOURS = 15.0
SPEED = 10.0  # m/s, half-width of the velocity cube
MEMORY_BUDGET = 4e9  # bytes the dense NumPy reference may use
CHUNK_BYTES = 256e6  # per-chunk working set of the chunked variant
TIME_BUDGET = 10.0  # s of repeats per implementation and N (at least one run)
INDICATOR_RTOL = 1e-9  # relative to each column's largest magnitude
SCORE_ATOL = 1e-9


def swarm(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """N drones at constant density (module docs), seeded."""
    ball = 4.0 / 3.0 * math.pi * RADIUS**3
    side = (n * ball / MEAN_NEIGHBOURS) ** (1.0 / 3.0)
    rng = np.random.default_rng(seed)
    positions = rng.uniform(-side / 2, side / 2, size=(n, 3))
    velocities = rng.uniform(-SPEED, SPEED, size=(n, 3))
    return positions, velocities


def chunked_indicators(
    positions,
    velocities,
    perception_radius=RADIUS,
    tau=2.0,
    k_r=15.0,
    d0=200.0,
    chunk_rows=None,
):
    """The reference's vectorised formulas on blocks of rows (uncapped neighbour sets).

    Every quantity of drone i depends only on row i of the pairwise arrays, except
    clustering, which needs the whole adjacency A: its numerator is
    ``½ Σ_j W_ij [(A Aᵀ)_ij + (A A)_ij]``, and without a cap A is symmetric, so both
    products are ``A_rows @ A`` (one product instead of two: this favours NumPy).
    ``chunk_rows`` defaults to a block of about CHUNK_BYTES of pairwise arrays.
    """
    p = np.asarray(positions, dtype=np.float64)
    v = np.asarray(velocities, dtype=np.float64)
    n = len(p)
    radius_sq = perception_radius * perception_radius

    def block_squared_distances(rows):
        offset = p[None, :, :] - p[rows, None, :]  # offset[r, j] = p_j - p_i
        d2 = offset[..., 0] * offset[..., 0] + offset[..., 1] * offset[..., 1]
        return offset, d2 + offset[..., 2] * offset[..., 2]

    def block_adjacency(rows, d2):
        adjacency = np.isfinite(d2) & (d2 <= radius_sq)
        adjacency[np.arange(len(rows)), rows] = False
        return adjacency

    chunk = chunk_rows or max(1, int(CHUNK_BYTES // (200 * max(n, 1))))
    blocks = [np.arange(start, min(start + chunk, n)) for start in range(0, n, chunk)]
    full = np.empty((n, n), dtype=np.float64)  # A as floats, for the BLAS product
    for rows in blocks:
        full[rows] = block_adjacency(rows, block_squared_distances(rows)[1])

    out = {name: np.zeros(n) for name in INDICATOR_NAMES}
    for rows in blocks:
        offset, d2 = block_squared_distances(rows)
        adjacency = block_adjacency(rows, d2)
        d = np.sqrt(d2)
        positive = d > 0.0
        safe_d = np.where(positive, d, 1.0)
        inverse = 1.0 / np.maximum(d, DISTANCE_FLOOR)
        degree = adjacency.sum(axis=1).astype(np.float64)

        relative_velocity = v[rows, None, :] - v[None, :, :]
        closing = np.where(
            positive, np.einsum("ijk,ijk->ij", relative_velocity, offset) / safe_d, 0.0
        )
        approach = np.max(closing, axis=1, where=adjacency, initial=-np.inf)
        out["approach_rate"][rows] = np.where(degree > 0, approach, 0.0)

        energy_terms = np.maximum(inverse - 1.0 / perception_radius, 0.0) ** tau
        out["potential_energy"][rows] = np.where(adjacency, energy_terms, 0.0).sum(axis=1)
        weighted = np.where(adjacency, inverse, 0.0).sum(axis=1)

        repelling = adjacency & (d < d0)
        magnitude = np.where(repelling, k_r * (inverse - 1.0 / d0) * inverse**2, 0.0)
        scaled = np.where(positive, magnitude / safe_d, 0.0)
        out["repulsive_force"][rows] = np.linalg.norm(
            -np.einsum("ij,ijk->ik", scaled, offset), axis=1
        )
        max_magnitude = np.max(magnitude, axis=1, where=repelling, initial=-np.inf)
        out["max_repulsive_force"][rows] = np.where(repelling.any(axis=1), max_magnitude, 0.0)

        w = np.where(adjacency, inverse, 0.0)
        numerator = (w * (full[rows] @ full)).sum(axis=1)
        denominator = weighted * (degree - 1.0)
        out["clustering"][rows] = np.divide(
            numerator, denominator, out=np.zeros(len(rows)), where=degree >= 2
        )
        out["degree"][rows] = degree
        out["weighted_degree"][rows] = weighted
        out["strength"][rows] = weighted / n
    return out


def dense_bytes_per_pair() -> float:
    """Peak bytes per drone pair of the dense reference, measured with tracemalloc."""
    n = 300
    p, v = swarm(n, 0)
    tracemalloc.start()
    reference_pca_score(indicator_matrix(vectorised_indicators(p, v)))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / n**2


def best_time(function, repeats: int) -> tuple[Timing, object]:
    """Best (by CPU time) of ``repeats`` runs (fewer if they exceed TIME_BUDGET of wall
    time), and a result."""
    best, result, spent = WORST, None, 0.0
    for _ in range(repeats):
        timing, result = measured(function)
        best, spent = best.best(timing), spent + timing.wall
        if spent > TIME_BUDGET:
            break
    return best, result


def fsapio_pipeline(p, v):
    ind = fsapio.indicators(p, v)
    matrix = ind.matrix()
    return matrix, fsapio.pca_score(matrix)


def numpy_pipeline(indicators_function, p, v):
    matrix = indicator_matrix(indicators_function(p, v))
    return matrix, reference_pca_score(matrix)


def agree(a, b) -> tuple[bool, float, float]:
    """Do two (indicator matrix, scores) results agree? Also the worst deviations."""
    (matrix_a, scores_a), (matrix_b, scores_b) = a, b
    scale = np.maximum(np.abs(matrix_a).max(axis=0, initial=0.0), np.finfo(float).tiny)
    columns = float(np.max(np.abs(matrix_a - matrix_b) / scale, initial=0.0))
    scores = float(np.max(np.abs(scores_a - scores_b), initial=0.0))
    ok = np.allclose(matrix_a / scale, matrix_b / scale, rtol=0.0, atol=INDICATOR_RTOL) and (
        np.allclose(scores_a, scores_b, rtol=0.0, atol=SCORE_ATOL)
    )
    return bool(ok), columns, scores


def print_machine() -> None:
    blas = os.environ.get("OPENBLAS_CORETYPE")
    print(f"machine : {platform.platform()} ({platform.machine()}), {os.cpu_count()} CPUs")
    versions = f"numpy {np.__version__}, fsapio {fsapio.__version__}"
    print(f"python  : {platform.python_version()}, {versions}")
    print(f"OPENBLAS_CORETYPE: {'set to ' + repr(blas) if blas is not None else 'not set'}")
    threads = {
        k: os.environ[k] for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS") if k in os.environ
    }
    if threads:
        print(f"threads : {threads}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help=f"N up to {QUICK_MAX} only")
    parser.add_argument("--repeats", type=int, default=7, help="runs per timing (best is kept)")
    args = parser.parse_args()
    sizes = [n for n in SIZES if not args.quick or n <= QUICK_MAX]

    print_machine()
    # The chunked variant must reproduce the reference before it stands in for it.
    p, v = swarm(200, 1)
    self_check = agree(
        numpy_pipeline(vectorised_indicators, p, v),
        numpy_pipeline(lambda p, v: chunked_indicators(p, v, chunk_rows=37), p, v),
    )
    verdict = "yes" if self_check[0] else "NO"
    print(f"chunked NumPy variant reproduces the reference (N = 200): {verdict}")
    per_pair = dense_bytes_per_pair()
    print(f"dense reference peak memory: {per_pair:.0f} bytes per drone pair")
    print()

    rows = []
    for n in sizes:
        p, v = swarm(n, n)
        fsapio_pipeline(p, v)  # warm-up (first call, page faults)
        fs_time, fs_result = best_time(lambda p=p, v=v: fsapio_pipeline(p, v), args.repeats)
        dense_bytes = per_pair * n * n
        if dense_bytes <= MEMORY_BUDGET:
            implementation, function = "dense", vectorised_indicators
        else:
            implementation, function = "chunked", chunked_indicators
            print(
                f"N = {n}: the dense reference would need ~{dense_bytes / 1e9:.0f} GB "
                f"(> {MEMORY_BUDGET / 1e9:.0f} GB): timing the row-chunked NumPy variant"
            )
        np_time, np_result = best_time(
            lambda p=p, v=v, f=function: numpy_pipeline(f, p, v), args.repeats
        )
        ok, column_dev, score_dev = agree(fs_result, np_result)
        print(
            f"N = {n}: agree: {'yes' if ok else 'no'} "
            f"(max column-scaled deviation {column_dev:.1e}, max score deviation {score_dev:.1e})"
        )
        mean_degree = float(fs_result[0][:, INDICATOR_NAMES.index("degree")].mean())
        rows.append((n, fs_time, np_time, implementation, ok, mean_degree))

    print()
    header = (
        f"{'N':>6} {'fsapio ms (cpu)':>19} {'numpy ms (cpu)':>21} {'ratio':>26}  "
        f"{'numpy impl':<10} {'agree':<5} {'mean k':>6}"
    )
    print(header)
    print("-" * len(header))
    for n, fs_time, np_time, implementation, ok, mean_degree in rows:
        print(
            f"{n:>6} {fs_time.wall * 1e3:>9.3f} ({fs_time.cpu * 1e3:>7.3f}) "
            f"{np_time.wall * 1e3:>11.3f} ({np_time.cpu * 1e3:>7.3f}) "
            f"{ratio(np_time, fs_time):>26}  "
            f"{implementation:<10} {'yes' if ok else 'no':<5} {mean_degree:>6.1f}"
        )
    print(
        "ratio = numpy / fsapio, of CPU time (of wall time in brackets; best of the repeats; "
        "> 1 means fsapio is faster; fsapio uses every core, so its CPU time exceeds its wall "
        "time)"
    )
    return 0 if all(row[4] for row in rows) and self_check[0] else 1


if __name__ == "__main__":
    sys.exit(main())
