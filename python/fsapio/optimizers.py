"""Seeded derivative-free optimisers on any function of a vector (docs/method.md §4):
pigeon-inspired optimisation (improved and canonical) and the PSO baseline.

Both evaluate ``fun`` on a 1-D float64 array and minimise it. An exception raised by
``fun`` stops the run and propagates unchanged; a NaN or ±inf return value is a
``ValueError`` naming the point; the best point ever evaluated is returned. The same
seed gives the same result, bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float, as_float_array, as_int, as_seed
from fsapio._fsapio import InvalidArgumentError

PIO_VARIANTS: tuple[str, ...] = tuple(_fsapio.PIO_VARIANTS)
"""The PIO variants [`pio_minimize`][fsapio.pio_minimize] accepts: ``"improved"`` (the paper's) and
``"canonical"`` (Duan and Qiao's)."""

#: The core's defaults of PIO's and PSO's parameters (``PioParams``, ``PsoParams``).
_PIO = _fsapio.PIO_DEFAULTS
_PSO = _fsapio.PSO_DEFAULTS


def require_variant(variant: object) -> None:
    """Raises ValueError unless ``variant`` is one of [`PIO_VARIANTS`][fsapio.PIO_VARIANTS]."""
    if not isinstance(variant, str) or variant not in PIO_VARIANTS:
        allowed = " or ".join(repr(v) for v in PIO_VARIANTS)
        raise InvalidArgumentError(f"variant must be {allowed}; got {variant!r}")


@dataclass(frozen=True, eq=False)
class OptimizeResult:
    """What [`pio_minimize`][fsapio.pio_minimize] and [`pso_minimize`][fsapio.pso_minimize] return.

    Parameters
    ----------
    x
        (n,) the best point ever evaluated.
    fun
        Its cost.
    nfev
        Number of evaluations of ``fun``.
    history
        (nit,) the best cost so far after each iteration.
    nit
        Number of iterations (the evaluation of the initial swarm not counted).
    """

    x: NDArray[np.float64]
    fun: float
    nfev: int
    history: NDArray[np.float64]
    nit: int

    def __repr__(self) -> str:
        return f"OptimizeResult(fun={self.fun!r}, x={self.x!r}, nfev={self.nfev}, nit={self.nit})"


def pio_minimize(
    fun: Callable[[NDArray[np.float64]], float],
    x0: ArrayLike,
    *,
    population: int = int(_PIO["population"]),
    map_compass_iters: int = int(_PIO["map_compass_iters"]),
    landmark_iters: int = int(_PIO["landmark_iters"]),
    map_compass_factor: float = float(_PIO["map_compass_factor"]),
    variant: str = str(_PIO["variant"]),
    bounds: Sequence[tuple[float, float]] | ArrayLike | None = None,
    seed: int = 0,
    init_spread: float = float(_PIO["init_spread"]),
    unit_sphere: bool = False,
    operators: str = str(_PIO["operators"]),
    tolerance: float = float(_PIO["tolerance"]),
) -> OptimizeResult:
    """Minimises ``fun`` from ``x0`` by pigeon-inspired optimisation.

    ``operators="repaired"`` (default, docs/method.md §4 "Repairs"): with ``bounds`` the flock
    starts uniformly in the box (pigeon 0 at ``x0``); the map-and-compass pull goes, per
    component, toward both the pigeon's remembered best and ``x_best``, and the landmark
    phase starts from the remembered places; a pigeon that did not move is not re-evaluated,
    and a flock within ``tolerance`` of ``x_best`` stops (0: never). ``operators="literal"``
    is the paper's operators exactly as described below.

    Pigeon 0 starts at ``x0``, the others at ``x0 + init_spread·ξ`` (ξ standard normal);
    velocities 0. Map and compass, ``t = 1 … map_compass_iters``::

        V ← V·exp(−r·t) + rand·(x_best − x),   x ← P(x + V)     (r = map_compass_factor)

    then ``landmark_iters`` landmark iterations: sort by cost, keep
    ``N ← max(n_min, ceil(N/2))`` pigeons, weight them by ``T = 1/(f − min(0, f_min) + ε)``
    (ε = 1e-12) and move each toward a weighted centre, ``x ← P(x + rand·(c − x))``.
    ``variant="improved"`` (docs/method.md §4): ring centres over the three neighbours
    ``k−1, k, k+1`` in sorted order, ``n_min = 3`` (so ``population >= 3``);
    ``"canonical"`` (basic PIO): one global centre, ``n_min = 1``. ``rand`` is one uniform
    [0, 1) number per pigeon per iteration. ``P`` normalises to ``|x| = 1`` when
    ``unit_sphere`` (the zero vector becomes (1, 0, …)), then clips to ``bounds``; ``x0`` is
    clipped too.

    With the defaults a run evaluates ``fun`` 20 + 100·20 + 249 = 2 269 times (improved) or
    2 116 times (canonical).

    Parameters
    ----------
    fun
        The cost of a point, ``fun(x) -> float`` (x an (n,) float64 array).
    x0
        (n,) the start.
    population
        The number of pigeons.
    map_compass_iters
        The map-and-compass iterations.
    landmark_iters
        The landmark iterations.
    map_compass_factor
        r, the map-and-compass factor.
    variant
        ``"improved"`` or ``"canonical"`` ([`PIO_VARIANTS`][fsapio.PIO_VARIANTS]).
    bounds
        A sequence of ``(low, high)`` pairs, one per component, like SciPy's; None: unbounded.
    seed
        Seeds the random numbers.
    init_spread
        The standard deviation of the initial flock around ``x0``.
    unit_sphere
        Keep every point on the unit sphere (a direction search).
    operators
        ``"repaired"`` or ``"literal"`` (above).
    tolerance
        The flock's collapse radius that stops a repaired run (0: never).

    Returns
    -------
    OptimizeResult
        The best point, its cost, the evaluations and the history.

    Raises
    ------
    ValueError
        A parameter out of range (e.g. ``population < 3`` with ``"improved"``) or bounds
        that do not match ``x0``, naming it.

    Examples
    --------
    >>> import numpy as np, fsapio
    >>> result = fsapio.pio_minimize(lambda x: float(np.sum((x - 1.0) ** 2)), np.zeros(2),
    ...                              bounds=[(-5, 5), (-5, 5)])
    >>> bool(result.fun < 1e-3)
    True
    """
    population = _as_count(population, "population", minimum=1)
    map_compass_iters = _as_count(map_compass_iters, "map_compass_iters")
    landmark_iters = _as_count(landmark_iters, "landmark_iters")
    require_variant(variant)
    _require_callable(fun)
    start = _as_start(x0)
    return _result(
        _fsapio.pio_minimize(
            fun,
            start,
            population=population,
            map_compass_iters=map_compass_iters,
            landmark_iters=landmark_iters,
            map_compass_factor=as_float(map_compass_factor, "map_compass_factor"),
            variant=variant,
            bounds=_as_bounds(bounds, start.size),
            seed=as_seed(seed),
            init_spread=as_float(init_spread, "init_spread"),
            unit_sphere=_as_bool(unit_sphere, "unit_sphere"),
            operators=operators,
            tolerance=as_float(tolerance, "tolerance"),
        )
    )


def pso_minimize(
    fun: Callable[[NDArray[np.float64]], float],
    x0: ArrayLike,
    *,
    population: int = int(_PSO["population"]),
    iters: int = int(_PSO["iters"]),
    bounds: Sequence[tuple[float, float]] | ArrayLike | None = None,
    seed: int = 0,
    init_spread: float = float(_PSO["init_spread"]),
    unit_sphere: bool = False,
) -> OptimizeResult:
    """Minimises ``fun`` from ``x0`` by global-best PSO with Clerc–Kennedy constriction.

    Initialised like [`pio_minimize`][fsapio.pio_minimize] (particle 0 at ``x0``, velocities
    0); each iteration, per component, with r1, r2 uniform [0, 1)::

        v ← 0.7298·v + 1.49618·r1·(p − x) + 1.49618·r2·(g − x),   x ← P(x + v)

    (p the particle's best, g the swarm's best). The velocity is not changed by the clip. A
    run evaluates ``fun`` ``population·(1 + iters)`` times (3 620 with the defaults).

    Parameters
    ----------
    fun
        The cost of a point, ``fun(x) -> float`` (x an (n,) float64 array).
    x0
        (n,) the start.
    population
        The number of particles.
    iters
        The iterations.
    bounds
        As for [`pio_minimize`][fsapio.pio_minimize].
    seed
        Seeds the random numbers.
    init_spread
        The standard deviation of the initial swarm around ``x0``.
    unit_sphere
        As for [`pio_minimize`][fsapio.pio_minimize] (``P``).

    Returns
    -------
    OptimizeResult
        The best point, its cost, the evaluations and the history.

    Raises
    ------
    ValueError
        A parameter out of range or bounds that do not match ``x0``, naming it.
    """
    population = _as_count(population, "population", minimum=1)
    iters = _as_count(iters, "iters")
    _require_callable(fun)
    start = _as_start(x0)
    return _result(
        _fsapio.pso_minimize(
            fun,
            start,
            population=population,
            iters=iters,
            bounds=_as_bounds(bounds, start.size),
            seed=as_seed(seed),
            init_spread=as_float(init_spread, "init_spread"),
            unit_sphere=_as_bool(unit_sphere, "unit_sphere"),
        )
    )


def _result(
    native: tuple[NDArray[np.float64], float, int, NDArray[np.float64], int],
) -> OptimizeResult:
    x, fun, nfev, history, nit = native
    return OptimizeResult(x=x, fun=fun, nfev=nfev, history=history, nit=nit)


def _require_callable(fun: object) -> None:
    if not callable(fun):
        raise TypeError(f"fun must be callable; got {type(fun).__name__}")


def _as_count(value: object, name: str, minimum: int = 0) -> int:
    count = as_int(value, name)
    if count < minimum:
        raise InvalidArgumentError(f"{name} must be >= {minimum}; got {count}")
    return count


def _as_bool(value: object, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a bool; got {type(value).__name__}")
    return bool(value)


def _as_start(x0: ArrayLike) -> NDArray[np.float64]:
    start = as_float_array(x0, "x0")
    if np.ndim(x0) != 1:  # np.ascontiguousarray makes a scalar 1-D: ask the input
        raise InvalidArgumentError(f"x0 has shape {np.shape(x0)}; expected (n,)")
    if start.size == 0:
        raise InvalidArgumentError("x0 must have at least one component; got an empty array")
    bad = np.flatnonzero(~np.isfinite(start))
    if bad.size:
        raise InvalidArgumentError(
            f"x0 contains a non-finite value ({start[bad[0]]}) at index {bad[0]}"
        )
    return start


def _as_bounds(
    bounds: Sequence[tuple[float, float]] | ArrayLike | None, n: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    if bounds is None:
        return None
    pairs = as_float_array(bounds, "bounds")
    if np.shape(bounds) != (n, 2):
        raise InvalidArgumentError(
            f"bounds has shape {np.shape(bounds)}; expected ({n}, 2), "
            "one (low, high) pair per component of x0"
        )
    bad = np.argwhere(~np.isfinite(pairs))
    if bad.size:
        row, column = bad[0]
        given = np.asarray(bounds, dtype=object)[row, column]
        shown = "None" if given is None else repr(float(pairs[row, column]))
        raise InvalidArgumentError(
            f"bounds must be finite; pair {row} has {('low', 'high')[column]} = {shown} "
            "(for no bound on a component, give a wide finite pair)"
        )
    return np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1])
