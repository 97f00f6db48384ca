"""Spring-damper ground contact at the hand, (22)-(24): the law and x0 of (22).

The law itself, ``ground_force``, is shared with other models (``fallenv.core.contact``); what is
the paper's own is where the horizontal spring is anchored.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from fallenv.core.table1 import Body

from fallenv.core.contact import ground_force
from fallenv.core.jit import kernel
from fallenv.physics.paper.kinematics import feet_to_hand_distance


@kernel
def paper_anchor(b: Body, phi0: float) -> float:
    """m, x0 of (22): where the hand touches if the arm is exactly at phi0; b is a ``Body``."""
    return feet_to_hand_distance(b.l1, b.l2, phi0)


__all__ = ["ground_force", "paper_anchor"]
