"""The linear spring-damper ground of (22)-(24): the paper's contact law, which every model
may use at its contact points (the paper's hand; the elbow model's ``contact="paper"``)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import NamedTuple

from fallenv.core.checks import check_bool, check_non_negative
from fallenv.core.jit import inline_kernel
from fallenv.core.table1 import GROUND_DAMPING, GROUND_STIFFNESS


@dataclass(frozen=True)
class GroundParameters:
    """Spring-damper ground contact at the hand, (22)-(24)."""

    kx: float = GROUND_STIFFNESS
    """N/m, horizontal ground stiffness."""
    ky: float = GROUND_STIFFNESS
    """N/m, vertical ground stiffness."""
    bx: float = GROUND_DAMPING
    """N s/m, horizontal ground damping."""
    by: float = GROUND_DAMPING
    """N s/m, vertical ground damping."""
    adhesive: bool = True
    """True: (23) as printed, F_y may pull the hand down while it rises below y = 0.
    False: F_y is clipped at zero (and F_x vanishes with it)."""

    def __post_init__(self) -> None:
        for name in ("kx", "ky", "bx", "by"):
            check_non_negative(name, getattr(self, name))
        check_bool("adhesive", self.adhesive)

    @classmethod
    def isotropic(cls, k: float, b: float, adhesive: bool = True) -> GroundParameters:
        """k_x = k_y = k and b_x = b_y = b, as in all of the paper's simulations."""
        check_non_negative("ground_stiffness", k)
        check_non_negative("ground_damping", b)
        return cls(kx=k, ky=k, bx=b, by=b, adhesive=adhesive)

    def record(self) -> Ground:
        """The kernels' ``Ground`` record of these parameters."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        return Ground(**{k: float(v) if k != "adhesive" else bool(v) for k, v in values.items()})


class Ground(NamedTuple):
    """The ground of one scenario for the compiled kernels (``GroundParameters``)."""

    kx: float
    ky: float
    bx: float
    by: float
    adhesive: bool


@inline_kernel
def ground_force(
    g: Ground, x: float, y: float, dx: float, dy: float, x0: float, in_contact: bool
) -> tuple[float, float]:
    """N, (F_x, F_y) on the contact point (the paper's hand: both hands), (22)-(23).

    ``in_contact`` is the step function 1(-y) of (24), i.e. y < 0. The integrators pass it as a
    mode that only changes at located touchdown and lift-off instants, so that the right-hand side
    is smooth inside every step. With ``g.adhesive`` False, F_y is clipped at zero and F_x vanishes
    with it (no pulling, no friction without a normal force). x0 is the anchor of the horizontal
    spring.
    """
    if not in_contact:
        return 0.0, 0.0
    fx = -(g.kx * (x - x0) + g.bx * dx)
    fy = -(g.ky * y + g.by * dy)
    if not g.adhesive and fy < 0.0:
        return 0.0, 0.0
    return fx, fy
