"""Initial conditions (25)-(26)."""

from __future__ import annotations

import math

from fallenv.core.checks import check_non_negative
from fallenv.physics.paper.parameters import BodyParameters


def initial_dphi1(v0: float, body: BodyParameters | None = None) -> float:
    """rad/s, phi1'(0) = -(m1 + m2) v0 r / I from the stumbling impulse, (25)-(26).

    Uses Table 1's I = 10.3 kg m^2 and r = 1.03 m as printed, so v0 = 2 m/s gives -13.7 rad/s.
    """
    body = body or BodyParameters()
    v0 = check_non_negative("v0", v0)
    return -(body.m1 + body.m2) * v0 * body.r / body.I


INITIAL_PHI1 = math.pi / 2
"""rad, standing upright with the arms along the body (text above (25))."""
