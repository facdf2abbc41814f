"""A Gymnasium ``VectorEnv`` of many fsapio worlds stepped in one native call."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from fsapio import _fsapio
from fsapio._arrays import as_float_array, as_int, as_seed
from fsapio.envs._family import EnvOptions, ScenarioFamily, episode_seed
from fsapio.envs.observations import action_space, observation_fields, observation_space
from fsapio.envs.rewards import RewardWeights, drone_rewards
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario

#: The per-drone ``infos`` arrays, (num_envs, N) each.
DRONE_INFO_KEYS = (
    "progress",
    "collided",
    "conflict",
    "arrived",
    "shield_active",
    "shield_correction",
)


class FsapioVectorEnv(VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]):
    """``num_envs`` worlds of one scenario family; sub-environment w is world w with N
    drones (see :func:`fsapio.envs.vector_env` and ``docs/envs.md``).

    - observations (num_envs, N, D) float32, the rows of :mod:`fsapio.envs.observations`;
    - actions (num_envs, N, 3), m/s², absolute or residual as for the parallel env;
    - rewards (num_envs,): the sum of the drone rewards of the drones still flying at
      the start of the step; terminations: every drone of the world has terminated
      (arrived or collided); truncations: the scenario's duration (or ``max_steps``);
    - ``infos``: per drone (num_envs, N) ``drone_rewards``, ``active`` (still flying
      after the step) and the signals ``progress``, ``collided``, ``conflict``,
      ``arrived``, ``shield_active``, ``shield_correction``; each with its
      ``"_key"`` mask (all True), as Gymnasium's vector infos have.

    Autoreset is Gymnasium's next-step mode (``metadata["autoreset_mode"]``): the
    step after a world terminates or truncates resets it (its action is ignored, its
    reward 0) with an episode seed drawn from the environment's generator. All worlds
    step (or reset) in one native call, in parallel across worlds with the GIL
    released."""

    # A class attribute, as every Farama environment declares it.
    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}  # noqa: RUF012

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario,
        num_envs: int,
        *,
        controller: str = "fsa-apf",
        action: str = "absolute",
        shield: str | None = None,
        k: int = 4,
        reward: RewardWeights | Mapping[str, float] | None = None,
        max_steps: int | None = None,
        scenario_options: Mapping[str, Any] | None = None,
        safety_model: SafetyModel | None = None,
    ) -> None:
        self.num_envs = as_int(num_envs, "num_envs")
        if self.num_envs < 1:
            raise _fsapio.OutOfRangeError(f"num_envs must be >= 1; got {self.num_envs}")
        self.options = EnvOptions.checked(controller, action, shield, k, reward, max_steps)
        self.family = ScenarioFamily(scenario, scenario_options, safety_model)
        self.n_drones = self.family.n_drones
        params = self.family.parameters
        model = self.family.safety_model
        self.fields = observation_fields(self.options.k, model.n_features)
        drone_obs = observation_space(
            self.options.k, model.n_features, params["safety.perception_radius"]
        )
        drone_action = action_space(params["sim.a_max"])
        self.single_observation_space = batch_space(drone_obs, self.n_drones)
        self.single_action_space = batch_space(drone_action, self.n_drones)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._np_random, self._np_random_seed = seeding.np_random(None)
        self._worlds: _fsapio.Worlds | None = None
        self._active = np.zeros((self.num_envs, self.n_drones), dtype=bool)
        self._done = np.zeros(self.num_envs, dtype=bool)

    def _native_options(self) -> tuple[str, Any, int, bool, bool]:
        o = self.options
        native_model = self.family.safety_model._native
        return (o.controller, native_model, o.k, o.action == "residual", o.shield == "cbf")

    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Resets every world. ``seed`` (int s): world w gets episode seed s + w (as
        Gymnasium's vector envs seed their copies) and the generator is reseeded with
        s; a list gives each world's seed; None draws them from the generator.
        ``options`` are not used."""
        if seed is None:
            seeds = [episode_seed(self.np_random) for _ in range(self.num_envs)]
        elif isinstance(seed, Sequence):
            if len(seed) != self.num_envs:
                raise _fsapio.InvalidArgumentError(
                    f"seed: {len(seed)} seeds for {self.num_envs} worlds"
                )
            seeds = [as_seed(s) for s in seed]
            self._np_random, self._np_random_seed = seeding.np_random(seeds[0] % 2**63)
        else:
            first = as_seed(seed)
            seeds = [as_seed(first + w) for w in range(self.num_envs)]
            self._np_random, self._np_random_seed = seeding.np_random(first % 2**63)
        scenarios = [self.family.instance(s)._native for s in seeds]
        controller, model, k, residual, shield = self._native_options()
        self._worlds = _fsapio.Worlds(scenarios, seeds, controller, model, k, residual, shield)
        self._active[:] = True
        self._done[:] = False
        signals = self._worlds.signals()
        zeros = np.zeros((self.num_envs, self.n_drones))
        return self._worlds.observations(), self._infos(signals, zeros)

    def step(
        self, actions: NDArray[Any]
    ) -> tuple[
        NDArray[np.float32],
        NDArray[np.float64],
        NDArray[np.bool_],
        NDArray[np.bool_],
        dict[str, Any],
    ]:
        """Steps every world with ``actions`` (num_envs, N, 3), m/s², in one native
        call; worlds that finished on the last step are reset instead."""
        if self._worlds is None:
            raise _fsapio.InvalidArgumentError("actions: call reset() before step()")
        rows = as_float_array(actions, "actions")
        shape = (self.num_envs, self.n_drones, 3)
        if rows.shape != shape:
            raise _fsapio.ShapeError(f"actions has shape {rows.shape}; expected {shape}")
        if not np.all(np.isfinite(rows)):
            w, i, c = np.argwhere(~np.isfinite(rows))[0]
            raise _fsapio.NonFiniteError(
                f"actions contains a non-finite value ({rows[w, i, c]}) at world {w}, "
                f"drone {i}, column {c}"
            )
        resets = []
        for w in np.flatnonzero(self._done):
            seed = episode_seed(self.np_random)
            resets.append((int(w), self.family.instance(seed)._native, seed))
        was_reset = self._done.copy()
        self._active[was_reset] = True
        flying = self._active.copy()
        self._worlds.step(rows, flying, resets)
        signals = self._worlds.signals()
        drone_rewards_now = np.where(
            flying & ~was_reset[:, None], drone_rewards(self.options.reward, signals), 0.0
        )
        finished = (signals["collided"] | signals["arrived"]) & ~was_reset[:, None]
        self._active &= ~finished
        steps = signals["step_index"].astype(np.int64)
        limit = (
            signals["total_steps"].astype(np.int64)
            if self.options.max_steps is None
            else np.full(self.num_envs, self.options.max_steps)
        )
        terminated = ~self._active.any(axis=1) & ~was_reset
        truncated = (steps >= limit) & ~terminated & ~was_reset
        self._done = terminated | truncated
        rewards = drone_rewards_now.sum(axis=1)
        infos = self._infos(signals, drone_rewards_now)
        return self._worlds.observations(), rewards, terminated, truncated, infos

    def _infos(self, signals: dict[str, Any], drone_rewards_now: NDArray[Any]) -> dict[str, Any]:
        infos: dict[str, Any] = {key: signals[key] for key in DRONE_INFO_KEYS}
        infos["drone_rewards"] = drone_rewards_now
        infos["active"] = self._active.copy()
        for key in list(infos):
            infos[f"_{key}"] = np.ones(self.num_envs, dtype=bool)
        return infos

    def world_state(self, index: int) -> str:
        """World ``index``'s simulation state as JSON (:meth:`fsapio.Simulation.get_state`)."""
        if self._worlds is None:
            raise _fsapio.InvalidArgumentError("world_state: call reset() first")
        return self._worlds.world_state(as_int(index, "index"))

    def close_extras(self, **kwargs: Any) -> None:
        """Frees the worlds."""
        self._worlds = None
