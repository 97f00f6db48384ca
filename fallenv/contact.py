"""Spring-damper ground contact at the hand, (22)-(24)."""

from __future__ import annotations

import numpy as np

from fallenv._jit import kernel


@kernel
def ground_force(
    m, x: float, y: float, dx: float, dy: float, x0: float, in_contact: bool
) -> tuple[float, float]:
    """N, (F_x, F_y) on the hand (both hands), (22)-(23).

    ``in_contact`` is the step function 1(-y) of (24), i.e. y < 0. The integrator passes it as a
    mode that only changes at located touchdown and lift-off instants, so that the right-hand side
    is smooth inside every step. With ``m.adhesive`` False, F_y is clipped at zero and F_x vanishes
    with it (no pulling, no friction without a normal force).
    """
    if not in_contact:
        return 0.0, 0.0
    fx = -(m.kx * (x - x0) + m.bx * dx)
    fy = -(m.ky * y + m.by * dy)
    if not m.adhesive and fy < 0.0:
        return 0.0, 0.0
    return fx, fy


@kernel
def paper_anchor(m, phi0: float) -> float:
    """m, x0 of (22): where the hand touches if the arm is exactly at phi0 (law of cosines)."""
    return np.sqrt(m.l1 * m.l1 + m.l2 * m.l2 - 2.0 * m.l1 * m.l2 * np.cos(phi0))
