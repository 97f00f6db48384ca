"""The paper's model's parameters: Table 1, the ground, the figures' scenario defaults (SI units).

Table 1 (``BodyParameters``) and the ground of (22)-(24) (``GroundParameters``) are published
numbers every model starts from, so they live in ``fallenv.core`` (``table1``, ``contact``); this
module adds what only the paper's model has: the figures' scenario (``PAPER``), the two variants
of the equations (``DYNAMICS``) and the kernels' ``Model`` record, which ``model(...)`` makes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from fallenv.core.checks import check_choice
from fallenv.core.contact import Ground, GroundParameters
from fallenv.core.table1 import GROUND_DAMPING, GROUND_STIFFNESS, Body, BodyParameters

DYNAMICS = ("paper", "consistent")
"""``paper``: equations (14)-(15) as printed; ``consistent``: with body 2's absolute angular
acceleration and the reaction of the joint-2 damping on body 1 (see the README)."""


@dataclass(frozen=True)
class PaperDefaults:
    """The scenario of the paper's figures (Sect. 3): the defaults of ``fallenv.simulate``, of
    ``ForwardFall-v0``'s scenario arguments and of ``python -m fallenv.reproduce``."""

    arm_angle_deg: float = 13.5
    """deg, phi_Arm of the figures (the arm's angle from the ground's normal at touchdown)."""
    v0: float = 0.0
    """m/s, walking speed at the stumble, (25)-(26)."""
    lam: float = 4.0
    """1/s, speed of raising the arms in (20)."""
    ground_stiffness: float = GROUND_STIFFNESS
    """N/m, k = k_x = k_y of (22)-(23): the figures' "fixed ground parameters"."""
    ground_damping: float = GROUND_DAMPING
    """N s/m, b = b_x = b_y of (22)-(23)."""
    dynamics: str = "paper"
    """which equations: see ``DYNAMICS``."""
    t_max: float = 3.0
    """s, simulated time."""


PAPER = PaperDefaults()


class Model(NamedTuple):
    """Everything the equations of motion need: the body, the ground and the choice of equations."""

    body: Body
    ground: Ground
    consistent: bool
    """True: the consistent variant of (14)-(15); False: as printed."""


def model(
    body: BodyParameters | None = None,
    ground: GroundParameters | None = None,
    dynamics: str = PAPER.dynamics,
) -> Model:
    """Combine body, ground and the choice of equations into a kernel ``Model``."""
    body = body or BodyParameters()
    ground = ground or GroundParameters()
    check_choice("dynamics", dynamics, DYNAMICS)
    return Model(body.record(), ground.record(), dynamics == "consistent")


__all__ = [
    "DYNAMICS",
    "PAPER",
    "Body",
    "BodyParameters",
    "Ground",
    "GroundParameters",
    "Model",
    "PaperDefaults",
    "model",
]
