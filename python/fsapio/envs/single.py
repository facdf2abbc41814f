"""One world as a single-agent Gymnasium ``Env``: the centralised view, for
``gymnasium.make("fsapio/<scenario>-v0")`` and the tools that take an ``Env``
(``gymnasium.wrappers.RecordVideo``, ``make_vec(..., vectorization_mode="sync")``,
Stable-Baselines3's ``DummyVecEnv``)."""

from __future__ import annotations

import os
from typing import Any

import gymnasium
import numpy as np
from numpy.typing import NDArray

from fsapio import _fsapio
from fsapio.envs._family import real_rows
from fsapio.envs.rendering import RENDER_MODES
from fsapio.envs.vector import FsapioVectorEnv
from fsapio.scenario import Scenario


class FsapioEnv(gymnasium.Env[NDArray[np.float32], NDArray[np.float32]]):
    """One world of a scenario family flown by one agent that commands every drone.

    The observation is the (N, D) float32 stack of the drones' rows, the action an (N, 3)
    acceleration per drone (m/s²), the reward the sum of the rewards of the drones still
    flying; the episode terminates when every drone has terminated (arrived or collided)
    and is truncated at the scenario's duration (or ``max_steps``). ``info`` holds the
    per-drone arrays (N,) of the vector env's infos (``drone_rewards``, ``active``,
    ``progress``, …).

    It is world 0 of a one-world [`fsapio.envs.FsapioVectorEnv`][fsapio.envs.FsapioVectorEnv]
    (the same options, seeds, rendering, thread and Ctrl-C rules). A step after the episode
    has ended raises an ``InvalidArgumentError`` saying to reset (Gymnasium leaves it
    undefined; its vector envs and Stable-Baselines3 reset first).

    One policy for all N drones (a joint action of 3N numbers) learns the formation as one
    system and does not carry over to another N; to share one per-drone policy across
    drones (and drone counts), use the parallel env or the vector env.

    Parameters
    ----------
    scenario
        A built-in name, a scenario file or a [`fsapio.Scenario`][fsapio.Scenario].
    **options
        Those of [`FsapioVectorEnv`][fsapio.envs.FsapioVectorEnv] (``controller``,
        ``action``, ``shield``, ``k``, ``reward``, ``max_steps``, ``scenario_options``,
        ``safety_model``, ``render_mode``, ``autoreset_mode``).
    """

    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 10}  # noqa: RUF012

    def __init__(self, scenario: str | os.PathLike[str] | Scenario, **options: Any) -> None:
        self.vector = FsapioVectorEnv(scenario, 1, **options)
        self.observation_space = self.vector.single_observation_space
        self.action_space = self.vector.single_action_space
        self.render_mode = self.vector.render_mode
        self.fields = self.vector.fields
        self.family = self.vector.family
        self.n_drones = self.vector.n_drones

    # Gymnasium's np_random (and its checker) read _np_random: the vector env's.
    @property
    def _np_random(self) -> np.random.Generator | None:
        return self.vector._np_random

    @_np_random.setter
    def _np_random(self, value: np.random.Generator | None) -> None:
        self.vector._np_random = value

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Starts an episode.

        Parameters
        ----------
        seed
            As for the parallel env: the episode's seed, and the generator's.
        options
            Not used.

        Returns
        -------
        tuple
            ``(observation, info)``: (N, D) float32 and the info.
        """
        observations, infos = self.vector.reset(seed=seed, options=options)
        return observations[0], _world(infos)

    def step(
        self, action: NDArray[Any]
    ) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        """Flies one step.

        Parameters
        ----------
        action
            (N, 3), m/s², one row per drone (rows of drones whose episode has ended are not
            flown: the controller flies them).

        Returns
        -------
        tuple
            ``(observation, reward, terminated, truncated, info)``.

        Raises
        ------
        InvalidArgumentError
            A step after the episode has ended (reset first).
        """
        if self.vector.finished[0]:
            raise _fsapio.InvalidArgumentError(
                "action: the episode has ended (terminated or truncated); call reset()"
            )
        rows = real_rows(action, "action")
        if rows.shape != (self.n_drones, 3):
            raise _fsapio.ShapeError(
                f"action has shape {rows.shape}; expected ({self.n_drones}, 3): one "
                "acceleration (m/s²) per drone"
            )
        observations, rewards, terminated, truncated, infos = self.vector.step(rows[None])
        return (
            observations[0],
            float(rewards[0]),
            bool(terminated[0]),
            bool(truncated[0]),
            _world(infos),
        )

    def render(self) -> NDArray[np.uint8] | None:
        """With ``render_mode="rgb_array"``, the top view as an (H, W, 3) uint8 frame.

        Returns
        -------
        numpy.ndarray or None
            (H, W, 3) uint8, or None without a render mode.
        """
        frames = self.vector.render()
        return None if frames is None else frames[0]

    def world_state(self) -> str:
        """The simulation state as JSON
        ([`fsapio.Simulation.get_state`][fsapio.Simulation.get_state]).

        Returns
        -------
        str
            JSON text.
        """
        return self.vector.world_state(0)

    def close(self) -> None:
        """Frees the world."""
        self.vector.close()


def _world(infos: dict[str, Any]) -> dict[str, Any]:
    """World 0's entries of vector infos (the masks dropped)."""
    return {key: value[0] for key, value in infos.items() if not key.startswith("_")}
