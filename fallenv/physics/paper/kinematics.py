"""Positions, velocities and accelerations of the two bodies and the hand, (1)-(4).

Feet at the origin, x forward, y up. phi1 is body 1's angle from the +x axis (standing: pi/2);
phi2 is the shoulder angle from body 1 to body 2; alpha = pi - phi1 - phi2 (text under (4)).
Every point of body 2 is the shoulder plus a distance ``r`` along the arm: its centre of mass
(2) is r = a2, the hand (4) is r = l2. All functions are scalar kernels that also take numpy
arrays; b is a ``fallenv.physics.paper.parameters.Body``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fallenv.physics.paper.parameters import Body

import numpy as np

from fallenv.core.jit import inline_kernel, kernel


@kernel
def shoulder_position(b: Body, phi1: float) -> tuple[float, float]:
    """m, the shoulder joint l_1, (3)."""
    return b.l1 * np.cos(phi1), b.l1 * np.sin(phi1)


@inline_kernel
def angles_trig(phi1: float, phi2: float) -> tuple[float, float, float, float]:
    """(sin phi1, cos phi1, sin alpha, cos alpha), alpha = pi - phi1 - phi2: all that the
    positions, velocities and equations of motion need of the angles, computed once per
    evaluation by the integrator (the ``_trig`` functions take them)."""
    al = np.pi - phi1 - phi2
    return np.sin(phi1), np.cos(phi1), np.sin(al), np.cos(al)


@inline_kernel
def body2_point(b: Body, phi1: float, phi2: float, r: float) -> tuple[float, float]:
    """m, the point of body 2 at distance r from the shoulder: (2) for r = a2, (4) for r = l2."""
    sin1, cos1, sina, cosa = angles_trig(phi1, phi2)
    return body2_point_trig(b, sin1, cos1, sina, cosa, r)


@inline_kernel
def body2_point_trig(
    b: Body, sin1: float, cos1: float, sina: float, cosa: float, r: float
) -> tuple[float, float]:
    """m, ``body2_point`` from sin/cos of phi1 and alpha."""
    return b.l1 * cos1 + r * cosa, b.l1 * sin1 - r * sina


@inline_kernel
def body2_point_velocity(
    b: Body, phi1: float, dphi1: float, phi2: float, dphi2: float, r: float
) -> tuple[float, float]:
    """m/s, time derivative of ``body2_point``."""
    sin1, cos1, sina, cosa = angles_trig(phi1, phi2)
    return body2_point_velocity_trig(b, sin1, cos1, sina, cosa, dphi1, dphi2, r)


@inline_kernel
def body2_point_velocity_trig(
    b: Body, sin1: float, cos1: float, sina: float, cosa: float, dphi1: float, dphi2: float,
    r: float,
) -> tuple[float, float]:  # fmt: skip
    """m/s, ``body2_point_velocity`` from sin/cos of phi1 and alpha."""
    dal = -(dphi1 + dphi2)
    dx = -b.l1 * sin1 * dphi1 - r * sina * dal
    dy = b.l1 * cos1 * dphi1 - r * cosa * dal
    return dx, dy


@inline_kernel
def body2_point_acceleration_trig(
    b: Body,
    sin1: float,
    cos1: float,
    sina: float,
    cosa: float,
    dphi1: float,
    ddphi1: float,
    dphi2: float,
    ddphi2: float,
    r: float,
) -> tuple[float, float]:
    """m/s^2, second time derivative of ``body2_point`` from sin/cos of phi1 and alpha."""
    dal = -(dphi1 + dphi2)
    ddal = -(ddphi1 + ddphi2)
    ddx = -b.l1 * (sin1 * ddphi1 + cos1 * dphi1 * dphi1) - r * (sina * ddal + cosa * dal * dal)
    ddy = b.l1 * (cos1 * ddphi1 - sin1 * dphi1 * dphi1) - r * (cosa * ddal - sina * dal * dal)
    return ddx, ddy


@inline_kernel
def hand_position(b: Body, phi1: float, phi2: float) -> tuple[float, float]:
    """m, the hand l_2 = (x, y), (4) and the text under (24)."""
    return body2_point(b, phi1, phi2, b.l2)


@inline_kernel
def hand_velocity(
    b: Body, phi1: float, dphi1: float, phi2: float, dphi2: float
) -> tuple[float, float]:
    """m/s, time derivative of (4)."""
    return body2_point_velocity(b, phi1, dphi1, phi2, dphi2, b.l2)


@inline_kernel
def hand_position_trig(
    b: Body, sin1: float, cos1: float, sina: float, cosa: float
) -> tuple[float, float]:
    """m, ``hand_position`` from sin/cos of phi1 and alpha."""
    return body2_point_trig(b, sin1, cos1, sina, cosa, b.l2)


@inline_kernel
def hand_velocity_trig(
    b: Body, sin1: float, cos1: float, sina: float, cosa: float, dphi1: float, dphi2: float
) -> tuple[float, float]:
    """m/s, ``hand_velocity`` from sin/cos of phi1 and alpha."""
    return body2_point_velocity_trig(b, sin1, cos1, sina, cosa, dphi1, dphi2, b.l2)


@inline_kernel
def hand_acceleration(
    b: Body, phi1: float, dphi1: float, ddphi1: float, phi2: float, dphi2: float, ddphi2: float
) -> tuple[float, float]:
    """m/s^2, second time derivative of (4)."""
    al = np.pi - phi1 - phi2
    return body2_point_acceleration_trig(
        b, np.sin(phi1), np.cos(phi1), np.sin(al), np.cos(al), dphi1, ddphi1, dphi2, ddphi2, b.l2
    )


@inline_kernel
def centre_of_mass_accelerations_trig(
    b: Body,
    sin1: float,
    cos1: float,
    sina: float,
    cosa: float,
    dphi1: float,
    ddphi1: float,
    dphi2: float,
    ddphi2: float,
) -> tuple[float, float, float, float]:
    """m/s^2, (x1'', y1'', x2'', y2''): second time derivatives of (1) and (2), from sin/cos of
    phi1 and alpha computed once."""
    ddx1 = -b.a1 * (sin1 * ddphi1 + cos1 * dphi1 * dphi1)
    ddy1 = b.a1 * (cos1 * ddphi1 - sin1 * dphi1 * dphi1)
    ddx2, ddy2 = body2_point_acceleration_trig(
        b, sin1, cos1, sina, cosa, dphi1, ddphi1, dphi2, ddphi2, b.a2
    )
    return ddx1, ddy1, ddx2, ddy2


@kernel
def feet_to_hand_distance(l1: float, l2: float, phi2: float) -> float:
    """m, distance from the feet to the hand at shoulder angle phi2 (law of cosines in the
    feet-shoulder-hand triangle): x0 of (22) when the hand is on the ground."""
    return np.sqrt(l1 * l1 + l2 * l2 - 2.0 * l1 * l2 * np.cos(phi2))
