"""The paper's model: body 1 pivoting at the feet, both arms at the shoulder, a spring-damper
ground at the hands. Equation numbers are the paper's.

Where an equation lives:

- ``parameters``: the figures' defaults, the two variants of the equations, the kernels' record
  (Table 1 and the ground themselves are ``fallenv.core.table1`` and ``fallenv.core.contact``)
- ``kinematics``: (1)-(4), points of the two bodies and their derivatives
- ``dynamics``: (13)-(19) as residuals, both drives, (21), the mechanical energy
- ``contact``: (22)-(24), the ground force at the hand and x0 of (22)
- ``arm_profile``: (20) and the figures' phi_Arm <-> phi0 mapping
- ``initial``: (25)-(26)
- ``shoulder``: the torque drive's strength and end stops (not in the paper)
- ``state``: the named layout of a simulation's state row
- ``integrator``: fixed-step RK4 with touchdown and lift-off located inside the step
- ``reference``: an independent adaptive solution (``solve_ivp``, DOP853, events)
- ``scenario``: one fall's parameters, drive and initial row
"""
