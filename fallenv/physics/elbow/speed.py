"""How fast the elbow model's kernels integrate a fall: ``python -m fallenv.physics.elbow.speed``.

A Gymnasium environment on these kernels should step at least as fast as Acrobot-v1 (the
README's "Speed" compares them, measured side by side by ``python -m fallenv.bench``). Measured
here: ``advance`` called once per control step over a 1 s fall, the median of several
repetitions of CPU time (so that other processes on a shared machine do not count).
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass

import numpy as np

from fallenv.core.checks import check_positive
from fallenv.physics.elbow.initial import release_from_lean, stumble
from fallenv.physics.elbow.integrator import advance
from fallenv.physics.elbow.model import ElbowModelParameters
from fallenv.physics.elbow.state import Field

ARREST = (0.5, 0.1, 0.2, 0.6, 0.0, 0.0)
"""Excitations of a simple arrest (shoulder flexors, extensors, elbow flexors, extensors)."""


@dataclass(frozen=True)
class FallSpeed:
    """Timing of one fall."""

    us_per_control_step: float
    """us of CPU time per ``advance`` call (one control step)."""
    control_steps_per_s: float
    """control steps per second of CPU time."""
    rk4_steps_per_substep: float
    """RK4 steps per physics substep (guard splits and event location included)."""
    touchdown_time: float
    """s, when the hand landed."""


def fall_speed(
    p: ElbowModelParameters | None = None,
    row: np.ndarray | None = None,
    controls: tuple[float, ...] = ARREST,
    *,
    t_fall: float = 1.0,
    control_dt: float = 0.01,
    physics_dt: float = 1e-3,
    repeats: int = 7,
) -> FallSpeed:
    """Time ``t_fall`` seconds of a fall from ``row`` (default: the stumble at 1 m/s)."""
    p = p or ElbowModelParameters()
    row0 = stumble(p, 1.0) if row is None else row
    check_positive("physics_dt", physics_dt)
    n_sub = round(check_positive("control_dt", control_dt) / physics_dt)
    n_steps = round(check_positive("t_fall", t_fall) / control_dt)
    v, u = p.vector(), np.asarray(controls, dtype=float)
    r = row0.copy()
    advance(v, r, u, physics_dt, n_sub)  # compile or load the kernels
    times = []
    for _ in range(max(int(repeats), 1)):
        r = row0.copy()
        start = time.process_time()
        for _ in range(n_steps):
            advance(v, r, u, physics_dt, n_sub)
        times.append((time.process_time() - start) / n_steps)
    per_step = statistics.median(times)
    return FallSpeed(
        us_per_control_step=per_step * 1e6,
        control_steps_per_s=1.0 / per_step,
        rk4_steps_per_substep=float(r[Field.N_STEPS]) / (n_steps * n_sub),
        touchdown_time=float(r[Field.TOUCHDOWN_TIME]),
    )


def main() -> None:
    """Print the timing of three 1 s falls."""
    free = ElbowModelParameters()
    locked = ElbowModelParameters(elbow="locked")
    cases = {
        "stumble at 1 m/s, free elbow": (free, stumble(free, 1.0)),
        "release from a 10 deg lean, free elbow": (
            free, release_from_lean(free, 10.0, phi2=1.0, phi3=0.3)),
        "stumble at 1 m/s, elbow locked": (locked, stumble(locked, 1.0)),
    }  # fmt: skip
    for name, (p, row) in cases.items():
        s = fall_speed(p, row)
        print(
            f"{name}: {s.us_per_control_step:.1f} us per 10 ms control step "
            f"({s.control_steps_per_s:,.0f} steps/s), {s.rk4_steps_per_substep:.2f} RK4 steps "
            f"per 1 ms substep, touchdown at {s.touchdown_time:.3f} s"
        )


if __name__ == "__main__":
    main()
