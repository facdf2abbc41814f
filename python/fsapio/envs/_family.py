"""The scenario family an environment draws its episodes from, and the options both
environments share (checked once, with errors naming the option)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fsapio import _fsapio
from fsapio._arrays import as_int
from fsapio._limits import MAX_SEED
from fsapio.calibration import default_frame
from fsapio.envs.observations import MAX_NEIGHBORS
from fsapio.envs.rewards import RewardWeights
from fsapio.safety import SafetyModel
from fsapio.scenario import NOMINAL_OPTIONS, SCENARIO_NAMES, Scenario

#: The action modes: the policy's acceleration as flown, or added to the controller's.
ACTION_MODES = ("absolute", "residual")
#: The shields: the CBF safety filter of docs/method.md §4b, or none.
SHIELDS = ("cbf", None)


class ScenarioFamily:
    """Where an episode's scenario comes from.

    - a built-in name ([`fsapio.SCENARIO_NAMES`][fsapio.SCENARIO_NAMES], with ``scenario_options``
      for its constructor): episode seed s gives the Monte-Carlo instance ``Scenario.named(name,
      seed=s, **scenario_options)``, flown with controller seed s;
    - a scenario file or a [`fsapio.Scenario`][fsapio.Scenario]: one fixed geometry, the seed
      seeds the controller's random stream only.

    Every instance is scored in one frozen frame: ``safety_model`` if given, else the
    default frame of the nominal instance ([`fsapio.default_frame`][fsapio.default_frame], as
    [`fsapio.compare`][fsapio.compare] picks it), so scores mean the same across episodes."""

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario,
        scenario_options: Mapping[str, Any] | None,
        safety_model: SafetyModel | None,
    ) -> None:
        self.name: str | None = None
        self.options: dict[str, Any] = dict(scenario_options or {})
        if isinstance(scenario, Scenario):
            self.fixed: Scenario | None = scenario
        elif isinstance(scenario, str) and scenario in SCENARIO_NAMES:
            self.name = scenario
            self.fixed = None
        elif isinstance(scenario, (str, os.PathLike)) and Path(scenario).is_file():
            self.fixed = Scenario.load(scenario)
        else:
            raise _fsapio.InvalidArgumentError(
                f"scenario: {scenario!r} is neither a fsapio.Scenario, a built-in name "
                f"({', '.join(SCENARIO_NAMES)}) nor a scenario file"
            )
        if self.fixed is not None and self.options:
            raise _fsapio.InvalidArgumentError(
                "scenario_options: only for a built-in scenario name (a Scenario or a file "
                "has its geometry already)"
            )
        nominal = self._nominal()
        self.n_drones = nominal.n_drones
        if safety_model is not None and not isinstance(safety_model, SafetyModel):
            raise TypeError("safety_model must be a fsapio.SafetyModel or None")
        self.safety_model = default_frame(nominal) if safety_model is None else safety_model
        self.parameters = nominal.parameters()

    def _nominal(self) -> Scenario:
        if self.fixed is not None:
            return self.fixed
        assert self.name is not None
        extra = NOMINAL_OPTIONS.get(self.name, {})
        return Scenario.named(self.name, **{"seed": 0, **self.options, **extra})

    def instance(self, seed: int) -> Scenario:
        """The scenario of an episode seeded with ``seed``."""
        if self.fixed is not None:
            return self.fixed
        assert self.name is not None
        scenario = Scenario.named(self.name, **{**self.options, "seed": seed})
        if scenario.n_drones != self.n_drones:
            raise _fsapio.InvalidArgumentError(
                f"scenario: instance {seed} has {scenario.n_drones} drones, the family "
                f"{self.n_drones}; the options must fix the drone count"
            )
        return scenario


@dataclass(frozen=True)
class EnvOptions:
    """The options of [`fsapio.envs.parallel_env`][fsapio.envs.parallel_env] and
    [`fsapio.envs.vector_env`][fsapio.envs.vector_env] (documented there), checked."""

    controller: str
    action: str
    shield: str | None
    k: int
    reward: RewardWeights
    max_steps: int | None

    @classmethod
    def checked(
        cls,
        controller: str,
        action: str,
        shield: str | None,
        k: object,
        reward: RewardWeights | Mapping[str, float] | None,
        max_steps: object,
    ) -> EnvOptions:
        """The options, each checked (an error names it)."""
        names = [c for c in _fsapio.CONTROLLER_NAMES if c != "orca"]
        if not isinstance(controller, str) or controller not in names:
            raise _fsapio.InvalidArgumentError(
                f"controller: unknown {controller!r}; one of {', '.join(names)}"
            )
        if action not in ACTION_MODES:
            raise _fsapio.InvalidArgumentError(
                f"action: {action!r}; one of {', '.join(ACTION_MODES)}"
            )
        if shield not in SHIELDS:
            raise _fsapio.InvalidArgumentError(f"shield: {shield!r}; 'cbf' or None")
        k_value = as_int(k, "k")
        if not 0 <= k_value <= MAX_NEIGHBORS:
            raise _fsapio.OutOfRangeError(
                f"k must be in [0, {MAX_NEIGHBORS}] neighbours; got {k_value}"
            )
        if reward is None:
            weights = RewardWeights()
        elif isinstance(reward, RewardWeights):
            weights = reward
        elif isinstance(reward, Mapping):
            weights = RewardWeights.from_mapping(reward)
        else:
            raise TypeError("reward must be a RewardWeights, a mapping of weights or None")
        steps = None if max_steps is None else as_int(max_steps, "max_steps")
        if steps is not None and steps < 1:
            raise _fsapio.OutOfRangeError(f"max_steps must be >= 1 or None; got {steps}")
        return cls(controller, action, shield, k_value, weights, steps)


def episode_seed(rng: np.random.Generator) -> int:
    """A fresh episode seed from an environment's generator (for resets without one),
    uniform in [0, 2⁶⁴ − 1]."""
    return int(rng.integers(0, MAX_SEED, dtype=np.uint64, endpoint=True))


def checked_seed(value: object, name: str = "seed") -> int:
    """``value`` as an episode seed: an int in [0, 2⁶⁴ − 1] (the core's seeds are u64),
    else a ``TypeError`` or an ``OutOfRangeError`` naming ``name``. Every seed in range
    is its own episode: none is reduced modulo anything."""
    seed = as_int(value, name)
    if not 0 <= seed <= MAX_SEED:
        raise _fsapio.OutOfRangeError(f"{name} must be in [0, 2**64 - 1]; got {seed}")
    return seed


def seeded_generator(seed: int | Sequence[int]) -> tuple[np.random.Generator, int]:
    """An environment's generator seeded with ``seed`` (an int, or every int of a
    sequence: different sequences give different generators), and the seed entropy
    (Gymnasium's ``np_random_seed``)."""
    sequence = np.random.SeedSequence(seed if isinstance(seed, int) else list(seed))
    entropy = sequence.entropy
    return np.random.Generator(np.random.PCG64(sequence)), (
        entropy if isinstance(entropy, int) else -1
    )


def real_rows(value: object, name: str) -> NDArray[np.float64]:
    """``value`` as a float64 array; a ``TypeError`` naming ``name`` if it holds
    complex numbers (their imaginary part would be dropped), strings or objects."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as error:
        raise TypeError(f"{name} must be an array of real numbers (m/s²): {error}") from None
    if np.iscomplexobj(array):
        raise TypeError(f"{name} must be real numbers (m/s²); got complex values")
    if array.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be real numbers (m/s²); got dtype {array.dtype}")
    return np.ascontiguousarray(array, dtype=np.float64)
