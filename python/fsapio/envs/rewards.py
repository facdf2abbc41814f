"""The reward of the learning environments: a weighted sum of per-drone step signals.

For drone i after a step (the signals of [`fsapio.envs`][fsapio.envs]; see ``docs/envs.md``)::

    rᵢ = w_progress · progressᵢ          progress: distance closed to the target, m
       + w_arrival  · arrivedᵢ           1 on the step the drone arrives (it then terminates)
       + w_collision · collidedᵢ         1 on the step it collides (it then terminates)
       + w_conflict · conflictᵢ          1 on every step within conflict distance
       + w_effort   · effortᵢ            ‖clip(a)‖² Δt, m²/s³ (a: the command flown)
       + w_shield   · shield_correctionᵢ ‖a_flown − a_requested‖, m/s²

The defaults reward getting to the target (1 per metre, 10 on arrival) and punish a
collision (−100) far more than anything a drone can gain by cutting corners on one
step, with a small cost per conflict step (−0.1) and for control effort (−0.01 per
m²/s³). ``w_shield`` (default 0) lets a shielded policy pay for the corrections it
leaves to the shield, so that it learns to need them less. A drone whose episode has
ended gets 0.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fsapio import _fsapio


@dataclass(frozen=True)
class RewardWeights:
    """The weights of the reward (see the module docs); any may be 0 or negative.

    Parameters
    ----------
    progress
        w_progress, per metre closed to the target.
    arrival
        w_arrival, on the step the drone arrives.
    collision
        w_collision, on the step it collides.
    conflict
        w_conflict, on every step within conflict distance.
    effort
        w_effort, per m²/s³ of ``‖clip(a)‖² Δt``.
    shield
        w_shield, per m/s² of ``‖a_flown − a_requested‖``.

    Raises
    ------
    TypeError
        A weight that is not a real number, naming ``reward.<field>``.
    NonFiniteError
        A weight that is not finite, naming ``reward.<field>``.
    """

    progress: float = 1.0
    arrival: float = 10.0
    collision: float = -100.0
    conflict: float = -0.1
    effort: float = -0.01
    shield: float = 0.0

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
                raise TypeError(f"reward.{field.name} must be a real number; got {value!r}")
            if not np.isfinite(value):
                raise _fsapio.NonFiniteError(f"reward.{field.name} must be finite; got {value}")

    @classmethod
    def from_mapping(cls, weights: Mapping[str, float]) -> RewardWeights:
        """Weights from a mapping of some of the field names (the others default).

        Parameters
        ----------
        weights
            Field names to weights.

        Returns
        -------
        RewardWeights
            The weights.

        Raises
        ------
        ValueError
            An unknown name or a non-finite weight.
        """
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(weights) - known)
        if unknown:
            raise _fsapio.InvalidArgumentError(
                f"reward: unknown weight {unknown[0]!r}; the weights are {', '.join(sorted(known))}"
            )
        return cls(**weights)


def drone_rewards(
    weights: RewardWeights, signals: Mapping[str, NDArray[Any]]
) -> NDArray[np.float64]:
    """rᵢ of every drone from a step's ``signals``.

    Parameters
    ----------
    weights
        The weights.
    signals
        The step's signals by name (``progress``, ``arrived``, ``collided``,
        ``conflict``, ``effort``, ``shield_correction``), arrays of one shape.

    Returns
    -------
    numpy.ndarray
        The rewards, in the shape of the signal arrays.
    """

    def signal(name: str) -> NDArray[np.float64]:
        return np.asarray(signals[name], dtype=np.float64)

    return (
        weights.progress * signal("progress")
        + weights.arrival * signal("arrived")
        + weights.collision * signal("collided")
        + weights.conflict * signal("conflict")
        + weights.effort * signal("effort")
        + weights.shield * signal("shield_correction")
    )
