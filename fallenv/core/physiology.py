"""Published human shoulder data that every model's shoulder is built on (not in the paper).

Sources (see the README): shoulder flexion torque of young men is about 90 N m per arm isometric
at 0 deg, 69 N m at 45 deg and 75 N m eccentric at 45 deg (Hurley 1995); active flexion reaches
160-167 deg (Gill et al. 2020; AAOS), extension about 50 deg (AAOS).
"""

from __future__ import annotations

MAX_TORQUE = 150.0
"""N m for both arms at full effort: 2 x 75 N m, the middle of the 69-90 N m per-arm range."""

RANGE_OF_MOTION_DEG = (-50.0, 165.0)
"""deg, shoulder angle phi2 at the end stops: 50 deg extension, 165 deg flexion."""

STOP_STIFFNESS = 20000.0
"""N m/rad, stiffness of the soft end stop: 0.4 deg deep under the full torque at rest; a
full-torque swing into it overshoots by at most about 7 deg."""

STOP_DAMPING = 10000.0
"""N m s/rad^2, Hunt-Crossley damping of the end stop (500 N m s/rad at 0.05 rad deep), kept
below the stability limit of a 1 ms RK4 step for the arm's inertia."""
