"""The pieces of a guarded fixed-step RK4 step that every model's integrator is made of.

Classical RK4 is stable for h lambda on the negative real axis down to about -2.785 and on the
imaginary axis up to about 2.828. A stiff phase (a contact, an end stop, a muscle's
force-velocity slope) makes lambda large, so each integrator bounds the fastest rate of its stiff
loads at the current state and splits a step into pieces that keep h x rate under a limit
(``limited_step``, ``even_pieces``). As for event location (``fallenv.core.events``), the model's
own right-hand side is called by its own step function, with these pieces inlined.
"""

from __future__ import annotations

import numpy as np

from fallenv.core.jit import inline_kernel

MAX_DT = 0.005
"""s, the longest fixed step any model accepts: touchdown, lift-off and the stiff loads are
resolved inside a step whatever its length, the free fall between them is not."""

RK4_REAL_LIMIT = 2.785
"""Where RK4's stability region ends on the negative real axis (h lambda), for decay rates."""
RK4_IMAGINARY_LIMIT = 2.828
"""Where it ends on the imaginary axis (h omega), for oscillations."""


@inline_kernel
def rk4_increment(w: float, k1: float, k2: float, k3: float, k4: float) -> float:
    """RK4's change of one variable over a step, w (k1 + 2 k2 + 2 k3 + k4) with w = h / 6."""
    return w * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@inline_kernel
def limited_step(h: float, limit: float, rate: float) -> float:
    """s, ``h`` shortened so that h x ``rate`` stays within ``limit`` (a rate <= 0: as it is)."""
    if rate > 0.0:
        return min(h, limit / rate)
    return h


@inline_kernel
def even_pieces(remaining: float, rate: float, limit: float) -> float:
    """s, the length of the fewest equal pieces of ``remaining`` whose h x ``rate`` stays within
    ``limit``."""
    n = np.ceil(remaining * rate / limit)
    return remaining / max(n, 1.0)
