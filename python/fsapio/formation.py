"""Formations: groups flying behind a virtual leader (docs/method.md §6)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float, as_float_array
from fsapio._fsapio import InvalidArgumentError
from fsapio._parameters import default_real
from fsapio._scenario_arguments import body_radii, vector3


class Formation:
    """A group flying in formation behind a virtual leader.

    The leader flies from ``start`` to ``goal`` at ``cruise_speed`` and stops; member k's
    target is ``leader + Rot_z(heading) slots[k]``.

    Parameters
    ----------
    slots
        (K, 3), m, in the leader's frame (x forward, y left, z up).
    start
        (3,), m: the leader's start.
    goal
        (3,), m: the leader's goal.
    cruise_speed
        The leader's speed, m/s (``guidance.cruise_speed``).
    radii
        (K,), m: the members' body radii (None: each has ``metrics.body_radius``).
    """

    __slots__ = ("cruise_speed", "goal", "radii", "slots", "start")

    def __init__(
        self,
        slots: ArrayLike,
        start: ArrayLike,
        goal: ArrayLike,
        cruise_speed: float = default_real("guidance.cruise_speed"),
        radii: ArrayLike | None = None,
    ) -> None:
        self.slots = as_float_array(slots, "slots")
        if self.slots.ndim != 2 or self.slots.shape[1] != 3 or len(self.slots) == 0:
            raise InvalidArgumentError(
                f"slots has shape {self.slots.shape}; expected (K, 3) with K >= 1"
            )
        self.start = np.array(vector3(start, "start"))
        self.goal = np.array(vector3(goal, "goal"))
        self.cruise_speed = as_float(cruise_speed, "cruise_speed")
        self.radii = None if radii is None else body_radii(radii, len(self.slots), "radii")
        if self.radii is not None:
            overlap = _fsapio.first_overlap(self.slots, self.radii)
            if overlap is not None:
                i, j, distance, contact = overlap
                raise InvalidArgumentError(
                    f"slots: member {j} sits {distance:g} m from member {i}, closer than "
                    f"their body radii radii[{i}] + radii[{j}] ({contact:g} m)"
                )

    def initial_positions(self) -> NDArray[np.float64]:
        """(K, 3) slot positions at t = 0.

        Returns
        -------
        numpy.ndarray
            (K, 3), m.
        """
        route = self.goal - self.start
        heading = np.arctan2(route[1], route[0]) if np.hypot(route[0], route[1]) > 0 else 0.0
        c, s = np.cos(heading), np.sin(heading)
        rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        return self.start + self.slots @ rotation.T

    def initial_velocities(self) -> NDArray[np.float64]:
        """(K, 3): every member flying along the route at cruise speed.

        Returns
        -------
        numpy.ndarray
            (K, 3), m/s.
        """
        route = self.goal - self.start
        length = np.linalg.norm(route)
        direction = route / length if length > 0 else np.zeros(3)
        return np.tile(direction * self.cruise_speed, (len(self.slots), 1))
