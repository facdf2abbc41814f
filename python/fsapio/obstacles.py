"""Obstacles: vertical cylinders standing on the ground (spheres and boxes may join)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fsapio._arrays import as_float
from fsapio._fsapio import InvalidArgumentError


class Cylinder:
    """A vertical cylinder standing on the ground (it spans 0 ≤ z ≤ height).

    Parameters
    ----------
    center_x
        The centre's x, m.
    center_y
        The centre's y, m.
    radius
        m, > 0.
    height
        m, > 0.
    """

    __slots__ = ("center_x", "center_y", "height", "radius")

    def __init__(self, center_x: float, center_y: float, radius: float, height: float) -> None:
        self.center_x = as_float(center_x, "center_x")
        self.center_y = as_float(center_y, "center_y")
        self.radius = as_float(radius, "radius")
        self.height = as_float(height, "height")
        for name in ("center_x", "center_y", "radius", "height"):
            if not np.isfinite(getattr(self, name)):
                raise InvalidArgumentError(f"{name} must be finite; got {getattr(self, name)}")
        if self.radius <= 0:
            raise InvalidArgumentError(f"radius must be > 0; got {self.radius}")
        if self.height <= 0:
            raise InvalidArgumentError(f"height must be > 0; got {self.height}")

    def as_tuple(self) -> tuple[float, float, float, float]:
        """``(center_x, center_y, radius, height)``.

        Returns
        -------
        tuple of float
            m each.
        """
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


def cylinder_tuples(obstacles: Sequence[Cylinder]) -> list[tuple[float, float, float, float]]:
    """``obstacles`` as (center_x, center_y, radius, height) tuples for the native module;
    a ``TypeError`` naming the index of anything that is not a [`Cylinder`][fsapio.Cylinder]."""
    if isinstance(obstacles, Cylinder):
        obstacles = [obstacles]
    out = []
    for k, obstacle in enumerate(obstacles):
        if not isinstance(obstacle, Cylinder):
            raise TypeError(
                f"obstacles[{k}] must be a fsapio.Cylinder; got {type(obstacle).__name__}"
            )
        out.append(obstacle.as_tuple())
    return out
