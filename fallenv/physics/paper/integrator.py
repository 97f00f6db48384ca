"""Fixed-step RK4 with touchdown and lift-off located inside the step.

This is the integrator both ``fallenv.simulate`` and the environment step with. The contact force
(22)-(24) switches on when the hand crosses y = 0; inside a step the contact mode is held fixed,
so the right-hand side is smooth, and a crossing found at the end of a step is located by
re-integrating the step to the crossing (Illinois regula falsi, to 1e-10 s), switching the mode,
and finishing the step. The hand force is evaluated at the touchdown instant itself, where the
damping term makes F_y jump to its maximum; a maximum inside contact (the middle of three
samples the largest) is located where dF_y/dt changes sign, by integrating to it from the middle
sample, so a peak inside a step is neither under- nor over-reported (the parabola through the
three samples, the fallback, missed a 2-ms spike by 1.4e-3).

A simulation's state is one row of ``fallenv.physics.paper.state``; the scenario's ground and
choice of equations live in the row too, so one batch can mix scenarios.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from fallenv.core.events import illinois_guess, illinois_update
from fallenv.core.jit import inline_kernel, kernel, parallel_kernel, prange
from fallenv.core.peaks import (
    note_contact_sample,
    note_peak,
    shift_contact_samples,
    start_contact_samples,
)
from fallenv.core.rk4 import limited_step
from fallenv.core.rows import STATUS_NONFINITE, as_flag, flag
from fallenv.physics.paper.arm_profile import exponential_profile
from fallenv.physics.paper.contact import ground_force
from fallenv.physics.paper.dynamics import (
    acceleration_response_trig,
    prescribed_drive_trig,
    torque_drive_trig,
)
from fallenv.physics.paper.kinematics import (
    angles_trig,
    hand_acceleration,
    hand_position,
    hand_position_trig,
    hand_velocity,
    hand_velocity_trig,
)
from fallenv.physics.paper.parameters import Body, Ground, Model
from fallenv.physics.paper.shoulder import stop_torque
from fallenv.physics.paper.state import Field, in_contact, is_finite_state

_LOCATE_TOL = 1e-10  # s, width of the final bracket around a touchdown or lift-off
_MAX_SWITCHES = 64  # contact-mode changes located inside one substep; more: chattering
_MAX_PIECES = 100_000  # pieces of one substep at most; beyond, the state counts as diverging

DAMPING_LIMIT = 1.0
"""Largest h * beta of a step, beta the fastest decay rate of the spring-dampers (ground at the
hand, shoulder end stops) on their effective inertia. RK4 is stable up to 2.78."""
STIFFNESS_LIMIT = 0.2
"""Largest h * omega of a step, omega their highest natural frequency (RK4 is stable up to 2.83;
at 0.5 it loses 2e-4 of an oscillation's amplitude per step)."""
STOP_LIMIT = 0.2
"""Largest h * omega in the shoulder's end stops. At 0.5 (with the stop's damping under the
stability limit ``DAMPING_LIMIT`` only) each bounce cost 1e-4 rad of the arm's angle and a
whole episode of random torques at 1 ms ended 3 % off in its peak (issue 20)."""
STOP_DAMPING_LIMIT = 0.2
"""Largest h * beta in an end stop, beta its damping's decay rate on the arm's inertia (an
accuracy bound, tighter than the ground's stability bound ``DAMPING_LIMIT``)."""
ROTATION_LIMIT = 0.05
"""rad, largest turn of the torque-driven arm in one step (a strong drive swings it at tens of
rad/s, and 5-ms steps then missed the held-out peak by 0.6 %)."""
APPROACH_HORIZON = 0.01
"""s: an arm that would reach an end stop this soon at its current rate limits the step (see
``stable_step``)."""
ARM_LIMIT = 0.125
"""Largest h * lam of a step while the prescribed arm (20) is still accelerating (lam t < 20):
the body's reaction to phi2'' = -phi0 lam^2 exp(-lam t) is resolved in time (at 0.5 a fall with
lam = 97 1/s on soft ground, 4 ms steps, ended 1.6e-3 low in F_y; at 0.25 another, lam = 100,
1.1e-3 low: the body's angle was 1.1e-4 rad off after the arm's rise, and fourth order in h lam)."""


class Drive(NamedTuple):
    """How the shoulder moves: prescribed by (20), or free under a shoulder torque."""

    prescribed: bool
    phi2_min: float  # rad, end stops of the torque drive
    phi2_max: float
    stop_stiffness: float  # N m/rad
    stop_damping: float  # N m s/rad


@kernel
def ground_of(row: np.ndarray) -> Ground:
    """The ground of the row's scenario."""
    return Ground(
        row[Field.KX], row[Field.KY], row[Field.BX], row[Field.BY], flag(row[Field.ADHESIVE])
    )


@kernel
def model_of(body: Body, row: np.ndarray) -> Model:
    """The ``Model`` of the row's scenario: ``body`` with the row's ground and equations."""
    return Model(body, ground_of(row), flag(row[Field.CONSISTENT]))


class Arm(NamedTuple):
    """The prescribed arm (20) of one row: all the right-hand side needs of the row, which
    itself, an array, is not passed down (each array argument of a compiled call costs two
    atomic reference-count updates, in every evaluation). A record, not a plain tuple, so that
    a row passed in its place is a typing error, not two wrong numbers."""

    phi0: float  # rad
    lam: float  # 1/s


@kernel
def arm_of(row: np.ndarray) -> Arm:
    """The row's ``Arm``."""
    return Arm(row[Field.PHI0], row[Field.LAM])


@inline_kernel
def _arm(d: Drive, arm, t, phi2, dphi2):
    """(phi2, phi2', phi2'') for the prescribed drive; the state's own values otherwise."""
    if d.prescribed:
        return exponential_profile(arm.phi0, arm.lam, t)
    return phi2, dphi2, 0.0


@inline_kernel
def evaluate(
    m: Model, d: Drive, arm: Arm, t: float, phi1: float, dphi1: float, phi2: float,
    dphi2: float, torque: float, contact: bool, x0: float,
) -> tuple[float, float, float, float, float, float, float, float]:  # fmt: skip
    """All loads and accelerations at one instant.

    Returns (phi1'', phi2'', F_x, F_y, M2z, end-stop torque, phi2, phi2'): M2z is the
    commanded ``torque`` in the torque drive and the torque (21) requires in the prescribed one.
    """
    phi2, dphi2, ddphi2 = _arm(d, arm, t, phi2, dphi2)
    sin1, cos1, sina, cosa = angles_trig(phi1, phi2)
    x, y = hand_position_trig(m.body, sin1, cos1, sina, cosa)
    dx, dy = hand_velocity_trig(m.body, sin1, cos1, sina, cosa, dphi1, dphi2)
    fx, fy = ground_force(m.ground, x, y, dx, dy, x0, contact)
    if d.prescribed:
        ddphi1, m2z = prescribed_drive_trig(m, sin1, cos1, sina, cosa, dphi1, dphi2, ddphi2, fx, fy)
        stop = 0.0
    else:
        stop = stop_torque(phi2, dphi2, d.phi2_min, d.phi2_max, d.stop_stiffness, d.stop_damping)
        m2z = torque
        ddphi1, ddphi2 = torque_drive_trig(
            m, sin1, cos1, sina, cosa, dphi1, dphi2, m2z + stop, fx, fy
        )
    return ddphi1, ddphi2, fx, fy, m2z, stop, phi2, dphi2


@inline_kernel
def _rates(m, d, arm, t, phi1, dphi1, phi2, dphi2, torque, contact, x0):
    ddphi1, ddphi2, _, _, _, _, phi2, dphi2 = evaluate(
        m, d, arm, t, phi1, dphi1, phi2, dphi2, torque, contact, x0
    )
    return dphi1, ddphi1, dphi2, ddphi2


@kernel
def rk4_step(
    m: Model, d: Drive, arm: Arm, t: float, s: tuple[float, float, float, float],
    h: float, torque: float, contact: bool, x0: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """One classical RK4 step of length h from state s = (phi1, phi1', phi2, phi2').

    The four stages are one loop, so that the compiled right-hand side, inlined, appears once
    (four copies took a minute to compile); the sum k1 + 2 k2 + 2 k3 + k4 is accumulated in
    that order, the same floating-point operations as ``rk4_increment``.
    """
    p1, v1, p2, v2 = s
    hh = 0.5 * h
    ts, q1, q2, q3, q4 = t, p1, v1, p2, v2  # where the stage evaluates
    a1 = a2 = a3 = a4 = 0.0
    for stage in range(4):
        k1, k2, k3, k4 = _rates(m, d, arm, ts, q1, q2, q3, q4, torque, contact, x0)
        if stage == 0:
            a1, a2, a3, a4 = k1, k2, k3, k4
        elif stage == 3:
            a1, a2, a3, a4 = a1 + k1, a2 + k2, a3 + k3, a4 + k4
        else:
            a1, a2, a3, a4 = a1 + 2.0 * k1, a2 + 2.0 * k2, a3 + 2.0 * k3, a4 + 2.0 * k4
        c = h if stage == 2 else hh
        ts, q1, q2, q3, q4 = t + c, p1 + c * k1, v1 + c * k2, p2 + c * k3, v2 + c * k4
    w = h / 6.0
    p1, v1, p2, v2 = p1 + w * a1, v1 + w * a2, p2 + w * a3, v2 + w * a4
    if d.prescribed:
        # The arm's angle is known exactly; do not let quadrature error creep into it.
        p2, v2, _ = exponential_profile(arm.phi0, arm.lam, t + h)
    return p1, v1, p2, v2


@kernel
def _hand_y(m, s):
    return hand_position(m.body, s[0], s[2])[1]


@kernel
def _crossed(contact, y):
    """Whether the contact mode must change: 1(-y) of (24) is 1 exactly when y < 0."""
    return (y < 0.0) != contact


@kernel
def _gap(m, d, arm, t, s, x0, kind):
    """The function whose sign change a step must not cross unnoticed: the hand's height y
    (kind 0: touchdown and lift-off); kinks of the right-hand side, where RK4 would lose its
    order: the ground's unclipped push -(k_y y + b_y y') (kind 1: where a ground that cannot pull
    lets go), the depth into the shoulder's upper and lower end stops (kinds 2 and 3), and in a
    stop the arm's rate into it (kind 4: the stop's damping acts only inward, ``stop_torque``,
    so its torque has a kink where the arm turns round; 1 outside the stops)."""
    if kind == 0:
        return _hand_y(m, s)
    if kind == 2:
        return s[2] - d.phi2_max
    if kind == 3:
        return d.phi2_min - s[2]
    if kind == 4:
        if s[2] > d.phi2_max:
            return s[3]
        if s[2] < d.phi2_min:
            return -s[3]
        return 1.0
    phi2, dphi2, _ = _arm(d, arm, t, s[2], s[3])
    y = hand_position(m.body, s[0], phi2)[1]
    dy = hand_velocity(m.body, s[0], s[1], phi2, dphi2)[1]
    return -(m.ground.ky * y + m.ground.by * dy)


@kernel
def _locate(m, d, arm, t, s, h, torque, contact, x0, y_lo, y_hi, kind=0):
    """Time tau in (0, h] just past the sign change of ``_gap`` inside the step (Illinois,
    ``fallenv.core.events``).

    Returns the far end of a bracket narrower than _LOCATE_TOL, so the state there is strictly on
    the new side of the ground and the switched mode is consistent with (24).
    """
    lo, hi = 0.0, h
    side = 0
    # Past the change: y < 0 disagrees with the contact mode (24), or the kink's gap has left
    # the sign it had at the start of the step.
    negative_before = contact if kind == 0 else y_lo < 0.0
    for _ in range(100):
        if hi - lo < _LOCATE_TOL:
            break
        tau = illinois_guess(lo, hi, y_lo, y_hi)
        y = _gap(m, d, arm, t + tau, rk4_step(m, d, arm, t, s, tau, torque, contact, x0), x0, kind)
        lo, hi, y_lo, y_hi, side = illinois_update(
            lo, hi, y_lo, y_hi, side, tau, y, (y < 0.0) != negative_before
        )
    return hi


_PEAK_FIELDS = tuple(int(f) for f in (
    Field.PEAK_FY, Field.PEAK_TIME,
    Field.SAMPLE_A_T, Field.SAMPLE_A_FY, Field.SAMPLE_B_T, Field.SAMPLE_B_FY,
))  # fmt: skip
"""Where the row keeps its running peak of F_y and the samples that refine it."""


@kernel
def _stop_step(d: Drive, inertia_inv: float, into: float) -> float:
    """s, the step ``STOP_LIMIT`` allows in an end stop pressed at ``into`` rad/s (Hunt-Crossley:
    stiffness plus depth-scaled damping, on the arm's inverse inertia d(phi2'')/dM2z)."""
    omega2 = inertia_inv * (d.stop_stiffness + d.stop_damping * max(into, 0.0))
    return STOP_LIMIT / np.sqrt(omega2)


@kernel
def stable_step(
    m: Model, d: Drive, t: float, s: tuple[float, float, float, float], contact: bool, lam: float
) -> float:
    """s, the longest RK4 step that keeps the spring-dampers active at state s stable and
    accurate (``DAMPING_LIMIT``, ``STIFFNESS_LIMIT``, ``STOP_LIMIT``); infinity when none is
    active.

    The ground (22)-(23) acts on the hand through the effective inverse mass C = J A (J the
    hand's Jacobian, A = d(phi'')/dF from (14)-(15)); its decay rate is bounded by the infinity
    norm of C diag(b_x, b_y) and its frequency by the root of that of C diag(k_x, k_y). The end
    stops act on phi2 through d(phi2'')/dM2z, with the Hunt-Crossley stiffness and damping at
    the current depth. With the prescribed arm, ``ARM_LIMIT`` bounds h lam early in (20).

    An arm moving into a stop it would reach within ``APPROACH_HORIZON`` at its current rate:
    the step ends one in-stop step (``STOP_LIMIT`` at the entry's rate) after that entry, so
    that the entry and the bounce back out of the stiff stop never both fall inside one step,
    where neither end is in the stop and the sign change of the depth goes unseen.
    """
    phi1, dphi1, phi2, dphi2 = s
    h = np.inf
    if d.prescribed and lam * t < 20.0:
        h = ARM_LIMIT / lam
    if not d.prescribed:
        h = limited_step(h, ROTATION_LIMIT, abs(dphi2))
    in_stop = not d.prescribed and (phi2 >= d.phi2_max or phi2 <= d.phi2_min)
    approach = np.inf
    if not d.prescribed and not in_stop:
        if dphi2 > 0.0:
            approach = (d.phi2_max - phi2) / dphi2
        elif dphi2 < 0.0:
            approach = (phi2 - d.phi2_min) / -dphi2
    near = approach < APPROACH_HORIZON
    if not contact and not in_stop and not near:
        return h
    sin1, cos1, sina, cosa = angles_trig(phi1, phi2)
    a1x, a1y, a2x, a2y, a2t = acceleration_response_trig(
        m, d.prescribed, sin1, cos1, sina, cosa, dphi1, dphi2, contact, in_stop or near
    )
    if near:
        h = min(h, approach + _stop_step(d, abs(a2t), abs(dphi2)))
    rate = 0.0
    omega2 = 0.0
    if contact:
        g = m.ground
        jx1, jy1 = hand_velocity_trig(m.body, sin1, cos1, sina, cosa, 1.0, 0.0)
        jx2, jy2 = hand_velocity_trig(m.body, sin1, cos1, sina, cosa, 0.0, 1.0)
        cxx, cxy = jx1 * a1x + jx2 * a2x, jx1 * a1y + jx2 * a2y
        cyx, cyy = jy1 * a1x + jy2 * a2x, jy1 * a1y + jy2 * a2y
        rate = max(abs(cxx) * g.bx + abs(cxy) * g.by, abs(cyx) * g.bx + abs(cyy) * g.by)
        omega2 = max(abs(cxx) * g.kx + abs(cxy) * g.ky, abs(cyx) * g.kx + abs(cyy) * g.ky)
    if in_stop:
        depth = phi2 - d.phi2_max if phi2 >= d.phi2_max else d.phi2_min - phi2
        into = dphi2 if phi2 >= d.phi2_max else -dphi2
        inertia_inv = abs(a2t)
        h = limited_step(h, STOP_DAMPING_LIMIT, inertia_inv * d.stop_damping * depth)
        h = min(h, _stop_step(d, inertia_inv, into))
    h = limited_step(h, DAMPING_LIMIT, rate)
    if omega2 > 0.0:
        h = limited_step(h, STIFFNESS_LIMIT, np.sqrt(omega2))
    return h


@kernel
def _force_rate_y(m, d, arm, t, s, torque, x0):
    """N/s, dF_y/dt in contact: -(k_y y' + b_y y'') from (23), the push of a ground pressed in."""
    ddphi1, ddphi2, _, _, _, _, phi2, dphi2 = evaluate(
        m, d, arm, t, s[0], s[1], s[2], s[3], torque, True, x0
    )
    dy = hand_velocity(m.body, s[0], s[1], phi2, dphi2)[1]
    ddy = hand_acceleration(m.body, s[0], s[1], ddphi1, phi2, dphi2, ddphi2)[1]
    return -(m.ground.ky * dy + m.ground.by * ddy)


@kernel
def _located_peak(m, d, arm, t, s, lo, hi, g_lo, g_hi, torque, x0):
    """(time, F_y) of the maximum of F_y between t + lo and t + hi, where dF_y/dt (g_lo >= 0 at
    lo, g_hi < 0 at hi) turns negative: Illinois on dF_y/dt, integrating from (t, s), backwards
    for lo < 0 (within one piece's length, the mode and torque those of (t, s))."""
    side = 0
    for _ in range(100):
        if hi - lo < _LOCATE_TOL:
            break
        tau = illinois_guess(lo, hi, g_lo, g_hi)
        g = _force_rate_y(
            m, d, arm, t + tau, rk4_step(m, d, arm, t, s, tau, torque, True, x0), torque, x0
        )
        lo, hi, g_lo, g_hi, side = illinois_update(lo, hi, g_lo, g_hi, side, tau, g, g < 0.0)
    tau = 0.5 * (lo + hi)
    return t + tau, _force_y(
        m, d, arm, t + tau, rk4_step(m, d, arm, t, s, tau, torque, True, x0), x0
    )


@kernel
def _contact_sample(m, d, row, arm, t_prev, s_prev, t, s, torque, x0):
    """Note F_y at the end (t, s) of a piece in contact that began at (t_prev, s_prev), with a
    maximum of F_y inside the last two pieces located (``_located_peak``) rather than estimated:
    where the piece's end is a new peak but F_y already falls there, the maximum is inside this
    piece; where the piece's start is the largest of the last three samples, it is on the side
    of the start that dF_y/dt points to. Otherwise (no sign change found) the parabola through
    the three samples estimates it (``note_contact_sample``)."""
    fy = _force_y(m, d, arm, t, s, x0)
    ta, fa = row[Field.SAMPLE_A_T], row[Field.SAMPLE_A_FY]
    tb, fb = row[Field.SAMPLE_B_T], row[Field.SAMPLE_B_FY]
    if tb != t_prev or not t > tb:
        note_contact_sample(row, t, fy, _PEAK_FIELDS)
        return
    g_lo = g_hi = np.nan
    lo = hi = 0.0
    if fy > row[Field.PEAK_FY]:
        g_end = _force_rate_y(m, d, arm, t, s, torque, x0)
        if g_end < 0.0:
            lo, hi, g_hi = 0.0, t - tb, g_end
            g_lo = _force_rate_y(m, d, arm, tb, s_prev, torque, x0)
    elif tb > ta and fb >= fa and fb >= fy:
        g_b = _force_rate_y(m, d, arm, tb, s_prev, torque, x0)
        if g_b >= 0.0:
            lo, hi, g_lo = 0.0, t - tb, g_b
            g_hi = _force_rate_y(m, d, arm, t, s, torque, x0)
        else:
            lo, hi, g_hi = ta - tb, 0.0, g_b
            g_lo = _force_rate_y(
                m, d, arm, ta, rk4_step(m, d, arm, tb, s_prev, lo, torque, True, x0), torque, x0
            )
    if g_lo >= 0.0 and g_hi < 0.0:
        t_peak, f_peak = _located_peak(m, d, arm, tb, s_prev, lo, hi, g_lo, g_hi, torque, x0)
        note_peak(row, t_peak, f_peak, _PEAK_FIELDS)
        shift_contact_samples(row, t, fy, _PEAK_FIELDS)
        return
    note_contact_sample(row, t, fy, _PEAK_FIELDS)


@kernel
def _substep(m, d, row, torque, h):
    """One step of length h, split into pieces no longer than ``stable_step``, with every
    touchdown and lift-off located inside it."""
    t = row[Field.T]
    s = (row[Field.PHI1], row[Field.DPHI1], row[Field.PHI2], row[Field.DPHI2])
    contact = in_contact(row)
    x0 = row[Field.X0]
    arm = arm_of(row)
    remaining = h
    switches = 0
    sampled = np.nan  # time of the last contact sample taken inside the loop
    for _ in range(_MAX_PIECES):
        if remaining <= 0.0:
            break
        piece = min(remaining, stable_step(m, d, t, s, contact, row[Field.LAM]))
        s_end = rk4_step(m, d, arm, t, s, piece, torque, contact, x0)
        # Kinks inside the piece (a ground that cannot pull letting go, the arm entering,
        # leaving or turning round in an end stop): end the piece there, so that RK4 keeps its
        # order. Before the touchdown search: a crossing located by one RK4 step through a kink
        # is not located (an arm entering its stiff stop at 21 rad/s moved a touchdown by 2.5 ms).
        kink = piece
        for kind in range(1, 5):
            if kind == 1 and (not contact or m.ground.adhesive):
                continue
            if kind > 1 and d.prescribed:
                continue
            g_lo = _gap(m, d, arm, t, s, x0, kind)
            g_hi = _gap(m, d, arm, t + piece, s_end, x0, kind)
            if (g_lo < 0.0) != (g_hi < 0.0):
                tau = _locate(m, d, arm, t, s, piece, torque, contact, x0, g_lo, g_hi, kind)
                kink = min(kink, tau)
        if kink < piece:
            piece = kink
            s_end = rk4_step(m, d, arm, t, s, piece, torque, contact, x0)
        y_end = _hand_y(m, s_end)
        if switches >= _MAX_SWITCHES or not _crossed(contact, y_end):
            # No crossing (or chattering beyond _MAX_SWITCHES: finish in the last mode).
            t_prev, s_prev = t, s
            t, s = t + piece, s_end
            remaining -= piece
            if contact:
                _contact_sample(m, d, row, arm, t_prev, s_prev, t, s, torque, x0)
                sampled = t
            continue
        tau = _locate(m, d, arm, t, s, piece, torque, contact, x0, _hand_y(m, s), y_end)
        s = rk4_step(m, d, arm, t, s, tau, torque, contact, x0)
        t += tau
        remaining -= tau
        switches += 1
        contact = not contact
        if contact:
            if not d.prescribed:
                # Torque drive: the hand is planted where it lands (see the README).
                x0 = hand_position(m.body, s[0], s[2])[0]
            if np.isnan(row[Field.TOUCHDOWN_TIME]):
                row[Field.TOUCHDOWN_TIME] = t
            _, _, _, fy, _, _, _, _ = evaluate(
                m, d, arm, t, s[0], s[1], s[2], s[3], torque, contact, x0
            )
            start_contact_samples(row, t, fy, _PEAK_FIELDS)
        elif np.isnan(row[Field.LIFTOFF_TIME]):
            row[Field.LIFTOFF_TIME] = t
        row[Field.N_EVENTS] += 1.0
        row[Field.EVENT_T] = t
        row[Field.EVENT_PHI1], row[Field.EVENT_DPHI1] = s[0], s[1]
        row[Field.EVENT_PHI2], row[Field.EVENT_DPHI2] = s[2], s[3]
        row[Field.EVENT_CONTACT] = as_flag(contact)
    row[Field.T] = t
    row[Field.PHI1], row[Field.DPHI1], row[Field.PHI2], row[Field.DPHI2] = s
    row[Field.CONTACT] = as_flag(contact)
    row[Field.X0] = x0
    if contact and sampled != t:
        note_contact_sample(row, t, _force_y(m, d, arm, t, s, x0), _PEAK_FIELDS)
    if remaining > 0.0 or not (
        np.isfinite(s[0]) and np.isfinite(s[1]) and np.isfinite(s[2]) and np.isfinite(s[3])
    ):
        row[Field.STATUS] = STATUS_NONFINITE


@kernel
def _force_y(m, d, arm, t, s, x0):
    """N, F_y in contact: only the hand's kinematics, none of the accelerations."""
    phi2, dphi2, _ = _arm(d, arm, t, s[2], s[3])
    x, y = hand_position(m.body, s[0], phi2)
    dx, dy = hand_velocity(m.body, s[0], s[1], phi2, dphi2)
    return ground_force(m.ground, x, y, dx, dy, x0, True)[1]


@kernel
def _store_loads(m, d, row, torque):
    ddphi1, ddphi2, fx, fy, m2z, stop, _, _ = evaluate(
        m, d, arm_of(row), row[Field.T], row[Field.PHI1], row[Field.DPHI1], row[Field.PHI2],
        row[Field.DPHI2], torque, in_contact(row), row[Field.X0],
    )  # fmt: skip
    row[Field.DDPHI1], row[Field.DDPHI2] = ddphi1, ddphi2
    row[Field.FX], row[Field.FY] = fx, fy
    row[Field.M2Z], row[Field.STOP_TORQUE] = m2z, stop


@kernel
def refresh_loads(body: Body, d: Drive, row: np.ndarray, torque: float) -> None:
    """Fill the load fields (forces, torques, accelerations) of a row for its current state."""
    _store_loads(model_of(body, row), d, row, torque)


@kernel
def advance(body: Body, d: Drive, row: np.ndarray, torque: float, h: float, n_sub: int) -> int:
    """Advance one row by n_sub steps of length h under a constant shoulder torque (N m).

    ``body`` is a ``Body`` record; the ground and the equations are the row's. Returns the row's
    status; a non-finite state stops the integration at once.
    """
    m = model_of(body, row)
    if not d.prescribed and torque != row[Field.M2Z] and in_contact(row):
        # A new torque puts a kink into F_y(t): no parabola of the peak refinement may span it.
        start_contact_samples(row, row[Field.T], row[Field.FY], _PEAK_FIELDS)
    for _ in range(n_sub):
        _substep(m, d, row, torque, h)
        if not is_finite_state(row):
            break
    _store_loads(m, d, row, torque)
    return int(row[Field.STATUS])


@parallel_kernel
def advance_batch(
    body: Body, d: Drive, rows: np.ndarray, torques: np.ndarray, h: float, n_sub: int
) -> None:
    """``advance`` for every row of a 2-D state array, in parallel over rows."""
    for i in prange(rows.shape[0]):
        advance(body, d, rows[i], torques[i], h, n_sub)
