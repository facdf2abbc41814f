"""The environments by name: Gymnasium ids and PettingZoo-style constructors.

Importing [`fsapio.envs`][fsapio.envs] registers, for every built-in scenario name s
([`fsapio.SCENARIO_NAMES`][fsapio.SCENARIO_NAMES]), the Gymnasium id ``fsapio/<s>-v0``:

- ``gymnasium.make_vec("fsapio/<s>-v0", num_envs=W, **options)``: the
  [`FsapioVectorEnv`][fsapio.envs.FsapioVectorEnv] of W worlds (its ``vector_entry_point``, the
  default mode); ``vectorization_mode="sync"`` or ``"async"`` builds Gymnasium's own
  vector env of W single-agent envs instead;
- ``gymnasium.make("fsapio/<s>-v0", **options)``: the single-agent
  [`FsapioEnv`][fsapio.envs.FsapioEnv] (one world, all its drones commanded together).

``options`` are those of [`fsapio.envs.vector_env`][fsapio.envs.vector_env] (``scenario_options``,
``controller``, ``shield``, ``render_mode``, …). Without importing fsapio first,
Gymnasium's ``"module:id"`` form imports it: ``gymnasium.make_vec("fsapio.envs:fsapio/
antipodal-v0")``.

PettingZoo's own environments are modules with constructor functions
(``pistonball_v6.parallel_env()``, ``.env()``); so are fsapio's:
``fsapio.envs.antipodal_v0.parallel_env(**options)`` (the
[`FsapioParallelEnv`][fsapio.envs.FsapioParallelEnv]) and ``.env(**options)`` (the same as an AEC
environment, through PettingZoo's ``parallel_to_aec``), one module per scenario name
(``paper_v0``, ``antipodal_v0``, ``crossing_v0``, ``forest_v0``, ``corridor_v0``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium

from fsapio._fsapio import InvalidArgumentError
from fsapio.envs.parallel import FsapioParallelEnv
from fsapio.scenario import SCENARIO_NAMES

#: The Gymnasium namespace and version of fsapio's ids.
NAMESPACE, VERSION = "fsapio", 0


def gymnasium_id(scenario: str) -> str:
    """The Gymnasium id of a built-in scenario, ``"fsapio/<scenario>-v0"``.

    Parameters
    ----------
    scenario
        A built-in name.

    Returns
    -------
    str
        The id.

    Examples
    --------
    >>> from fsapio.envs import gymnasium_id
    >>> gymnasium_id("antipodal")
    'fsapio/antipodal-v0'
    """
    return f"{NAMESPACE}/{scenario}-v{VERSION}"


def register_envs() -> None:
    """Registers ``fsapio/<s>-v0`` for every built-in scenario (once: a second call
    changes nothing)."""
    for name in SCENARIO_NAMES:
        env_id = gymnasium_id(name)
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="fsapio.envs.single:FsapioEnv",
            vector_entry_point="fsapio.envs.vector:FsapioVectorEnv",
            kwargs={"scenario": name},
        )


def scenario_constructors(scenario: str) -> tuple[Callable[..., Any], Callable[..., Any]]:
    """``(parallel_env, env)`` of a built-in scenario, as a PettingZoo environment
    module has them (see the module docs)."""
    if scenario not in SCENARIO_NAMES:
        raise InvalidArgumentError(f"unknown scenario {scenario!r}")

    def parallel_env(**options: Any) -> Any:
        return FsapioParallelEnv(scenario, **options)

    def env(**options: Any) -> Any:
        from pettingzoo.utils.conversions import parallel_to_aec

        return parallel_to_aec(parallel_env(**options))

    parallel_env.__doc__ = (
        f"The PettingZoo ParallelEnv of the {scenario!r} scenario family (the options: "
        "see fsapio.envs)."
    )
    env.__doc__ = f"The {scenario!r} parallel env as a PettingZoo AEC env (parallel_to_aec)."
    return parallel_env, env
