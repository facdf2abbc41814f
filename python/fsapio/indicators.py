"""The eight per-drone safety indicators (docs/method.md §1)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float, as_float_array
from fsapio._fsapio import InvalidArgumentError
from fsapio._parameters import default_count, default_real
from fsapio.obstacles import Cylinder, cylinder_tuples

INDICATOR_NAMES: tuple[str, ...] = tuple(_fsapio.INDICATOR_NAMES)
"""The eight indicator names in column order (the columns of
[`Indicators.matrix`][fsapio.indicators.Indicators.matrix], docs/method.md §1): ``approach_rate``
(m/s), ``potential_energy`` (1/m², ``Σ (1/d − 1/R)²``), ``repulsive_force`` and
``max_repulsive_force`` (``k_r`` times 1/m³), ``degree`` (a count), ``weighted_degree`` and
``strength`` (1/m), ``clustering`` (dimensionless, 0–1)."""
OBSTACLE_INDICATOR_NAMES: tuple[str, ...] = tuple(_fsapio.OBSTACLE_INDICATOR_NAMES)
"""The two extra indicator columns computed when obstacles are given (docs/method.md §1,
Obstacles), after [`INDICATOR_NAMES`][fsapio.indicators.INDICATOR_NAMES]."""


class Indicators:
    """The indicators of one snapshot of N drones.

    Each name in [`INDICATOR_NAMES`][fsapio.indicators.INDICATOR_NAMES] is an attribute
    holding an (N,) float64 array (also reachable as ``ind["name"]``); larger means more
    dangerous. When obstacles were given,
    [`OBSTACLE_INDICATOR_NAMES`][fsapio.indicators.OBSTACLE_INDICATOR_NAMES] follow as two
    more columns.

    Parameters
    ----------
    columns
        The (N,) columns, by indicator name.
    max_potential_energy
        Formation-level: constant across drones, hence not a PCA column.
    mean_clustering
        Formation-level: constant across drones, hence not a PCA column.
    """

    __slots__ = ("_columns", "max_potential_energy", "mean_clustering")

    def __init__(
        self,
        columns: dict[str, NDArray[np.float64]],
        max_potential_energy: float,
        mean_clustering: float,
    ) -> None:
        names = INDICATOR_NAMES + tuple(n for n in OBSTACLE_INDICATOR_NAMES if n in columns)
        self._columns = {name: columns[name] for name in names}
        self.max_potential_energy = float(max_potential_energy)
        self.mean_clustering = float(mean_clustering)

    @property
    def names(self) -> tuple[str, ...]:
        """The column names: [`INDICATOR_NAMES`][fsapio.indicators.INDICATOR_NAMES], then the
        obstacle columns if any."""
        return tuple(self._columns)

    def __getattr__(self, name: str) -> NDArray[np.float64]:
        columns = object.__getattribute__(self, "_columns")
        if name in columns:
            return columns[name]
        raise AttributeError(f"'Indicators' object has no attribute {name!r}")

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        if name not in self._columns:
            raise KeyError(f"unknown indicator {name!r}; the names are {self.names}")
        return self._columns[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns[INDICATOR_NAMES[0]])

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._columns))

    def __repr__(self) -> str:
        return f"Indicators(N={len(self)}, names={self.names})"

    def matrix(self) -> NDArray[np.float64]:
        """The (N, M) indicator matrix, columns in [`names`][fsapio.indicators.Indicators.names]
        order (M = 8, or 10 with obstacles).

        Returns
        -------
        numpy.ndarray
            (N, M) float64.
        """
        return np.column_stack([self._columns[name] for name in self.names]).reshape(
            len(self), len(self.names)
        )


def indicators(
    positions: ArrayLike,
    velocities: ArrayLike,
    *,
    perception_radius: float = default_real("safety.perception_radius"),
    tau: float = default_real("safety.tau"),
    k_r: float = default_real("safety.k_r"),
    d0: float = default_real("safety.d0"),
    max_neighbors: int | None = default_count("safety.max_neighbors"),
    obstacles: Sequence[Cylinder] = (),
) -> Indicators:
    """The safety indicators of every drone in one snapshot.

    Distances below 0.1 m are floored in every ``1/d``; a drone with no neighbour has every
    indicator 0. Neighbour search uses a uniform grid (cell = R), so the cost is O(N k), not
    O(N²). The GIL is released during the computation.

    Parameters
    ----------
    positions, velocities
        (N, 3) arrays in m and m/s (anything convertible to float64); finite.
    perception_radius
        R in m: drone j is a neighbour of i when ``|p_i − p_j| ≤ R``. > 0.
    tau
        Exponent of the local potential energy ``Σ (1/d − 1/R)^τ``. In (0, 100]: each term is
        at most ``10^τ`` at the 0.1 m distance floor, and must stay finite.
    k_r
        Repulsion coefficient. ≥ 0.
    d0
        Repulsion range in m: the repulsion terms use neighbours with ``d < d0``. Must
        exceed the 0.1 m distance floor (below it the Khatib factor ``1/d̂ − 1/d0`` would
        turn repulsion into attraction).
    max_neighbors
        Keep only the nearest ``max_neighbors`` neighbours of each drone (ties to the lower
        index), as in ORCA's and SwarmLab's topological interaction. Sums and maxima then
        run over the kept neighbours only and ``degree ≤ max_neighbors``; clustering counts
        triangles within the capped lists. ``None``: no cap.
    obstacles
        [`fsapio.Cylinder`][fsapio.Cylinder] obstacles. When given, two columns are appended:
        ``obstacle_potential_energy = Σ_{c ≤ R} (1/ĉ − 1/R)^τ`` and
        ``obstacle_repulsive_force = |Σ_{c < d0} k_r (1/ĉ − 1/d0)/ĉ² n̂|`` over the
        clearances c to the cylinder surfaces (parry3d; ĉ floored at 0.1 m, n̂ the outward
        normal).

    Returns
    -------
    Indicators
        The (N,) columns of [`INDICATOR_NAMES`][fsapio.INDICATOR_NAMES] (and of
        [`OBSTACLE_INDICATOR_NAMES`][fsapio.OBSTACLE_INDICATOR_NAMES] with obstacles) and
        the formation-level values.

    Raises
    ------
    TooLargeError
        A swarm so dense that its neighbour lists would hold more than
        ``fsapio.SIZE_LIMITS["neighbor_entries"]`` (50 000 000) drone–neighbour pairs in all
        (20 000 drones within R of one another: 4·10⁸, some 14 GB) is refused before the
        lists are built, naming ``positions``, the pairs and their size; ``max_neighbors``
        bounds them by N·max_neighbors.
    ValueError
        Arrays of the wrong shape or not finite, or a parameter out of its range, naming it.

    Examples
    --------
    >>> import numpy as np, fsapio
    >>> positions = np.array([[0.0, 0.0, 10.0], [5.0, 0.0, 10.0], [100.0, 0.0, 10.0]])
    >>> ind = fsapio.indicators(positions, np.zeros((3, 3)), perception_radius=20.0)
    >>> ind.matrix().shape
    (3, 8)
    >>> ind.degree.tolist()
    [1.0, 1.0, 0.0]
    """
    if max_neighbors is not None:
        if isinstance(max_neighbors, bool) or not isinstance(max_neighbors, (int, np.integer)):
            raise TypeError(
                f"max_neighbors must be an int or None; got {type(max_neighbors).__name__}"
            )
        if max_neighbors < 1:
            raise InvalidArgumentError(
                f"max_neighbors must be at least 1 (or None); got {max_neighbors}"
            )
    columns, max_potential_energy, mean_clustering = _fsapio.indicators(
        as_float_array(positions, "positions"),
        as_float_array(velocities, "velocities"),
        perception_radius=as_float(perception_radius, "perception_radius"),
        tau=as_float(tau, "tau"),
        k_r=as_float(k_r, "k_r"),
        d0=as_float(d0, "d0"),
        max_neighbors=None if max_neighbors is None else int(max_neighbors),
        obstacles=cylinder_tuples(obstacles),
    )
    return Indicators(columns, max_potential_energy, mean_clustering)
