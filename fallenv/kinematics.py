"""Positions, velocities and accelerations of the two bodies and the hand, (1)-(4).

Feet at the origin, x forward, y up. phi1 is body 1's angle from the +x axis (standing: pi/2);
phi2 is the shoulder angle from body 1 to body 2; alpha = pi - phi1 - phi2.
All functions are scalar kernels; m is a ``fallenv.parameters.Model``.
"""

from __future__ import annotations

import numpy as np

from fallenv._jit import kernel


@kernel
def alpha(phi1: float, phi2: float) -> float:
    """rad, the auxiliary angle alpha = pi - phi1 - phi2 (text under (4))."""
    return np.pi - phi1 - phi2


@kernel
def centre_of_mass_1(m, phi1: float) -> tuple[float, float]:
    """m, (x1, y1) of body 1's centre of mass, (1)."""
    return m.a1 * np.cos(phi1), m.a1 * np.sin(phi1)


@kernel
def centre_of_mass_2(m, phi1: float, phi2: float) -> tuple[float, float]:
    """m, (x2, y2) of body 2's centre of mass, (2)."""
    al = np.pi - phi1 - phi2
    return m.l1 * np.cos(phi1) + m.a2 * np.cos(al), m.l1 * np.sin(phi1) - m.a2 * np.sin(al)


@kernel
def shoulder_position(m, phi1: float) -> tuple[float, float]:
    """m, the shoulder joint l_1, (3)."""
    return m.l1 * np.cos(phi1), m.l1 * np.sin(phi1)


@kernel
def hand_position(m, phi1: float, phi2: float) -> tuple[float, float]:
    """m, the hand l_2 = (x, y), (4) and the text under (24)."""
    al = np.pi - phi1 - phi2
    return m.l1 * np.cos(phi1) + m.l2 * np.cos(al), m.l1 * np.sin(phi1) - m.l2 * np.sin(al)


@kernel
def hand_velocity(m, phi1: float, dphi1: float, phi2: float, dphi2: float) -> tuple[float, float]:
    """m/s, time derivative of (4)."""
    al = np.pi - phi1 - phi2
    dal = -(dphi1 + dphi2)
    dx = -m.l1 * np.sin(phi1) * dphi1 - m.l2 * np.sin(al) * dal
    dy = m.l1 * np.cos(phi1) * dphi1 - m.l2 * np.cos(al) * dal
    return dx, dy


@kernel
def centre_of_mass_accelerations(
    m, phi1: float, dphi1: float, ddphi1: float, phi2: float, dphi2: float, ddphi2: float
) -> tuple[float, float, float, float]:
    """m/s^2, (x1'', y1'', x2'', y2''): second time derivatives of (1) and (2)."""
    al = np.pi - phi1 - phi2
    return centre_of_mass_accelerations_trig(
        m, np.sin(phi1), np.cos(phi1), np.sin(al), np.cos(al), dphi1, ddphi1, dphi2, ddphi2
    )


@kernel
def centre_of_mass_accelerations_trig(
    m, s1: float, c1: float, sa: float, ca: float, dphi1, ddphi1, dphi2, ddphi2
) -> tuple[float, float, float, float]:
    """``centre_of_mass_accelerations`` from sin/cos of phi1 and alpha computed once."""
    dal = -(dphi1 + dphi2)
    ddal = -(ddphi1 + ddphi2)
    ddx1 = -m.a1 * (s1 * ddphi1 + c1 * dphi1 * dphi1)
    ddy1 = m.a1 * (c1 * ddphi1 - s1 * dphi1 * dphi1)
    ddx2 = -m.l1 * (s1 * ddphi1 + c1 * dphi1 * dphi1) - m.a2 * (sa * ddal + ca * dal * dal)
    ddy2 = m.l1 * (c1 * ddphi1 - s1 * dphi1 * dphi1) - m.a2 * (ca * ddal - sa * dal * dal)
    return ddx1, ddy1, ddx2, ddy2


@kernel
def hand_acceleration(
    m, phi1: float, dphi1: float, ddphi1: float, phi2: float, dphi2: float, ddphi2: float
) -> tuple[float, float]:
    """m/s^2, second time derivative of (4)."""
    s1, c1 = np.sin(phi1), np.cos(phi1)
    al = np.pi - phi1 - phi2
    sa, ca = np.sin(al), np.cos(al)
    dal = -(dphi1 + dphi2)
    ddal = -(ddphi1 + ddphi2)
    ddx = -m.l1 * (s1 * ddphi1 + c1 * dphi1 * dphi1) - m.l2 * (sa * ddal + ca * dal * dal)
    ddy = m.l1 * (c1 * ddphi1 - s1 * dphi1 * dphi1) - m.l2 * (ca * ddal - sa * dal * dal)
    return ddx, ddy
