"""Newton-Euler equations of motion (5)-(19), as printed and corrected, and their two drives.

Both equations (14) and (15), after substituting the joint forces (16)-(19), are affine in the
unknowns (phi1'', phi2'', M2z). Each drive picks two of them as unknowns and solves the 2x2 linear
system exactly, by evaluating the residuals at the origin and at unit vectors (an exact linear
elimination, so the residual function stays the single statement of the equations).

``m.consistent`` False: as printed. True: body 2's absolute angular acceleration phi1'' + phi2''
in (15) and the reaction +c2 phi2' of the joint-2 damping on body 1 in (14). ``m`` is a
``fallenv.physics.paper.parameters.Model``; only its body and its choice of equations matter here
(the hand force F = (fx, fy) comes in as an argument).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fallenv.physics.paper.parameters import Model

import numpy as np

from fallenv.core.jit import inline_kernel, kernel
from fallenv.physics.paper.kinematics import (
    angles_trig,
    body2_point,
    body2_point_velocity,
    centre_of_mass_accelerations_trig,
)


@kernel
def joint_forces(
    m: Model,
    phi1: float,
    dphi1: float,
    ddphi1: float,
    phi2: float,
    dphi2: float,
    ddphi2: float,
    fx: float,
    fy: float,
) -> tuple[float, float, float, float]:
    """N, (P_x, P_y, R_x, R_y): shoulder joint force (16)-(17) and feet reaction (18)-(19)."""
    al = np.pi - phi1 - phi2
    return _joint_forces_trig(
        m.body, np.sin(phi1), np.cos(phi1), np.sin(al), np.cos(al),
        dphi1, ddphi1, dphi2, ddphi2, fx, fy,
    )  # fmt: skip


@inline_kernel
def _joint_forces_trig(b, sin1, cos1, sina, cosa, dphi1, ddphi1, dphi2, ddphi2, fx, fy):
    ddx1, ddy1, ddx2, ddy2 = centre_of_mass_accelerations_trig(
        b, sin1, cos1, sina, cosa, dphi1, ddphi1, dphi2, ddphi2
    )
    px = fx - b.m2 * ddx2  # (16)
    py = fy - b.m2 * ddy2 - b.m2 * b.g  # (17)
    rx = b.m1 * ddx1 + b.m2 * ddx2 - fx  # (18)
    ry = b.m1 * ddy1 + b.m2 * ddy2 + (b.m1 + b.m2) * b.g - fy  # (19)
    return px, py, rx, ry


@kernel
def residuals(
    m: Model,
    phi1: float,
    dphi1: float,
    ddphi1: float,
    phi2: float,
    dphi2: float,
    ddphi2: float,
    m2z: float,
    fx: float,
    fy: float,
) -> tuple[float, float]:
    """N m, left minus right side of (14) and of (15); both vanish on a solution."""
    al = np.pi - phi1 - phi2
    return _residuals_trig(
        m, np.sin(phi1), np.cos(phi1), np.sin(al), np.cos(al),
        dphi1, ddphi1, dphi2, ddphi2, m2z, fx, fy,
    )  # fmt: skip


@kernel
def _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, ddphi1, dphi2, ddphi2, m2z, fx, fy):
    b = m.body
    px, py, rx, ry = _joint_forces_trig(
        b, sin1, cos1, sina, cosa, dphi1, ddphi1, dphi2, ddphi2, fx, fy
    )
    tau_body1 = (
        -m2z
        + b.a1 * rx * sin1
        - b.a1 * ry * cos1
        + (b.l1 - b.a1) * py * cos1
        - (b.l1 - b.a1) * px * sin1
    )
    tau_body2 = (
        m2z
        + b.a2 * py * cosa
        + b.a2 * px * sina
        + (b.l2 - b.a2) * fy * cosa
        + (b.l2 - b.a2) * fx * sina
    )
    r14 = b.I1 * ddphi1 + b.c1 * dphi1 - tau_body1
    r15 = b.I2 * ddphi2 + b.c2 * dphi2 - tau_body2
    if m.consistent:
        r14 -= b.c2 * dphi2
        r15 += b.I2 * ddphi1
    return r14, r15


@inline_kernel
def _solve2(a11, a12, a21, a22, b1, b2) -> tuple[float, float]:
    det = a11 * a22 - a12 * a21
    return (b1 * a22 - a12 * b2) / det, (a11 * b2 - a21 * b1) / det


@inline_kernel
def torque_drive(
    m: Model, phi1: float, dphi1: float, phi2: float, dphi2: float, m2z: float, fx: float, fy: float
) -> tuple[float, float]:
    """rad/s^2, (phi1'', phi2'') with the shoulder torque M2z given: (14) and (15) together."""
    sin1, cos1, sina, cosa = angles_trig(phi1, phi2)
    return torque_drive_trig(m, sin1, cos1, sina, cosa, dphi1, dphi2, m2z, fx, fy)


@inline_kernel
def torque_drive_trig(
    m: Model, sin1: float, cos1: float, sina: float, cosa: float, dphi1: float, dphi2: float,
    m2z: float, fx: float, fy: float,
) -> tuple[float, float]:  # fmt: skip
    """``torque_drive`` from sin/cos of phi1 and alpha (``angles_trig``)."""
    r1, r2 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 0.0, m2z, fx, fy)
    p1, p2 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 1.0, dphi2, 0.0, m2z, fx, fy)
    q1, q2 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 1.0, m2z, fx, fy)
    return _solve2(p1 - r1, q1 - r1, p2 - r2, q2 - r2, -r1, -r2)


@inline_kernel
def prescribed_drive(
    m: Model,
    phi1: float,
    dphi1: float,
    phi2: float,
    dphi2: float,
    ddphi2: float,
    fx: float,
    fy: float,
) -> tuple[float, float]:
    """(phi1'' in rad/s^2, M2z in N m) with the arm's motion given: (21) substituted into (14)."""
    sin1, cos1, sina, cosa = angles_trig(phi1, phi2)
    return prescribed_drive_trig(m, sin1, cos1, sina, cosa, dphi1, dphi2, ddphi2, fx, fy)


@inline_kernel
def prescribed_drive_trig(
    m: Model, sin1: float, cos1: float, sina: float, cosa: float, dphi1: float, dphi2: float,
    ddphi2: float, fx: float, fy: float,
) -> tuple[float, float]:  # fmt: skip
    """``prescribed_drive`` from sin/cos of phi1 and alpha (``angles_trig``)."""
    r1, r2 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, ddphi2, 0.0, fx, fy)
    p1, p2 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 1.0, dphi2, ddphi2, 0.0, fx, fy)
    q1, q2 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, ddphi2, 1.0, fx, fy)
    return _solve2(p1 - r1, q1 - r1, p2 - r2, q2 - r2, -r1, -r2)


@inline_kernel
def acceleration_response_trig(
    m: Model, prescribed: bool, sin1: float, cos1: float, sina: float, cosa: float,
    dphi1: float, dphi2: float, forces: bool = True, torque: bool = True,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """How the accelerations respond to the loads at a state given by sin/cos of phi1 and alpha
    (``angles_trig``) and the rates: the derivatives
    (d phi1''/d F_x, d phi1''/d F_y, d phi2''/d F_x, d phi2''/d F_y, d phi2''/d M2z).

    (14)-(15) are affine in (phi1'', phi2'', M2z, F_x, F_y), so these are exact, whatever the
    loads. With the prescribed arm, phi2'' is given and does not respond (zeros). ``forces`` and
    ``torque`` False skip what is not needed (zeros). The integrator uses them for the hand's and
    the shoulder's effective inertia, which bound its stable step.
    """
    r1, r2 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 0.0, 0.0, 0.0, 0.0)
    d1 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 1.0, dphi2, 0.0, 0.0, 0.0, 0.0)
    a1x = a1y = a2x = a2y = a2t = 0.0
    if prescribed:
        if not forces:
            return a1x, a1y, a2x, a2y, a2t
        # Unknowns phi1'' and M2z: a unit load u moves them by -[d1 dt]^-1 (du - r).
        dt = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 0.0, 1.0, 0.0, 0.0)
        dx = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 0.0, 0.0, 1.0, 0.0)
        dy = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 0.0, 0.0, 0.0, 1.0)
        a1x, _ = _solve2(d1[0] - r1, dt[0] - r1, d1[1] - r2, dt[1] - r2, r1 - dx[0], r2 - dx[1])
        a1y, _ = _solve2(d1[0] - r1, dt[0] - r1, d1[1] - r2, dt[1] - r2, r1 - dy[0], r2 - dy[1])
        return a1x, a1y, a2x, a2y, a2t
    d2 = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 1.0, 0.0, 0.0, 0.0)
    m11, m12, m21, m22 = d1[0] - r1, d2[0] - r1, d1[1] - r2, d2[1] - r2
    if forces:
        dx = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 0.0, 0.0, 1.0, 0.0)
        dy = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 0.0, 0.0, 0.0, 1.0)
        a1x, a2x = _solve2(m11, m12, m21, m22, r1 - dx[0], r2 - dx[1])
        a1y, a2y = _solve2(m11, m12, m21, m22, r1 - dy[0], r2 - dy[1])
    if torque:
        dt = _residuals_trig(m, sin1, cos1, sina, cosa, dphi1, 0.0, dphi2, 0.0, 1.0, 0.0, 0.0)
        _, a2t = _solve2(m11, m12, m21, m22, r1 - dt[0], r2 - dt[1])
    return a1x, a1y, a2x, a2y, a2t


@kernel
def shoulder_torque_required(
    m: Model,
    phi1: float,
    dphi1: float,
    ddphi1: float,
    phi2: float,
    dphi2: float,
    ddphi2: float,
    fx: float,
    fy: float,
) -> float:
    """N m, the shoulder torque M2z that (21) requires for the given motion."""
    _, r2 = residuals(m, phi1, dphi1, ddphi1, phi2, dphi2, ddphi2, 0.0, fx, fy)
    # (15) is r15 = (terms) - M2z, so M2z is the residual of (15) at M2z = 0.
    return r2


@kernel
def mechanical_energy(m: Model, phi1: float, dphi1: float, phi2: float, dphi2: float) -> float:
    """J, kinetic plus gravitational energy of both bodies (rigid-body values, both variants)."""
    b = m.body
    dal = -(dphi1 + dphi2)
    vx1 = -b.a1 * np.sin(phi1) * dphi1
    vy1 = b.a1 * np.cos(phi1) * dphi1
    vx2, vy2 = body2_point_velocity(b, phi1, dphi1, phi2, dphi2, b.a2)
    y1 = b.a1 * np.sin(phi1)
    y2 = body2_point(b, phi1, phi2, b.a2)[1]
    kinetic = (
        0.5 * b.m1 * (vx1 * vx1 + vy1 * vy1)
        + 0.5 * b.I1 * dphi1 * dphi1
        + 0.5 * b.m2 * (vx2 * vx2 + vy2 * vy2)
        + 0.5 * b.I2 * dal * dal
    )
    return kinetic + b.g * (b.m1 * y1 + b.m2 * y2)
