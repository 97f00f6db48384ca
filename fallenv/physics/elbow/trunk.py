"""The trunk can land: contact points on body 1 (the chest and the face) and the failure criterion.

A forward fall fails if the torso hits the ground faster than 0.5 m/s, or if the forearm loads
suffice to fracture the wrist: DeGoede K.M., Ashton-Miller J.A. (2003) J Biomech 36:413-420
(verified). The integrator reports each point's speed normal to the floor at its first contact.

The points are fixed in body 1's frame (``kinematics.body1_point``): a distance along body 1's
axis from the shoulder joint, and a distance forward of the axis. Their defaults are
ASSUMPTIONS (no anthropometric source retrieved for them): the front of the chest 5 cm below the
shoulder joint and 12 cm forward of the axis (half of a chest depth of about 24 cm), and the
forehead 15 cm above the shoulder joint and 10 cm forward. Lying face down (phi1 = 0) both are
below the axis, so falling forward the chest touches first, at tan(phi1) = 0.12 / 1.35.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from fallenv.core.checks import check_range

TORSO_IMPACT_SPEED_LIMIT = 0.5
"""m/s, a torso impact faster than this is a failed arrest (DeGoede & Ashton-Miller 2003)."""

TRUNK_POINTS = ("chest", "head")
"""The contact points of body 1, in the order of the state row's fields and reports."""


class Points(NamedTuple):
    """``TrunkPoints`` for the compiled kernels: (d, e) of each point in body 1's frame, m."""

    chest_d: float
    chest_e: float
    head_d: float
    head_e: float


@dataclass(frozen=True)
class TrunkPoints:
    """Where the chest and the face are on body 1, relative to the shoulder joint (m)."""

    chest_along: float = -0.05
    """m, along body 1's axis from the shoulder joint (negative: towards the feet)."""
    chest_forward: float = 0.12
    """m, forward of body 1's axis."""
    head_along: float = 0.15
    """m, along the axis from the shoulder joint."""
    head_forward: float = 0.10
    """m, forward of the axis."""

    def __post_init__(self) -> None:
        for name in ("chest_along", "head_along"):
            check_range(name, getattr(self, name), -1.0, 1.0)
        for name in ("chest_forward", "head_forward"):
            check_range(name, getattr(self, name), 0.0, 0.5, low_open=True)

    def record(self, l1: float) -> Points:
        """The kernels' ``Points`` for a body 1 whose shoulder is ``l1`` (m) from the feet."""
        chest_d, head_d = l1 + self.chest_along, l1 + self.head_along
        check_range("chest distance from the feet", chest_d, 0.0, math.inf, low_open=True)
        check_range("head distance from the feet", head_d, 0.0, math.inf, low_open=True)
        return Points(chest_d, self.chest_forward, head_d, self.head_forward)


def is_failed_arrest(torso_impact_speed: float) -> bool:
    """Whether a torso impact at this speed (m/s; NaN: no impact) fails DeGoede's criterion."""
    return bool(torso_impact_speed > TORSO_IMPACT_SPEED_LIMIT)
