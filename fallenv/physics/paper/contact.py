"""Spring-damper ground contact at the hand, (22)-(24): the law and x0 of (22).

The law itself, ``ground_force``, is shared with other models (``fallenv.core.contact``); what is
the paper's own is where the horizontal spring is anchored.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fallenv.core.table1 import Body

from fallenv.core.contact import ground_force
from fallenv.physics.paper.kinematics import feet_to_hand_distance


def paper_anchor(b: Body, phi0: float) -> float:
    """m, x0 of (22): where the hand touches if the arm is exactly at phi0; b is a ``Body``.

    Plain Python around the compiled distance, called once per reset: as a kernel it took the
    record, and numba typed the record field by field on every call (a few us per reset)."""
    return feet_to_hand_distance(b.l1, b.l2, phi0)


__all__ = ["ground_force", "paper_anchor"]
