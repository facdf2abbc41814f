"""Scenarios: drones, routes, cylinders and every parameter of a run (SPEC.md §6).

The built-in geometries are documented in ``fsapio-core``'s ``scenario.rs`` and in the
README. All lengths are metres, speeds m/s.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float, as_float_array


def _as_count(value: object, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an int; got {type(value).__name__}")
    if value < 0:
        raise ValueError(f"{name} must be >= 0; got {value}")
    return int(value)


class Cylinder:
    """A vertical cylinder standing on the ground: centre (x, y) in m, ``radius`` and
    ``height`` in m (it spans 0 ≤ z ≤ height)."""

    __slots__ = ("center_x", "center_y", "height", "radius")

    def __init__(self, center_x: float, center_y: float, radius: float, height: float) -> None:
        self.center_x = as_float(center_x, "center_x")
        self.center_y = as_float(center_y, "center_y")
        self.radius = as_float(radius, "radius")
        self.height = as_float(height, "height")
        for name in ("center_x", "center_y", "radius", "height"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite; got {getattr(self, name)}")
        if self.radius <= 0:
            raise ValueError(f"radius must be > 0; got {self.radius}")
        if self.height <= 0:
            raise ValueError(f"height must be > 0; got {self.height}")

    def as_tuple(self) -> tuple[float, float, float, float]:
        """``(center_x, center_y, radius, height)``."""
        return (self.center_x, self.center_y, self.radius, self.height)

    def __repr__(self) -> str:
        return (
            f"Cylinder(center_x={self.center_x}, center_y={self.center_y}, "
            f"radius={self.radius}, height={self.height})"
        )

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Cylinder) and self.as_tuple() == other.as_tuple()

    def __hash__(self) -> int:
        return hash(self.as_tuple())


class Scenario:
    """A scenario; build one with a named constructor or from arrays."""

    __slots__ = ("_native",)

    def __init__(self, native: _fsapio.Scenario) -> None:
        if not isinstance(native, _fsapio.Scenario):
            raise TypeError(
                "use Scenario.paper(), Scenario.antipodal(), … or Scenario.from_goals()"
            )
        self._native = native

    @classmethod
    def paper(cls, seed: int = 0, perturbation: float = 1.0) -> Scenario:
        """The paper's scenario: a V formation of 5 through two gates and a splitting
        cylinder, with 3 drones of cross traffic (8 drones). ``perturbation`` scales the
        Monte-Carlo shifts drawn from ``seed`` (0: the nominal geometry)."""
        return cls(
            _fsapio.Scenario.paper(_as_count(seed, "seed"), as_float(perturbation, "perturbation"))
        )

    @classmethod
    def antipodal(
        cls, n: int = 10, radius: float = 200.0, seed: int = 0, noise: float = 0.0
    ) -> Scenario:
        """``n`` drones on a circle of ``radius`` m swap to the opposite points; starts
        jittered by up to ±0.5 m × ``noise`` (0: exactly symmetric)."""
        return cls(
            _fsapio.Scenario.antipodal(
                _as_count(n, "n"),
                as_float(radius, "radius"),
                _as_count(seed, "seed"),
                as_float(noise, "noise"),
            )
        )

    @classmethod
    def crossing(cls, n: int = 5, seed: int = 0, perturbation: float = 1.0) -> Scenario:
        """Two V formations of ``n`` drones meeting head-on."""
        return cls(
            _fsapio.Scenario.crossing(
                _as_count(n, "n"), _as_count(seed, "seed"), as_float(perturbation, "perturbation")
            )
        )

    @classmethod
    def forest(cls, n: int = 10, n_obstacles: int = 40, seed: int = 0) -> Scenario:
        """``n`` drones abreast through ``n_obstacles`` random cylinders."""
        return cls(
            _fsapio.Scenario.forest(
                _as_count(n, "n"), _as_count(n_obstacles, "n_obstacles"), _as_count(seed, "seed")
            )
        )

    @classmethod
    def corridor(
        cls, n: int = 5, gap: float = 200.0, seed: int = 0, perturbation: float = 1.0
    ) -> Scenario:
        """A V formation of ``n`` through a corridor ``gap`` m wide."""
        return cls(
            _fsapio.Scenario.corridor(
                _as_count(n, "n"),
                as_float(gap, "gap"),
                _as_count(seed, "seed"),
                as_float(perturbation, "perturbation"),
            )
        )

    @classmethod
    def from_goals(
        cls,
        positions: ArrayLike,
        velocities: ArrayLike,
        goals: ArrayLike,
        obstacles: Sequence[Cylinder] = (),
        cruise_speed: float = 10.0,
    ) -> Scenario:
        """Drones with individual goals: each drone's target moves from its start to its
        goal at ``cruise_speed`` m/s. Default parameters (the paper's)."""
        cylinders = []
        for k, obstacle in enumerate(obstacles):
            if not isinstance(obstacle, Cylinder):
                raise TypeError(f"obstacles[{k}] must be a Cylinder; got {type(obstacle).__name__}")
            cylinders.append(obstacle.as_tuple())
        return cls(
            _fsapio.Scenario.from_goals(
                as_float_array(positions, "positions"),
                as_float_array(velocities, "velocities"),
                as_float_array(goals, "goals"),
                cylinders,
                as_float(cruise_speed, "cruise_speed"),
            )
        )

    @property
    def name(self) -> str:
        """The scenario's name."""
        return self._native.name

    @property
    def n_drones(self) -> int:
        """Number of drones N."""
        return self._native.n_drones

    @property
    def positions(self) -> NDArray[np.float64]:
        """(N, 3) initial positions, m."""
        return self._native.positions

    @property
    def velocities(self) -> NDArray[np.float64]:
        """(N, 3) initial velocities, m/s."""
        return self._native.velocities

    @property
    def goals(self) -> NDArray[np.float64]:
        """(N, 3) final targets (slots once every leader has arrived), m."""
        return self._native.goals

    @property
    def obstacles(self) -> list[Cylinder]:
        """The cylinders."""
        return [Cylinder(*c) for c in self._native.obstacles]

    def parameters(self) -> dict[str, dict[str, float | int | None]]:
        """Every scalar parameter, by section (sim, safety, apf, metrics)."""
        return self._native.parameters()

    def __repr__(self) -> str:
        return (
            f"Scenario({self.name!r}, n_drones={self.n_drones}, "
            f"obstacles={len(self._native.obstacles)})"
        )
