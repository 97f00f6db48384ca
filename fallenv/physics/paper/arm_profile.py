"""The prescribed arm motion (20) and the figures' arm angle phi_Arm <-> phi0 mapping."""

from __future__ import annotations

import functools
import math

import numpy as np

from fallenv.core.checks import check_range
from fallenv.core.jit import inline_kernel
from fallenv.physics.paper.kinematics import feet_to_hand_distance
from fallenv.physics.paper.parameters import BodyParameters


@inline_kernel
def exponential_profile(phi0: float, lam: float, t: float) -> tuple[float, float, float]:
    """(phi2, phi2', phi2'') at time t of phi2(t) = phi0 (1 - exp(-lam t)), (20)."""
    e = np.exp(-lam * t)
    return phi0 * (1.0 - e), phi0 * lam * e, -phi0 * lam * lam * e


def phi0_from_arm_angle(arm_angle_deg: float, body: BodyParameters | None = None) -> float:
    """rad, phi0 for the figures' arm angle phi_Arm (degrees from the vertical at touchdown).

    With the arm at phi0 and the hand on the ground (y = 0), the arm makes phi_Arm with the
    ground's normal: l1 sin(phi1c) = l2 cos(phi_Arm), so phi0 = pi/2 + phi_Arm - phi1c.
    """
    body = body or BodyParameters()
    return phi0_for_arm(arm_angle_deg, body.l1, body.l2)


@functools.lru_cache(maxsize=256)  # an environment's reset asks for the same angle each time
def phi0_for_arm(arm_angle_deg: float, l1: float, arm_length: float) -> float:
    """rad, ``phi0_from_arm_angle`` for a body 1 of length ``l1`` (m, feet to shoulder) and a
    straight arm of ``arm_length`` (m, shoulder to hand): any model's."""
    arm = math.radians(check_range("arm_angle_deg", arm_angle_deg, 0.0, 89.0))
    phi1c = math.asin(arm_length / l1 * math.cos(arm))
    return math.pi / 2 + arm - phi1c


def arm_angle_from_phi0(phi0: float, body: BodyParameters | None = None) -> float:
    """Degrees, the inverse of ``phi0_from_arm_angle``: law of sines in the feet-shoulder-hand
    triangle gives sin(phi1c) = l2 sin(phi0) / x0 with x0 of (22)."""
    body = body or BodyParameters()
    phi0 = check_range("phi0", phi0, 0.0, math.pi, low_open=True, high_open=True)
    x0 = feet_to_hand_distance(body.l1, body.l2, phi0)
    phi1c = math.asin(body.l2 * math.sin(phi0) / x0)
    return math.degrees(phi0 + phi1c - math.pi / 2)


def resolve_phi0(
    arm_angle_deg: float | None, phi0: float | None, body: BodyParameters | None = None
) -> float:
    """rad, phi0 from whichever of the two was given (phi0 wins when both are)."""
    if phi0 is not None:
        return check_range("phi0", phi0, 0.0, math.pi, low_open=True, high_open=True)
    if arm_angle_deg is None:
        raise ValueError("give arm_angle_deg (degrees, [0, 89]) or phi0 (radians, (0, pi))")
    return phi0_from_arm_angle(arm_angle_deg, body)
