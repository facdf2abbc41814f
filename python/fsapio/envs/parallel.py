"""A PettingZoo ``ParallelEnv`` over one fsapio world: agents are drones."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from numpy.typing import NDArray
from pettingzoo import ParallelEnv

from fsapio import _fsapio
from fsapio._arrays import as_seed
from fsapio.envs._family import EnvOptions, ScenarioFamily, episode_seed
from fsapio.envs.observations import action_space, observation_fields, observation_space
from fsapio.envs.rewards import RewardWeights, drone_rewards
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario

#: The per-drone entries of ``infos`` after a step.
INFO_KEYS = ("progress", "collided", "conflict", "arrived", "shield_active", "shield_correction")


class FsapioParallelEnv(ParallelEnv[str, NDArray[np.float32], NDArray[np.float32]]):
    """Drones of an fsapio scenario as PettingZoo agents (see
    :func:`fsapio.envs.parallel_env` for the options and ``docs/envs.md``).

    Agents ``"drone_0"`` … ``"drone_{N-1}"``. A drone terminates when it arrives
    (within ``metrics.arrival_tolerance`` of its final target) or collides; every
    drone still flying is truncated at the scenario's duration (or ``max_steps``). A
    drone whose episode ended stays in the world, flown by the scenario's controller,
    so the others still have to avoid it.

    ``infos[agent]`` after a step: ``progress`` (m), ``collided``, ``conflict``,
    ``arrived``, ``shield_active`` (the shield changed the action) and
    ``shield_correction`` (‖a_flown − a_requested‖, m/s², 0 without the shield)."""

    # A class attribute, as every Farama environment declares it.
    metadata: dict[str, Any] = {"name": "fsapio_v0", "render_modes": [], "is_parallelizable": True}  # noqa: RUF012

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario,
        *,
        controller: str = "fsa-apf",
        action: str = "absolute",
        shield: str | None = None,
        k: int = 4,
        reward: RewardWeights | Mapping[str, float] | None = None,
        max_steps: int | None = None,
        scenario_options: Mapping[str, Any] | None = None,
        safety_model: SafetyModel | None = None,
        render_mode: None = None,
    ) -> None:
        if render_mode is not None:
            raise _fsapio.InvalidArgumentError("render_mode: fsapio envs do not render; use None")
        self.render_mode = render_mode
        self.options = EnvOptions.checked(controller, action, shield, k, reward, max_steps)
        self.family = ScenarioFamily(scenario, scenario_options, safety_model)
        n = self.family.n_drones
        self.possible_agents: list[str] = [f"drone_{i}" for i in range(n)]
        self.agents: list[str] = []
        params = self.family.parameters
        model = self.family.safety_model
        self.fields = observation_fields(self.options.k, model.n_features)
        space = observation_space(
            self.options.k, model.n_features, params["safety.perception_radius"]
        )
        self._observation_spaces = {a: space for a in self.possible_agents}
        self._action_spaces = {a: action_space(params["sim.a_max"]) for a in self.possible_agents}
        self._np_random, self._np_random_seed = seeding.np_random(None)
        self._worlds: _fsapio.Worlds | None = None
        self._active = np.zeros(n, dtype=bool)
        self._max_steps = 0

    def observation_space(self, agent: str) -> spaces.Space[Any]:
        """The Box of a drone's observation row (``docs/envs.md``); the same object on
        every call, as PettingZoo asks."""
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space[Any]:
        """The Box of a drone's acceleration, m/s², components within ±a_max."""
        return self._action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, NDArray[np.float32]], dict[str, dict[str, Any]]]:
        """Starts an episode. ``seed`` reseeds the environment's generator and is the
        episode's seed (Monte-Carlo instance and controller stream); without one the
        next episode seed is drawn from the generator. ``options`` are not used."""
        if seed is not None:
            self._np_random, self._np_random_seed = seeding.np_random(as_seed(seed) % 2**63)
            episode = as_seed(seed)
        else:
            episode = episode_seed(self._np_random)
        scenario = self.family.instance(episode)
        self._worlds = _fsapio.Worlds(
            [scenario._native],
            [episode],
            self.options.controller,
            self.family.safety_model._native,
            self.options.k,
            self.options.action == "residual",
            self.options.shield == "cbf",
        )
        self.agents = list(self.possible_agents)
        self._active[:] = True
        total = int(self._worlds.signals()["total_steps"][0])
        self._max_steps = total if self.options.max_steps is None else self.options.max_steps
        obs = self._worlds.observations()[0]
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}, {a: {} for a in self.agents}

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[
        dict[str, NDArray[np.float32]],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Flies one step Δt with an acceleration (3,) per live agent (m/s²; absolute,
        or added to the controller's command with ``action="residual"``)."""
        if self._worlds is None:
            raise _fsapio.InvalidArgumentError("actions: call reset() before step()")
        if not self.agents:
            raise _fsapio.InvalidArgumentError(
                "actions: every agent has finished; call reset() for a new episode"
            )
        rows = self._action_rows(actions)
        self._worlds.step(rows[None], self._active[None].copy(), [])
        signals = self._worlds.signals()
        obs = self._worlds.observations()[0]
        rewards = drone_rewards(self.options.reward, signals)[0]
        finished = signals["collided"][0] | signals["arrived"][0]
        out_of_time = int(signals["step_index"][0]) >= self._max_steps
        index = {a: i for i, a in enumerate(self.possible_agents)}
        live = self.agents
        observations = {a: obs[index[a]] for a in live}
        reward = {a: float(rewards[index[a]]) for a in live}
        terminated = {a: bool(finished[index[a]]) for a in live}
        truncated = {a: out_of_time and not terminated[a] for a in live}
        infos = {a: {k: signals[k][0][index[a]].item() for k in INFO_KEYS} for a in live}
        self.agents = [a for a in live if not (terminated[a] or truncated[a])]
        self._active[:] = False
        self._active[[index[a] for a in self.agents]] = True
        return observations, reward, terminated, truncated, infos

    def _action_rows(self, actions: Mapping[str, Any]) -> NDArray[np.float64]:
        """The (N, 3) float64 rows of ``actions`` (zeros for drones no longer flying),
        with errors naming the agent."""
        if not isinstance(actions, Mapping):
            raise TypeError(f"actions must be a dict of agent -> (3,) array; got {actions!r}")
        unknown = sorted(set(actions) - set(self.agents))
        if unknown:
            raise _fsapio.InvalidArgumentError(
                f"actions: {unknown[0]!r} is not a live agent (live: {len(self.agents)})"
            )
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise _fsapio.InvalidArgumentError(f"actions: no action for live agent {missing[0]!r}")
        rows = np.zeros((len(self.possible_agents), 3), dtype=np.float64)
        for agent, value in actions.items():
            try:
                row = np.asarray(value, dtype=np.float64)
            except (TypeError, ValueError):
                raise TypeError(f"actions[{agent!r}] must be 3 real numbers") from None
            if row.shape != (3,):
                raise _fsapio.ShapeError(
                    f"actions[{agent!r}] has shape {row.shape}; expected (3,) (m/s²)"
                )
            if not np.all(np.isfinite(row)):
                raise _fsapio.NonFiniteError(f"actions[{agent!r}] is not finite: {row.tolist()}")
            rows[int(agent.removeprefix("drone_"))] = row
        return rows

    def world_state(self) -> str:
        """The current simulation state as JSON (:meth:`fsapio.Simulation.get_state`)."""
        if self._worlds is None:
            raise _fsapio.InvalidArgumentError("world_state: call reset() first")
        return self._worlds.world_state(0)

    def render(self) -> None:
        """fsapio environments do not render (``render_mode`` is None)."""
        return None

    def close(self) -> None:
        """Frees the world."""
        self._worlds = None
