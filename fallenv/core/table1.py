"""The paper's published body and ground: Table 1 and the figures' ground of Sect. 3 (SI units).

Every model starts from these numbers: the paper's model takes them as they are, the elbow model
splits Table 1's arms at the elbow (its ``body="paper"`` preset) and scales its hand contact from
the figures' ground. ``BodyParameters`` is what users build and read; ``Body`` is the flat,
immutable record the compiled kernels take (numba cannot take dataclasses).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

from fallenv.core.checks import check_non_negative, check_positive, check_range

GROUND_STIFFNESS = 16000.0
"""N/m, k = k_x = k_y of (22)-(23) in the paper's figures ("fixed ground parameters", Sect. 3)."""
GROUND_DAMPING = 1000.0
"""N s/m, b = b_x = b_y of (22)-(23) in the paper's figures."""

UPRIGHT_PHI1 = math.pi / 2
"""rad, body 1 standing upright (phi1 is measured from the +x axis, text above (25))."""


@dataclass(frozen=True)
class BodyParameters:
    """Body segment lengths, masses, moments of inertia and damping (Table 1).

    Body 1 is the legs, trunk and head, pivoting at the feet; body 2 is both arms, hinged at the
    shoulder.
    """

    a1: float = 1.01
    """m, feet to the centre of mass of body 1."""
    a2: float = 0.22
    """m, shoulder to the centre of mass of body 2."""
    l1: float = 1.4
    """m, feet (support point) to the shoulder joint."""
    l2: float = 0.53
    """m, whole length of the upper limb (shoulder to hand)."""
    r: float = 1.03
    """m, height of the whole body's centre of mass when standing, arms along the body (26)."""
    m1: float = 61.0
    """kg, mass of body 1."""
    m2: float = 7.4
    """kg, mass of body 2 (both arms)."""
    I1: float = 9.9
    """kg m^2, moment of inertia of body 1 about its centre of mass."""
    I2: float = 0.232
    """kg m^2, moment of inertia of body 2 about its centre of mass."""
    I: float = 10.3  # noqa: E741 - the paper's symbol in (26)
    """kg m^2, moment of inertia "around the legs axis" used only in (26)."""
    c1: float = 0.1
    """N m s, viscous damping of joint 1 (feet)."""
    c2: float = 0.1
    """N m s, viscous damping of joint 2 (shoulder)."""
    g: float = 9.81
    """m s^-2, gravity."""

    def __post_init__(self) -> None:
        for name in ("a1", "a2", "l1", "l2", "r", "m1", "m2", "I1", "I2", "I", "g"):
            check_positive(name, getattr(self, name))
        for name in ("c1", "c2"):
            check_non_negative(name, getattr(self, name))
        check_range("a1", self.a1, 0.0, self.l1, low_open=True, high_open=True)
        check_range("a2", self.a2, 0.0, self.l2, low_open=True, high_open=True)

    @property
    def mass(self) -> float:
        """kg, total mass m1 + m2."""
        return self.m1 + self.m2

    @property
    def weight(self) -> float:
        """N, body weight (m1 + m2) g, the unit of the reward and of 'body weights' in tables."""
        return self.mass * self.g

    def record(self) -> Body:
        """The kernels' ``Body`` record of these parameters (made once per parameter set: an
        episode's reset asks for it)."""
        return _record(self)


@functools.lru_cache(maxsize=64)
def _record(body: BodyParameters) -> Body:
    return Body(**{f: float(getattr(body, f)) for f in Body._fields})


class Body(NamedTuple):
    """Table 1 for the compiled kernels (fields of ``BodyParameters`` that the equations use)."""

    a1: float
    a2: float
    l1: float
    l2: float
    m1: float
    m2: float
    I1: float
    I2: float
    c1: float
    c2: float
    g: float
