"""The shoulder in the torque drive: strength and end stops (physiology, not the paper).

The published numbers (Hurley 1995; Gill et al. 2020, AAOS) are shared with other models
(``fallenv.core.physiology``); the end-stop law below is this model's.
"""

from __future__ import annotations

from fallenv.core.jit import inline_kernel
from fallenv.core.physiology import MAX_TORQUE, RANGE_OF_MOTION_DEG, STOP_DAMPING, STOP_STIFFNESS


@inline_kernel
def stop_torque(
    phi2: float, dphi2: float, low: float, high: float, stiffness: float, damping: float
) -> float:
    """N m, passive torque of the shoulder's end stops on body 2 (zero inside [low, high]).

    Hunt-Crossley form, -depth (stiffness + damping * rate into the stop): continuous where the
    arm enters the stop (no jump that a fixed step would smear), and the damping only resists
    motion further in, so the stop never pulls the arm back (no stickiness).
    """
    if phi2 > high:
        depth = phi2 - high
        return -depth * (stiffness + damping * max(dphi2, 0.0))
    if phi2 < low:
        depth = low - phi2
        return depth * (stiffness + damping * max(-dphi2, 0.0))
    return 0.0


__all__ = ["MAX_TORQUE", "RANGE_OF_MOTION_DEG", "STOP_DAMPING", "STOP_STIFFNESS", "stop_torque"]
