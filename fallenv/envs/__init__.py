"""The models as fall-arrest tasks, behind one family of front ends: one Gymnasium single and
vector environment class, and one stable-baselines3 ``VecEnv``, for every model.

Generic (any model):

- ``arguments``: an environment's arguments, each defined once; the configuration they make
- ``observation``: an observation vector defined once (names, units, bounds)
- ``spec``: ``FallSpec``, what a model gives the front ends, and its ``Engine``
- ``info``: the info keys of every front end, read out of rows by one table per model
- ``contracts``: what every front end checks and raises the same way
- ``batch``: many rows stepped together (the engine of the vector front ends)
- ``single``, ``vector``, ``sb3``: the front ends (``sb3`` imports stable-baselines3 on use)
- ``registration``: every model's ids registered with Gymnasium

Per model: ``paper/`` (``ForwardFall-v0``, ``-v1``) and ``elbow/`` (``ForwardFallElbow-v0``),
each a task module of kernels and a specification.
"""

from fallenv.envs.paper import EnvConfig, ForwardFallEnv, ForwardFallVectorEnv

__all__ = ["EnvConfig", "ForwardFallEnv", "ForwardFallVectorEnv"]
