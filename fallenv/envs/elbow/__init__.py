"""``ForwardFallElbow-v0``: the elbow model (``fallenv.physics.elbow``) as an environment.

- ``task``: the task's fields, observation, reward and termination kernels
- ``spec``: the arguments and the model they build, the scenario record, the engine, the info
  keys, the docstring, and the front-end classes bound to them
"""

from fallenv.envs.elbow.spec import (
    RESET_OPTIONS,
    SPEC,
    ElbowEnvConfig,
    ForwardFallElbowEnv,
    ForwardFallElbowScenario,
    ForwardFallElbowVectorEnv,
)

__all__ = [
    "RESET_OPTIONS",
    "SPEC",
    "ElbowEnvConfig",
    "ForwardFallElbowEnv",
    "ForwardFallElbowScenario",
    "ForwardFallElbowVectorEnv",
]
