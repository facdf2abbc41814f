"""Stable-Baselines3: fsapio's vector env as an SB3 ``VecEnv`` whose environments are
the drones, so that one policy is shared by every drone of every world (what
SuperSuit's ``pettingzoo_env_to_vec_env_v1`` gives a PettingZoo env, without the
copies and in one native call per step)::

    from stable_baselines3 import PPO
    from fsapio.envs.sb3 import sb3_vec_env

    venv = sb3_vec_env("antipodal", 4, scenario_options={"n": 6}, shield="cbf")
    PPO("MlpPolicy", venv).learn(total_timesteps=20_000)

Needs stable-baselines3 (and so torch) besides the ``rl`` extra. Slot w·N + i is drone
i of world w: its observation is the drone's row (D,), its action the drone's
acceleration (3,), m/s², its reward the drone's reward. SB3's conventions:

- When a drone's episode ends (it arrives or collides, or its world is truncated),
  its slot is done, with ``infos[slot]["terminal_observation"]`` its last row,
  ``"TimeLimit.truncated"`` True when it was truncated (SB3 then bootstraps its
  value) and ``"episode"`` its return, length and wall time (as SB3's ``Monitor``
  writes them: do not add a ``VecMonitor``, whose episodes would be the slots').
- From then until its world's episode ends, the slot is *black*, as SuperSuit's
  ``black_death_v3`` makes it: observation zeros, reward 0, its actions ignored (the
  scenario's controller flies the drone, so the others still meet it). When the world
  ends, its black slots are done as well (``terminal_observation`` zeros,
  ``infos[slot]["black"]`` True, no ``"episode"``) and every slot of the world starts
  the new episode in the same step (the vector env runs in ``SAME_STEP`` mode).
- ``seed(s)`` (or ``PPO(seed=s)``) seeds the next reset: world w gets episode seed
  s + w, as [`fsapio.envs.FsapioVectorEnv.reset`][fsapio.envs.FsapioVectorEnv.reset] gives it.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from numpy.typing import NDArray
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvIndices

from fsapio import _fsapio
from fsapio.envs.vector import FsapioVectorEnv
from fsapio.scenario import Scenario


def sb3_vec_env(
    scenario: str | os.PathLike[str] | Scenario, num_worlds: int, **options: Any
) -> FsapioSB3VecEnv:
    """An SB3 ``VecEnv`` of the drones of ``num_worlds`` worlds of ``scenario``.

    Parameters
    ----------
    scenario
        A built-in name, a scenario file or a [`fsapio.Scenario`][fsapio.Scenario].
    num_worlds
        The number of worlds; the ``VecEnv`` has ``num_worlds · N`` environments.
    **options
        Those of [`fsapio.envs.vector_env`][fsapio.envs.vector_env] but ``autoreset_mode``.

    Returns
    -------
    FsapioSB3VecEnv
        The ``VecEnv``.
    """
    if "autoreset_mode" in options:
        raise _fsapio.InvalidArgumentError(
            "autoreset_mode: an SB3 VecEnv resets in the same step; leave it out"
        )
    vector = FsapioVectorEnv(
        scenario, num_worlds, autoreset_mode=AutoresetMode.SAME_STEP, **options
    )
    return FsapioSB3VecEnv(vector)


class FsapioSB3VecEnv(VecEnv):
    """The drones of a [`fsapio.envs.FsapioVectorEnv`][fsapio.envs.FsapioVectorEnv] in
    ``SAME_STEP`` mode as the environments of an SB3 ``VecEnv`` (see the module docs).

    Parameters
    ----------
    vector
        The vector env, in ``SAME_STEP`` mode.
    """

    def __init__(self, vector: FsapioVectorEnv) -> None:
        if not isinstance(vector, FsapioVectorEnv):
            raise TypeError(f"vector must be a FsapioVectorEnv; got {type(vector).__name__}")
        if vector.autoreset_mode != AutoresetMode.SAME_STEP:
            raise _fsapio.InvalidArgumentError(
                "vector: an SB3 VecEnv needs autoreset_mode=AutoresetMode.SAME_STEP"
            )
        self.vector = vector
        self.worlds, self.drones = vector.num_envs, vector.n_drones
        drone_obs = vector.single_observation_space
        drone_action = vector.single_action_space
        from gymnasium import spaces

        assert isinstance(drone_obs, spaces.Box) and isinstance(drone_action, spaces.Box)
        observation_space = spaces.Box(drone_obs.low[0], drone_obs.high[0], dtype=np.float32)
        action_space = spaces.Box(drone_action.low[0], drone_action.high[0], dtype=np.float32)
        super().__init__(self.worlds * self.drones, observation_space, action_space)
        shape = (self.worlds, self.drones)
        self._flying = np.zeros(shape, dtype=bool)
        self._returns = np.zeros(shape)
        self._lengths = np.zeros(shape, dtype=np.int64)
        self._starts = np.zeros(shape)
        self._actions: NDArray[np.float64] | None = None
        #: Drone-steps flown by the policy so far (black slots not counted).
        self.agent_steps = 0

    def reset(self) -> NDArray[np.float32]:
        """Resets every world (with the seeds of ``seed``, if any); the drones'
        observations (num_envs, D).

        Returns
        -------
        numpy.ndarray
            (num_envs, D) float32.
        """
        seed = self._seeds[0]
        observations, _ = self.vector.reset(seed=seed)
        self._reset_seeds()
        self._reset_options()
        self._flying[:] = True
        self._returns[:] = 0.0
        self._lengths[:] = 0
        self._starts[:] = time.time()
        self.reset_infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        return observations.reshape(self.num_envs, -1)

    def step_async(self, actions: NDArray[Any]) -> None:
        """Stores the actions for [`step_wait`][fsapio.envs.sb3.FsapioSB3VecEnv.step_wait].

        Parameters
        ----------
        actions
            (num_envs, 3), m/s².
        """
        rows = np.asarray(actions, dtype=np.float64)
        if rows.shape != (self.num_envs, 3):
            raise _fsapio.ShapeError(
                f"actions has shape {rows.shape}; expected ({self.num_envs}, 3): one "
                "acceleration per drone slot"
            )
        self._actions = rows.reshape(self.worlds, self.drones, 3)

    def step_wait(
        self,
    ) -> tuple[NDArray[np.float32], NDArray[np.float32], NDArray[np.bool_], list[dict[str, Any]]]:
        """Steps every world; (observations, rewards, dones, infos) per slot (see the
        module docs).

        Returns
        -------
        tuple
            ``(observations, rewards, dones, infos)``: (num_envs, D), (num_envs,),
            (num_envs,) and a list of num_envs dicts.
        """
        if self._actions is None:
            raise _fsapio.InvalidArgumentError("actions: call step_async() before step_wait()")
        actions, self._actions = self._actions, None
        observations, _, _, truncated, infos = self.vector.step(actions)
        world_done = infos.get("_final_obs", np.zeros(self.worlds, dtype=bool))
        final = infos.get("final_info", infos)
        last = observations.copy()
        for w in np.flatnonzero(world_done):
            last[w] = infos["final_obs"][w]
        rewards = np.where(world_done[:, None], final["drone_rewards"], infos["drone_rewards"])
        still = np.where(world_done[:, None], final["active"], infos["active"])
        flying = self._flying
        ended = flying & (~still | world_done[:, None])
        black_end = ~flying & world_done[:, None]
        cut = flying & still & truncated[:, None]
        self._returns += np.where(flying, rewards, 0.0)
        self._lengths += flying
        self.agent_steps += int(flying.sum())
        now = time.time()
        slot_infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for w, i in np.argwhere(ended):
            slot = slot_infos[w * self.drones + i]
            slot["terminal_observation"] = last[w, i]
            slot["TimeLimit.truncated"] = bool(cut[w, i])
            slot["episode"] = {
                "r": float(self._returns[w, i]),
                "l": int(self._lengths[w, i]),
                "t": round(now - self._starts[w, i], 6),
            }
        for w, i in np.argwhere(black_end):
            slot = slot_infos[w * self.drones + i]
            slot["terminal_observation"] = np.zeros_like(last[w, i])
            slot["TimeLimit.truncated"] = False
            slot["black"] = True
        self._flying = np.where(world_done[:, None], True, still)
        restart = world_done[:, None] | ended
        self._returns[restart] = 0.0
        self._lengths[restart] = 0
        self._starts[np.broadcast_to(world_done[:, None], restart.shape)] = now
        shown = np.where(self._flying[..., None], observations, np.float32(0.0))
        dones = (ended | black_end).reshape(-1)
        return (
            shown.reshape(self.num_envs, -1),
            np.where(flying, rewards, 0.0).reshape(-1).astype(np.float32),
            dones,
            slot_infos,
        )

    def close(self) -> None:
        """Closes the vector env."""
        self.vector.close()

    def get_images(self) -> Sequence[NDArray[np.uint8] | None]:
        """One top-view frame per world (not per drone slot), with
        ``render_mode="rgb_array"``; SB3's ``render()`` tiles them.

        Returns
        -------
        sequence of numpy.ndarray or None
            One (H, W, 3) uint8 frame per world, or None without a render mode.
        """
        frames = self.vector.render()
        return [None] * self.worlds if frames is None else list(frames)

    def _slots(self, indices: VecEnvIndices) -> list[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector env's attribute, once per slot asked for.

        Parameters
        ----------
        attr_name
            The attribute.
        indices
            The slots (None: all).

        Returns
        -------
        list
            One value per slot.
        """
        value = getattr(self.vector, attr_name)
        return [value for _ in self._slots(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Sets the vector env's attribute (shared by every slot).

        Parameters
        ----------
        attr_name
            The attribute.
        value
            Its value.
        indices
            Ignored: the attribute is shared.
        """
        setattr(self.vector, attr_name, value)

    def env_method(
        self,
        method_name: str,
        *method_args: Any,
        indices: VecEnvIndices = None,
        **method_kwargs: Any,
    ) -> list[Any]:
        """Calls the vector env's method once; its result for every slot asked for.

        Parameters
        ----------
        method_name
            The method.
        *method_args
            Its positional arguments.
        indices
            The slots (None: all).
        **method_kwargs
            Its keyword arguments.

        Returns
        -------
        list
            The result, once per slot.
        """
        result = getattr(self.vector, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._slots(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        """False for every slot: the drones are not Gymnasium envs, nothing wraps them.

        Parameters
        ----------
        wrapper_class
            Ignored.
        indices
            The slots (None: all).

        Returns
        -------
        list of bool
            False per slot.
        """
        return [False for _ in self._slots(indices)]
