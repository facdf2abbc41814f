"""The ``antipodal`` scenario family (``Scenario.named("antipodal", ...)``) as PettingZoo's own
environments are exposed: ``parallel_env(**options)`` and ``env(**options)`` (AEC);
the options are those of [`fsapio.envs.parallel_env`][fsapio.envs.parallel_env]."""

from fsapio.envs.registration import scenario_constructors

parallel_env, env = scenario_constructors("antipodal")

__all__ = ["env", "parallel_env"]
