"""Locating a sign change inside a step: the Illinois variant of regula falsi.

Every integrator here holds its modes (contact, end stop, friction branch, ...) fixed inside a
step, so that the right-hand side is smooth there, and finds the instant a gap function changes
sign by integrating the step again to trial lengths tau in (0, h]. The bracket [lo, hi] around
the root shrinks by regula falsi; the Illinois rule halves the value kept at a side that was
kept twice in a row, so the bracket closes from both sides (superlinear convergence).

The two kernels below are one bracket update, inlined into each model's own location loop: the
loop itself must call the model's RK4 step and gap functions directly, because numba recompiles
a kernel that takes another kernel as an argument (or closes over one) in every process instead
of caching it, which would cost seconds at every start.
"""

from __future__ import annotations

from fallenv.core.jit import inline_kernel


@inline_kernel
def illinois_guess(lo: float, hi: float, g_lo: float, g_hi: float) -> float:
    """The next trial length: the regula falsi root of the bracket, its midpoint if that root
    does not lie strictly inside it."""
    tau = hi - g_hi * (hi - lo) / (g_hi - g_lo)
    if not (lo < tau < hi):
        tau = 0.5 * (lo + hi)
    return tau


@inline_kernel
def illinois_update(
    lo: float, hi: float, g_lo: float, g_hi: float, side: int, tau: float, g: float,
    crossed: bool,
) -> tuple[float, float, float, float, int]:  # fmt: skip
    """The bracket (lo, hi, g_lo, g_hi, side) after a trial at ``tau`` with gap ``g``:
    ``crossed`` (the trial lies past the sign change) moves ``hi``, else ``lo``; ``side`` is the
    side moved last (-1 high, 1 low, 0 none yet), the Illinois rule's memory."""
    if crossed:
        hi, g_hi = tau, g
        if side == -1:
            g_lo *= 0.5
        side = -1
    else:
        lo, g_lo = tau, g
        if side == 1:
            g_hi *= 0.5
        side = 1
    return lo, hi, g_lo, g_hi, side
