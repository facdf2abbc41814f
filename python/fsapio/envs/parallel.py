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
from fsapio.envs._calls import CallGuard, all_or_nothing
from fsapio.envs._family import (
    EnvOptions,
    ScenarioFamily,
    checked_seed,
    episode_seed,
    real_rows,
    seeded_generator,
)
from fsapio.envs.observations import action_space, observation_fields, observation_space
from fsapio.envs.rendering import RENDER_MODES, TopView, check_render_mode, zones_of
from fsapio.envs.rewards import RewardWeights, drone_rewards
from fsapio.safety import SafetyModel
from fsapio.scenario import Scenario

#: The key of the generator's state in what is saved for an undo.
_GENERATOR_STATE = "generator state"
#: The attributes a reset or a step changes (saved for an undo).
_EPISODE = (
    "_worlds",
    "_scenario",
    "_view",
    "agents",
    "_active",
    "_max_steps",
    "_np_random",
    "_np_random_seed",
)

#: The per-drone entries of ``infos`` after a step.
INFO_KEYS = ("progress", "collided", "conflict", "arrived", "shield_active", "shield_correction")


class FsapioParallelEnv(ParallelEnv[str, NDArray[np.float32], NDArray[np.float32]]):
    """Drones of an fsapio scenario as PettingZoo agents (``docs/envs.md``).

    Agents ``"drone_0"`` … ``"drone_{N-1}"``. A drone terminates when it arrives (within
    ``metrics.arrival_tolerance`` of its final target) or collides; every drone still flying
    is truncated at the scenario's duration (or ``max_steps``). A drone whose episode ended
    stays in the world, flown by the scenario's controller, so the others still have to
    avoid it.

    ``infos[agent]`` after a step: ``progress`` (m), ``collided``, ``conflict``,
    ``arrived``, ``shield_active`` (the shield changed the action) and ``shield_correction``
    (‖a_flown − a_requested‖, m/s², 0 without the shield).

    **After every drone has finished** (``agents`` empty), ``step({})`` is a no-op that
    returns five empty dicts and leaves the world as it is, as PettingZoo's own environments
    do (an AEC environment converted with ``aec_to_parallel``). That is what lets
    SuperSuit's ``black_death_v3`` end the episode, whose own test of "every agent done" is
    then true; ``reset()`` starts the next one.

    ``render_mode="rgb_array"``: [`render`][fsapio.envs.FsapioParallelEnv.render] returns the
    top view as an (H, W, 3) uint8 frame ([`fsapio.envs.rendering`][fsapio.envs.rendering]).
    An environment is used by one thread at a time
    ([`fsapio.envs.EnvInUseError`][fsapio.envs.EnvInUseError] otherwise); ``reset`` and
    ``step`` are all or nothing under Ctrl-C (``fsapio.envs._calls``). A pickled or copied
    environment keeps its options and generator, not its episode: reset it before stepping
    (as SuperSuit's ``concat_vec_envs_v1`` does with its copies).

    Parameters
    ----------
    scenario
        A built-in name (episode seed s → ``Scenario.named(name, seed=s,
        **scenario_options)``), a scenario file or a [`fsapio.Scenario`][fsapio.Scenario].
    controller
        The scenario controller that gives the residual mode its base command and flies
        drones whose episode has ended.
    action
        ``"absolute"`` (the policy's acceleration is flown) or ``"residual"`` (added to the
        controller's command for the current state).
    shield
        ``"cbf"`` (every command goes through the safety filter of docs/method.md §4b before
        it flies) or None.
    k
        Neighbours observed.
    reward
        [`RewardWeights`][fsapio.envs.RewardWeights] or a mapping of some of its fields.
    max_steps
        Episode length (default: the scenario's duration).
    scenario_options
        Options of a built-in scenario's constructor (``n``, ``perturbation``, …).
    safety_model
        The frozen frame (default: calibrated on the nominal instance).
    render_mode
        None or ``"rgb_array"`` ([`fsapio.envs.rendering`][fsapio.envs.rendering]).
    """

    # A class attribute, as every Farama environment declares it.
    metadata: dict[str, Any] = {  # noqa: RUF012
        "name": "fsapio_v0",
        "render_modes": list(RENDER_MODES),
        "is_parallelizable": True,
        "render_fps": 10,
    }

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
        render_mode: str | None = None,
    ) -> None:
        self.render_mode = check_render_mode(render_mode)
        self._guard = CallGuard()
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
        self._scenario: Scenario | None = None
        self._view: TopView | None = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state.update(_worlds=None, agents=[], _view=None, _scenario=None)
        state["_active"] = np.zeros_like(self._active)
        return state

    def observation_space(self, agent: str) -> spaces.Space[Any]:
        """The Box of a drone's observation row (``docs/envs.md``); the same object on every call,
        as PettingZoo asks.

        Parameters
        ----------
        agent
            An agent name, ``"drone_<i>"``.

        Returns
        -------
        gymnasium.spaces.Box
            (D,) float32.
        """
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space[Any]:
        """The Box of a drone's acceleration, m/s², components within ±a_max.

        Parameters
        ----------
        agent
            An agent name, ``"drone_<i>"``.

        Returns
        -------
        gymnasium.spaces.Box
            (3,) float32.
        """
        return self._action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, NDArray[np.float32]], dict[str, dict[str, Any]]]:
        """Starts an episode.

        Parameters
        ----------
        seed
            An int in [0, 2⁶⁴ − 1]: reseeds the environment's generator and is the episode's
            seed (Monte-Carlo instance and controller stream); without one the next episode seed
            is drawn from the generator.
        options
            Not used.

        Returns
        -------
        tuple
            ``(observations, infos)``, dicts by agent.
        """
        with self._guard.exclusive("reset"):
            saved = self._saved(generator=True)
            with all_or_nothing() as undos:
                undos.append(lambda: self._restore(saved))
                if seed is None:
                    episode = episode_seed(self._np_random)
                else:
                    episode = checked_seed(seed)
                    self._np_random, self._np_random_seed = seeded_generator(episode)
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
                self._scenario = scenario
                self._view = None
                self.agents = list(self.possible_agents)
                self._active = np.ones(len(self.possible_agents), dtype=bool)
                total = int(self._worlds.signals()["total_steps"][0])
                self._max_steps = (
                    total if self.options.max_steps is None else self.options.max_steps
                )
                obs = self._worlds.observations()[0]
            return {a: obs[i] for i, a in enumerate(self.possible_agents)}, {
                a: {} for a in self.possible_agents
            }

    def _saved(self, generator: bool = False) -> dict[str, Any]:
        """What [`reset`][fsapio.envs.FsapioParallelEnv.reset] and
        [`step`][fsapio.envs.FsapioParallelEnv.step] change, for an undo (lists and arrays copied;
        the generator's state too when ``generator``: only a reset draws from it)."""
        saved = {name: self.__dict__[name] for name in _EPISODE}
        saved["agents"] = list(self.agents)
        saved["_active"] = self._active.copy()
        if generator:
            saved[_GENERATOR_STATE] = self._np_random.bit_generator.state
        return saved

    def _restore(self, saved: dict[str, Any]) -> None:
        """Puts back what ``_saved`` saved (the generator's state too, if saved)."""
        self.__dict__.update({k: v for k, v in saved.items() if k != _GENERATOR_STATE})
        if _GENERATOR_STATE in saved:
            self._np_random.bit_generator.state = saved[_GENERATOR_STATE]

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[
        dict[str, NDArray[np.float32]],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Flies one step Δt.

        Once every agent has finished, ``step({})`` returns five empty dicts and changes nothing
        (see the class docs).

        Parameters
        ----------
        actions
            An acceleration (3,) per live agent, m/s²: absolute, or added to the controller's
            command with ``action="residual"``.

        Returns
        -------
        tuple
            ``(observations, rewards, terminations, truncations, infos)``, dicts by agent.
        """
        with self._guard.exclusive("step"):
            worlds = self._worlds
            if worlds is None:
                raise _fsapio.InvalidArgumentError("actions: call reset() before step()")
            rows = self._action_rows(actions)
            if not self.agents:
                return {}, {}, {}, {}, {}
            saved = self._saved()
            with all_or_nothing() as undos:
                worlds.step(rows[None], self._active[None].copy(), [])
                undos.append(worlds.undo_step)
                undos.append(lambda: self._restore(saved))
                signals = worlds.signals()
                obs = worlds.observations()[0]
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
                active = np.zeros(len(self.possible_agents), dtype=bool)
                active[[index[a] for a in self.agents]] = True
                self._active = active
            return observations, reward, terminated, truncated, infos

    def _action_rows(self, actions: Mapping[str, Any]) -> NDArray[np.float64]:
        """The (N, 3) float64 rows of ``actions`` (zeros for drones no longer flying),
        with errors naming the agent."""
        if not isinstance(actions, Mapping):
            raise TypeError(f"actions must be a dict of agent -> (3,) array; got {actions!r}")
        unknown = sorted(set(actions) - set(self.agents))
        if unknown:
            after = "" if self.agents else "; every agent has finished: step({}) is a no-op"
            raise _fsapio.InvalidArgumentError(
                f"actions: {unknown[0]!r} is not a live agent (live: {len(self.agents)}){after}"
            )
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise _fsapio.InvalidArgumentError(f"actions: no action for live agent {missing[0]!r}")
        rows = np.zeros((len(self.possible_agents), 3), dtype=np.float64)
        for agent, value in actions.items():
            row = real_rows(value, f"actions[{agent!r}]")
            if row.shape != (3,):
                raise _fsapio.ShapeError(
                    f"actions[{agent!r}] has shape {row.shape}; expected (3,) (m/s²)"
                )
            if not np.all(np.isfinite(row)):
                raise _fsapio.NonFiniteError(f"actions[{agent!r}] is not finite: {row.tolist()}")
            rows[int(agent.removeprefix("drone_"))] = row
        return rows

    def world_state(self) -> str:
        """The current simulation state as JSON
        ([`fsapio.Simulation.get_state`][fsapio.Simulation.get_state]).

        Returns
        -------
        str
            JSON text.
        """
        with self._guard.exclusive("world_state"):
            if self._worlds is None:
                raise _fsapio.InvalidArgumentError("world_state: call reset() first")
            return self._worlds.world_state(0)

    def render(self) -> NDArray[np.uint8] | None:
        """With ``render_mode="rgb_array"``, the world seen from above as an (H, W, 3)
        uint8 frame ([`fsapio.envs.rendering`][fsapio.envs.rendering]); None without a render mode.

        Returns
        -------
        numpy.ndarray or None
            (H, W, 3) uint8, or None.
        """
        with self._guard.exclusive("render"):
            if self.render_mode is None:
                return None
            worlds, scenario = self._worlds, self._scenario
            if worlds is None or scenario is None:
                raise _fsapio.InvalidArgumentError("render: call reset() first")
            if self._view is None:
                heading = f"{scenario.name}: {len(self.possible_agents)} drones"
                self._view = TopView(scenario, self.family.parameters["sim.dt"], heading)
            step = int(worlds.signals()["step_index"][0])
            zones = zones_of(worlds.observations()[0], self.fields["zone"])
            return self._view.frame(worlds.positions()[0], zones, self._active, step)

    def close(self) -> None:
        """Frees the world."""
        with self._guard.exclusive("close"):
            self._worlds = None
            self._view = None
