"""Learning environments over fsapio's swarms: a PettingZoo ``ParallelEnv``
([`parallel_env`][fsapio.envs.parallel_env]), a Gymnasium ``VectorEnv`` of many worlds stepped in
one native call ([`vector_env`][fsapio.envs.vector_env]) and a single-agent Gymnasium ``Env`` of one
world ([`FsapioEnv`][fsapio.envs.FsapioEnv]), with the safety assessment in the observation and the
CBF safety filter as an optional shield. Needs the ``rl`` extra (``pip install fsapio[rl]``:
gymnasium, pettingzoo). See ``docs/envs.md``.

Importing this module registers the Gymnasium ids ``fsapio/<scenario>-v0``
(``fsapio.envs.registration``): ``gymnasium.make_vec("fsapio/antipodal-v0",
num_envs=8)``. PettingZoo-style modules: ``fsapio.envs.antipodal_v0.parallel_env()``
and ``.env()``, one per built-in scenario. Stable-Baselines3: [`fsapio.envs.sb3`][fsapio.envs.sb3].

The environments take the same options:

- ``scenario``: a built-in name (episode seed s → ``Scenario.named(name, seed=s,
  **scenario_options)``), a scenario file or a [`fsapio.Scenario`][fsapio.Scenario];
- ``controller`` (default ``"fsa-apf"``): the scenario controller that gives the
  residual mode its base command and flies drones whose episode has ended;
- ``action``: ``"absolute"`` (the policy's acceleration is flown) or ``"residual"``
  (added to the controller's command for the current state);
- ``shield``: ``"cbf"`` (every command goes through the safety filter of docs/method.md §4b
  before it flies) or None;
- ``k`` (default 4): neighbours observed; ``reward``: [`RewardWeights`][fsapio.envs.RewardWeights]
  or a mapping of some of its fields; ``max_steps``: episode length (default: the scenario's
  duration); ``safety_model``: the frozen frame (default:
  [`fsapio.default_frame`][fsapio.default_frame] of the nominal instance); ``render_mode``: None or
  ``"rgb_array"`` ([`fsapio.envs.rendering`][fsapio.envs.rendering]).
"""

from __future__ import annotations

import os
from typing import Any

from fsapio.envs._calls import EnvInUseError
from fsapio.envs.observations import OBSERVATION_FIELDS, observation_fields
from fsapio.envs.parallel import FsapioParallelEnv
from fsapio.envs.registration import gymnasium_id, register_envs
from fsapio.envs.rewards import RewardWeights, drone_rewards
from fsapio.envs.single import FsapioEnv
from fsapio.envs.vector import FsapioVectorEnv
from fsapio.scenario import Scenario

register_envs()

__all__ = [
    "OBSERVATION_FIELDS",
    "EnvInUseError",
    "FsapioEnv",
    "FsapioParallelEnv",
    "FsapioVectorEnv",
    "RewardWeights",
    "drone_rewards",
    "gymnasium_id",
    "observation_fields",
    "parallel_env",
    "vector_env",
]


def parallel_env(scenario: str | os.PathLike[str] | Scenario, **options: Any) -> FsapioParallelEnv:
    """A PettingZoo ``ParallelEnv`` whose agents are the drones of ``scenario``.

    Parameters
    ----------
    scenario
        A built-in name, a scenario file or a [`fsapio.Scenario`][fsapio.Scenario].
    **options
        Those of [`FsapioParallelEnv`][fsapio.envs.FsapioParallelEnv] (``controller``,
        ``action``, ``shield``, ``k``, ``reward``, ``max_steps``, ``scenario_options``,
        ``safety_model``, ``render_mode``).

    Returns
    -------
    FsapioParallelEnv
        The environment.

    Examples
    --------
    >>> import fsapio.envs
    >>> env = fsapio.envs.parallel_env("antipodal", scenario_options={"n": 4})
    >>> observations, infos = env.reset(seed=0)
    >>> sorted(observations)
    ['drone_0', 'drone_1', 'drone_2', 'drone_3']
    """
    return FsapioParallelEnv(scenario, **options)


def vector_env(
    scenario: str | os.PathLike[str] | Scenario,
    num_envs: int,
    **options: Any,
) -> FsapioVectorEnv:
    """A Gymnasium ``VectorEnv`` of ``num_envs`` worlds of ``scenario``, stepped together in
    one native call.

    Parameters
    ----------
    scenario
        A built-in name, a scenario file or a [`fsapio.Scenario`][fsapio.Scenario].
    num_envs
        The number of worlds.
    **options
        Those of [`FsapioVectorEnv`][fsapio.envs.FsapioVectorEnv] (those of
        [`parallel_env`][fsapio.envs.parallel_env] and ``autoreset_mode``).

    Returns
    -------
    FsapioVectorEnv
        The environment.

    Examples
    --------
    >>> import fsapio.envs
    >>> envs = fsapio.envs.vector_env("antipodal", 2, scenario_options={"n": 4})
    >>> observations, infos = envs.reset(seed=0)
    >>> observations.shape[:2]
    (2, 4)
    """
    return FsapioVectorEnv(scenario, num_envs, **options)
