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
from fsapio._arrays import as_int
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

#: The per-drone ``infos`` arrays, (num_envs, N) each.
DRONE_INFO_KEYS = (
    "progress",
    "collided",
    "conflict",
    "arrived",
    "shield_active",
    "shield_correction",
)
#: The autoreset modes a vector env can run in.
AUTORESET_MODES = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)
#: The key of the generator's state in what is saved for an undo.
_GENERATOR_STATE = "generator state"
#: The attributes a reset or a step changes (saved for an undo).
_EPISODE = ("_worlds", "_scenarios", "_views", "_active", "_done", "_np_random", "_np_random_seed")


def checked_autoreset_mode(mode: object) -> AutoresetMode:
    """``mode`` (an ``AutoresetMode`` of ``AUTORESET_MODES``, its value such as
    ``"SameStep"``, or its name such as ``"same_step"``) as an ``AutoresetMode``; an
    error naming ``autoreset_mode`` otherwise."""
    found = None
    if isinstance(mode, AutoresetMode):
        found = mode
    elif isinstance(mode, str):
        by_text = {m.value.lower(): m for m in AutoresetMode} | {
            m.name.lower(): m for m in AutoresetMode
        }
        found = by_text.get(mode.lower())
    if found not in AUTORESET_MODES:
        names = ", ".join(f"AutoresetMode.{m.name}" for m in AUTORESET_MODES)
        raise _fsapio.InvalidArgumentError(f"autoreset_mode: {mode!r}; one of {names}")
    assert found is not None
    return found


class FsapioVectorEnv(VectorEnv[NDArray[np.float32], NDArray[np.float32], NDArray[Any]]):
    """``num_envs`` worlds of one scenario family; sub-environment w is world w with N drones
    (``docs/envs.md``).

    - observations (num_envs, N, D) float32, the rows of ``fsapio.envs.observations``;
    - actions (num_envs, N, 3), m/s², absolute or residual as for the parallel env;
    - rewards (num_envs,): the sum of the drone rewards of the drones still flying at the
      start of the step; terminations: every drone of the world has terminated (arrived or
      collided); truncations: the scenario's duration (or ``max_steps``);
    - ``infos``: per drone (num_envs, N) ``drone_rewards``, ``active`` (still flying after
      the step) and the signals ``progress``, ``collided``, ``conflict``, ``arrived``,
      ``shield_active``, ``shield_correction``; each with its ``"_key"`` mask (all True), as
      Gymnasium's vector infos have.

    A reset world's episode seed is drawn from the environment's generator. All worlds step
    (or reset) in one native call, in parallel across worlds with the GIL released.
    ``render_mode="rgb_array"``: [`render`][fsapio.envs.FsapioVectorEnv.render] returns one
    top-view frame per world ([`fsapio.envs.rendering`][fsapio.envs.rendering]). One thread
    at a time ([`fsapio.envs.EnvInUseError`][fsapio.envs.EnvInUseError] otherwise); ``reset``
    and ``step`` are all or nothing under Ctrl-C (``fsapio.envs._calls``); a pickled or
    copied env keeps its options and generator, not its episode.

    Parameters
    ----------
    scenario
        A built-in name (episode seed s → ``Scenario.named(name, seed=s,
        **scenario_options)``), a scenario file or a [`fsapio.Scenario`][fsapio.Scenario].
    num_envs
        The number of worlds.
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
    autoreset_mode
        ``metadata["autoreset_mode"]``, a Gymnasium ``AutoresetMode`` (or its name).
        ``NEXT_STEP`` (default): the step after a world terminates or truncates resets it
        (its action is ignored, its reward 0, nothing terminates). ``SAME_STEP``: a world
        that terminates or truncates is reset in the same call; the observations are the
        new episode's first ones, and ``infos["final_obs"]`` (an object array, the last
        (N, D) observation of each finished world, None elsewhere) and
        ``infos["final_info"]`` (that step's infos) hold what it ended with, masked by
        ``infos["_final_obs"]`` and ``infos["_final_info"]`` (as Gymnasium's
        ``SyncVectorEnv`` in that mode).
    """

    # A class attribute, as every Farama environment declares it (an instance's own
    # says its mode).
    metadata: dict[str, Any] = {  # noqa: RUF012
        "autoreset_mode": AutoresetMode.NEXT_STEP,
        "render_modes": list(RENDER_MODES),
        "render_fps": 10,
    }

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
        render_mode: str | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
    ) -> None:
        self._guard = CallGuard()
        self._worlds: _fsapio.Worlds | None = None
        self.num_envs = as_int(num_envs, "num_envs")
        if self.num_envs < 1:
            raise _fsapio.OutOfRangeError(f"num_envs must be >= 1; got {self.num_envs}")
        self.render_mode = check_render_mode(render_mode)
        self.autoreset_mode = checked_autoreset_mode(autoreset_mode)
        self.metadata = {**type(self).metadata, "autoreset_mode": self.autoreset_mode}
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
        self._scenarios: list[Scenario] = []
        self._views: list[TopView | None] = []
        self._active = np.zeros((self.num_envs, self.n_drones), dtype=bool)
        self._done = np.zeros(self.num_envs, dtype=bool)

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state.update(_worlds=None, _scenarios=[], _views=[])
        state["_active"] = np.zeros_like(self._active)
        state["_done"] = np.zeros_like(self._done)
        return state

    @property
    def finished(self) -> NDArray[np.bool_]:
        """(num_envs,) the worlds whose episode ended on the last step (in ``NEXT_STEP``
        mode the next step resets them; in ``SAME_STEP`` mode none: they were reset)."""
        return self._done.copy()

    def _native_options(self) -> tuple[str, Any, int, bool, bool]:
        o = self.options
        native_model = self.family.safety_model._native
        return (o.controller, native_model, o.k, o.action == "residual", o.shield == "cbf")

    def _saved(self, generator: bool) -> dict[str, Any]:
        """What [`reset`][fsapio.envs.FsapioVectorEnv.reset] and
        [`step`][fsapio.envs.FsapioVectorEnv.step] change, for an undo (lists and arrays copied; the
        generator's state too when ``generator``)."""
        saved = {name: self.__dict__[name] for name in _EPISODE}
        for name in ("_scenarios", "_views"):
            saved[name] = list(saved[name])
        for name in ("_active", "_done"):
            saved[name] = saved[name].copy()
        if generator:
            saved[_GENERATOR_STATE] = self.np_random.bit_generator.state
        return saved

    def _restore(self, saved: dict[str, Any]) -> None:
        """Puts back what ``_saved`` saved (the generator's state too, if saved)."""
        self.__dict__.update({k: v for k, v in saved.items() if k != _GENERATOR_STATE})
        if _GENERATOR_STATE in saved:
            self.np_random.bit_generator.state = saved[_GENERATOR_STATE]

    def _episode_seeds(self, seed: int | Sequence[int] | None) -> list[int]:
        """Each world's episode seed for [`reset`][fsapio.envs.FsapioVectorEnv.reset] (reseeding the
        generator)."""
        if seed is None:
            return [episode_seed(self.np_random) for _ in range(self.num_envs)]
        if isinstance(seed, Sequence):
            if len(seed) != self.num_envs:
                raise _fsapio.InvalidArgumentError(
                    f"seed: {len(seed)} seeds for {self.num_envs} worlds"
                )
            seeds = [checked_seed(s, f"seed[{w}]") for w, s in enumerate(seed)]
            self._np_random, self._np_random_seed = seeded_generator(seeds)
            return seeds
        first = checked_seed(seed)
        if first + self.num_envs - 1 > _fsapio.MAX_SEED:
            raise _fsapio.OutOfRangeError(
                f"seed: world w gets seed + w, so seed must be <= 2**64 - {self.num_envs} "
                f"for {self.num_envs} worlds; got {first}"
            )
        self._np_random, self._np_random_seed = seeded_generator(first)
        return [first + w for w in range(self.num_envs)]

    def reset(
        self, *, seed: int | Sequence[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Resets every world.

        Parameters
        ----------
        seed
            An int s in [0, 2⁶⁴ − 1]: world w gets episode seed s + w (as Gymnasium's vector
            envs seed their copies) and the generator is reseeded with s; a sequence gives each
            world's seed (and seeds the generator with all of them); None draws them from the
            generator.
        options
            Not used.

        Returns
        -------
        tuple
            ``(observations, infos)``: (num_envs, N, D) float32 and the infos.
        """
        with self._guard.exclusive("reset"):
            saved = self._saved(generator=True)
            with all_or_nothing() as undos:
                undos.append(lambda: self._restore(saved))
                seeds = self._episode_seeds(seed)
                scenarios = [self.family.instance(s) for s in seeds]
                controller, model, k, residual, shield = self._native_options()
                native = [s._native for s in scenarios]
                self._worlds = _fsapio.Worlds(native, seeds, controller, model, k, residual, shield)
                self._scenarios = scenarios
                self._views = [None] * self.num_envs
                self._active = np.ones((self.num_envs, self.n_drones), dtype=bool)
                self._done = np.zeros(self.num_envs, dtype=bool)
                signals = self._worlds.signals()
                zeros = np.zeros((self.num_envs, self.n_drones))
                return self._worlds.observations(), self._infos(signals, zeros)

    def _resets(self, worlds: NDArray[np.intp]) -> list[tuple[int, Any, int]]:
        """(index, native scenario, seed) of new episodes for ``worlds``, seeds drawn
        from the generator (the scenarios and views of those worlds replaced)."""
        resets = []
        for w in worlds:
            seed = episode_seed(self.np_random)
            scenario = self.family.instance(seed)
            self._scenarios[w] = scenario
            self._views[w] = None
            resets.append((int(w), scenario._native, seed))
        return resets

    def step(
        self, actions: NDArray[Any]
    ) -> tuple[
        NDArray[np.float32],
        NDArray[np.float64],
        NDArray[np.bool_],
        NDArray[np.bool_],
        dict[str, Any],
    ]:
        """Steps every world in one native call.

        In ``NEXT_STEP`` mode the worlds that finished on the last step are reset instead, in
        ``SAME_STEP`` mode the worlds that finish now are reset after it.

        Parameters
        ----------
        actions
            (num_envs, N, 3), m/s².

        Returns
        -------
        tuple
            ``(observations, rewards, terminations, truncations, infos)``.
        """
        with self._guard.exclusive("step"):
            worlds = self._worlds
            if worlds is None:
                raise _fsapio.InvalidArgumentError("actions: call reset() before step()")
            rows = real_rows(actions, "actions")
            shape = (self.num_envs, self.n_drones, 3)
            if rows.shape != shape:
                raise _fsapio.ShapeError(f"actions has shape {rows.shape}; expected {shape}")
            if not np.all(np.isfinite(rows)):
                w, i, c = np.argwhere(~np.isfinite(rows))[0]
                raise _fsapio.NonFiniteError(
                    f"actions contains a non-finite value ({rows[w, i, c]}) at world {w}, "
                    f"drone {i}, column {c}"
                )
            saved = self._saved(generator=True)
            with all_or_nothing() as undos:
                undos.append(lambda: self._restore(saved))
                was_reset = self._done.copy()
                resets = self._resets(np.flatnonzero(was_reset))
                active = self._active.copy()
                active[was_reset] = True
                flying = active.copy()
                worlds.step(rows, flying, resets)
                undos.append(worlds.undo_step)
                signals = worlds.signals()
                drone_rewards_now = np.where(
                    flying & ~was_reset[:, None], drone_rewards(self.options.reward, signals), 0.0
                )
                finished = (signals["collided"] | signals["arrived"]) & ~was_reset[:, None]
                active &= ~finished
                self._active = active
                steps = signals["step_index"].astype(np.int64)
                limit = (
                    signals["total_steps"].astype(np.int64)
                    if self.options.max_steps is None
                    else np.full(self.num_envs, self.options.max_steps)
                )
                terminated = ~active.any(axis=1) & ~was_reset
                truncated = (steps >= limit) & ~terminated & ~was_reset
                done = terminated | truncated
                rewards = drone_rewards_now.sum(axis=1)
                infos = self._infos(signals, drone_rewards_now)
                observations = worlds.observations()
                if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
                    observations, infos = self._reset_finished(worlds, done, observations, infos)
                    done = np.zeros_like(done)
                self._done = done
                return observations, rewards, terminated, truncated, infos

    def _reset_finished(
        self,
        worlds: _fsapio.Worlds,
        done: NDArray[np.bool_],
        observations: NDArray[np.float32],
        infos: dict[str, Any],
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """``SAME_STEP``: the worlds ``done`` marks reset now; the new observations and
        the infos with ``final_obs`` and ``final_info`` (see the class docs)."""
        final_obs = np.full(self.num_envs, None, dtype=object)
        for w in np.flatnonzero(done):
            final_obs[w] = observations[w]
        final_info = {**infos}
        for key in [k for k in final_info if not k.startswith("_")]:
            final_info[f"_{key}"] = done.copy()
        worlds.reset(self._resets(np.flatnonzero(done)))
        self._active = np.where(done[:, None], True, self._active)
        rewards_now = np.where(done[:, None], 0.0, infos["drone_rewards"])
        after = self._infos(worlds.signals(), rewards_now)
        after.update(final_obs=final_obs, _final_obs=done.copy())
        after.update(final_info=final_info, _final_info=done.copy())
        return worlds.observations(), after

    def _infos(self, signals: dict[str, Any], drone_rewards_now: NDArray[Any]) -> dict[str, Any]:
        infos: dict[str, Any] = {key: signals[key] for key in DRONE_INFO_KEYS}
        infos["drone_rewards"] = drone_rewards_now
        infos["active"] = self._active.copy()
        for key in list(infos):
            infos[f"_{key}"] = np.ones(self.num_envs, dtype=bool)
        return infos

    def render(self) -> tuple[NDArray[np.uint8], ...] | None:
        """With ``render_mode="rgb_array"``, every world seen from above: one (H, W, 3)
        uint8 frame per world ([`fsapio.envs.rendering`][fsapio.envs.rendering]); None without a
        render mode.

        Returns
        -------
        tuple of numpy.ndarray, or None
            One (H, W, 3) uint8 frame per world, or None.
        """
        with self._guard.exclusive("render"):
            if self.render_mode is None:
                return None
            worlds = self._worlds
            if worlds is None:
                raise _fsapio.InvalidArgumentError("render: call reset() first")
            steps = worlds.signals()["step_index"]
            positions, observations = worlds.positions(), worlds.observations()
            frames = []
            for w in range(self.num_envs):
                view = self._views[w]
                if view is None:
                    scenario = self._scenarios[w]
                    heading = f"{scenario.name}: world {w}, {self.n_drones} drones"
                    view = TopView(scenario, self.family.parameters["sim.dt"], heading)
                    self._views[w] = view
                zones = zones_of(observations[w], self.fields["zone"])
                frames.append(view.frame(positions[w], zones, self._active[w], int(steps[w])))
            return tuple(frames)

    def world_state(self, index: int) -> str:
        """World ``index``'s simulation state as JSON
        ([`fsapio.Simulation.get_state`][fsapio.Simulation.get_state]).

        Parameters
        ----------
        index
            The world, 0 ≤ index < num_envs.

        Returns
        -------
        str
            The JSON state.
        """
        with self._guard.exclusive("world_state"):
            if self._worlds is None:
                raise _fsapio.InvalidArgumentError("world_state: call reset() first")
            return self._worlds.world_state(as_int(index, "index"))

    def close_extras(self, **kwargs: Any) -> None:
        """Frees the worlds.

        Parameters
        ----------
        **kwargs
            Gymnasium's ``close`` keywords; not used.
        """
        if "_guard" not in self.__dict__:  # a constructor that raised (from __del__)
            return
        with self._guard.exclusive("close"):
            self._worlds = None
            self._views = []
