"""``ForwardFall-v0`` and ``-v1``: the paper's model as an environment.

- ``task``: the task's fields, observation, reward and termination kernels
- ``spec``: the arguments, the scenario record, the engine, the info keys, the docstring, and
  the front-end classes bound to them
"""

from fallenv.envs.paper.spec import (
    RESET_OPTIONS,
    SPEC,
    EnvConfig,
    ForwardFallEnv,
    ForwardFallScenario,
    ForwardFallVectorEnv,
)

__all__ = [
    "RESET_OPTIONS",
    "SPEC",
    "EnvConfig",
    "ForwardFallEnv",
    "ForwardFallScenario",
    "ForwardFallVectorEnv",
]
