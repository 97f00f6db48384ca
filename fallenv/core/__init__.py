"""What every model shares and no model owns: no model's equations, no Gymnasium.

- ``jit``: how kernels are compiled and where they are cached
- ``checks``: argument checks that name the parameter and its allowed range
- ``rows``: named row layouts, flags and status; flat vectors of nested records, by name
- ``rk4``: the pieces of a guarded RK4 step (the increment, the stability guard's splitting)
- ``events``: locating a sign change inside a step (Illinois regula falsi)
- ``peaks``: the running peak of a sampled force, refined between samples
- ``contact``: the linear spring-damper ground of (22)-(24)
- ``table1``: the paper's Table 1 body and its figures' ground, the published numbers every
  model starts from
- ``physiology``: published shoulder strength and range of motion

A model (``fallenv.physics.paper``, ``fallenv.physics.elbow``, ...) imports from here and never
from another model (``tests/test_layout.py``).
"""
