"""Fixed-step RK4 with touchdown and lift-off located inside the step.

This is the integrator both ``fallenv.simulate`` and the environment step with. The contact force
(22)-(24) switches on when the hand crosses y = 0; inside a step the contact mode is held fixed,
so the right-hand side is smooth, and a crossing found at the end of a step is located by
re-integrating the step to the crossing (Illinois regula falsi, to 1e-10 s), switching the mode,
and finishing the step. The hand force is evaluated at the touchdown instant itself, where the
damping term makes F_y jump to its maximum, and the running peak of F_y is refined between
samples by the parabola through the last three samples, so a peak inside a step is not
under-reported either.

A simulation's whole state is one float64 row (layout below), so a batch of environments is a
2-D array stepped row by row in compiled code: the single and batched environments run exactly
the same arithmetic.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from fallenv._jit import kernel, parallel_kernel, prange
from fallenv.arm_profile import exponential_profile
from fallenv.contact import ground_force
from fallenv.dynamics import prescribed_drive, torque_drive
from fallenv.kinematics import hand_position, hand_velocity
from fallenv.parameters import Model
from fallenv.shoulder import limit_torque

# Layout of a state row. Scenario parameters live in the row so a batch can mix scenarios.
T, PHI1, DPHI1, PHI2, DPHI2 = 0, 1, 2, 3, 4
CONTACT = 5  # 1.0 while the hand is in contact (y < 0), else 0.0
X0 = 6  # m, anchor of the horizontal spring (22)
KX, KY, BX, BY = 7, 8, 9, 10  # ground parameters of this scenario
PHI0, LAM = 11, 12  # prescribed arm (20); unused by the torque drive
TOUCHDOWN_TIME = 13  # s, first touchdown, NaN before
LIFTOFF_TIME = 14  # s, first lift-off after it, NaN before
PEAK_FY, PEAK_TIME = 15, 16  # N and s, supremum of F_y so far and when
FX, FY = 17, 18  # N, ground force at the row's time
MUSCLE_TORQUE = 19  # N m, commanded (torque drive) or required by (21) (prescribed drive)
STOP_TORQUE = 20  # N m, passive end-stop torque of the shoulder (torque drive)
DDPHI1, DDPHI2 = 21, 22  # rad/s^2 at the row's time
N_EVENTS = 23  # number of touchdowns and lift-offs so far
EVENT_T, EVENT_PHI1, EVENT_DPHI1, EVENT_PHI2, EVENT_DPHI2, EVENT_CONTACT = 24, 25, 26, 27, 28, 29
SAMPLE_A_T, SAMPLE_A_FY, SAMPLE_B_T, SAMPLE_B_FY = 30, 31, 32, 33  # F_y samples in this contact
STATUS = 34  # 0 ok, 1 the state became non-finite
ROW_SIZE = 35

STATUS_OK = 0
STATUS_NONFINITE = 1

_LOCATE_TOL = 1e-10  # s, width of the final bracket around a touchdown or lift-off
_MAX_SWITCHES = 4  # contact-mode changes handled inside one substep


class Drive(NamedTuple):
    """How the shoulder moves: prescribed by (20), or free under a shoulder torque."""

    prescribed: bool
    phi2_min: float  # rad, end stops of the torque drive
    phi2_max: float
    stop_stiffness: float  # N m/rad
    stop_damping: float  # N m s/rad


@kernel
def _scenario_model(base: Model, row) -> Model:
    return Model(
        base.a1, base.a2, base.l1, base.l2, base.m1, base.m2, base.I1, base.I2,
        base.c1, base.c2, base.g, row[KX], row[KY], row[BX], row[BY],
        base.adhesive, base.consistent,
    )  # fmt: skip


@kernel
def _arm(d: Drive, row, t, phi2, dphi2):
    """(phi2, phi2', phi2'') for the prescribed drive; the state's own values otherwise."""
    if d.prescribed:
        return exponential_profile(row[PHI0], row[LAM], t)
    return phi2, dphi2, 0.0


@kernel
def evaluate(m: Model, d: Drive, row, t, phi1, dphi1, phi2, dphi2, torque, contact, x0):
    """All loads and accelerations at one instant.

    Returns (phi1'', phi2'', F_x, F_y, muscle torque, end-stop torque, phi2, phi2').
    """
    phi2, dphi2, ddphi2 = _arm(d, row, t, phi2, dphi2)
    x, y = hand_position(m, phi1, phi2)
    dx, dy = hand_velocity(m, phi1, dphi1, phi2, dphi2)
    fx, fy = ground_force(m, x, y, dx, dy, x0, contact)
    if d.prescribed:
        ddphi1, muscle = prescribed_drive(m, phi1, dphi1, phi2, dphi2, ddphi2, fx, fy)
        stop = 0.0
    else:
        stop = limit_torque(phi2, dphi2, d.phi2_min, d.phi2_max, d.stop_stiffness, d.stop_damping)
        muscle = torque
        ddphi1, ddphi2 = torque_drive(m, phi1, dphi1, phi2, dphi2, muscle + stop, fx, fy)
    return ddphi1, ddphi2, fx, fy, muscle, stop, phi2, dphi2


@kernel
def _rates(m, d, row, t, phi1, dphi1, phi2, dphi2, torque, contact, x0):
    ddphi1, ddphi2, _, _, _, _, phi2, dphi2 = evaluate(
        m, d, row, t, phi1, dphi1, phi2, dphi2, torque, contact, x0
    )
    return dphi1, ddphi1, dphi2, ddphi2


@kernel
def rk4_step(m, d, row, t, s, h, torque, contact, x0):
    """One classical RK4 step of length h from state s = (phi1, phi1', phi2, phi2')."""
    p1, v1, p2, v2 = s
    k1 = _rates(m, d, row, t, p1, v1, p2, v2, torque, contact, x0)
    hh = 0.5 * h
    k2 = _rates(
        m, d, row, t + hh, p1 + hh * k1[0], v1 + hh * k1[1], p2 + hh * k1[2], v2 + hh * k1[3],
        torque, contact, x0,
    )  # fmt: skip
    k3 = _rates(
        m, d, row, t + hh, p1 + hh * k2[0], v1 + hh * k2[1], p2 + hh * k2[2], v2 + hh * k2[3],
        torque, contact, x0,
    )  # fmt: skip
    k4 = _rates(
        m, d, row, t + h, p1 + h * k3[0], v1 + h * k3[1], p2 + h * k3[2], v2 + h * k3[3],
        torque, contact, x0,
    )  # fmt: skip
    w = h / 6.0
    p1 = p1 + w * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
    v1 = v1 + w * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
    p2 = p2 + w * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
    v2 = v2 + w * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
    if d.prescribed:
        # The arm's angle is known exactly; do not let quadrature error creep into it.
        p2, v2, _ = exponential_profile(row[PHI0], row[LAM], t + h)
    return p1, v1, p2, v2


@kernel
def _hand_y(m, s):
    return hand_position(m, s[0], s[2])[1]


@kernel
def _crossed(contact, y):
    """Whether the contact mode must change: 1(-y) of (24) is 1 exactly when y < 0."""
    return (y < 0.0) != contact


@kernel
def _locate(m, d, row, t, s, h, torque, contact, x0, y_lo, y_hi):
    """Time tau in (0, h] just past the crossing of y = 0 inside the step (Illinois method).

    Returns the far end of a bracket narrower than _LOCATE_TOL, so the state there is strictly on
    the new side of the ground and the switched mode is consistent with (24).
    """
    lo, hi = 0.0, h
    side = 0
    for _ in range(100):
        if hi - lo < _LOCATE_TOL:
            break
        tau = hi - y_hi * (hi - lo) / (y_hi - y_lo)
        if not (lo < tau < hi):
            tau = 0.5 * (lo + hi)
        y = _hand_y(m, rk4_step(m, d, row, t, s, tau, torque, contact, x0))
        if _crossed(contact, y):
            hi, y_hi = tau, y
            if side == -1:
                y_lo *= 0.5
            side = -1
        else:
            lo, y_lo = tau, y
            if side == 1:
                y_hi *= 0.5
            side = 1
    return hi


@kernel
def _note_peak(row, t, fy):
    if fy > row[PEAK_FY]:
        row[PEAK_FY] = fy
        row[PEAK_TIME] = t


@kernel
def _note_contact_sample(row, t, fy):
    """Track F_y samples of the current contact phase; refine an interior maximum by a parabola."""
    ta, fa, tb, fb = row[SAMPLE_A_T], row[SAMPLE_A_FY], row[SAMPLE_B_T], row[SAMPLE_B_FY]
    if not np.isnan(tb) and fb >= fa and fb >= fy and t > tb > ta:
        # Vertex of the parabola through (ta, fa), (tb, fb), (t, fy).
        d1 = (fb - fa) / (tb - ta)
        d2 = (fy - fb) / (t - tb)
        curv = (d2 - d1) / (t - ta)
        if curv < 0.0:
            tv = 0.5 * (ta + tb) - d1 / (2.0 * curv)
            if ta <= tv <= t:
                fv = fb + (tv - tb) * (d1 + curv * (tv - ta))
                _note_peak(row, tv, fv)
    row[SAMPLE_A_T], row[SAMPLE_A_FY] = tb, fb
    row[SAMPLE_B_T], row[SAMPLE_B_FY] = t, fy
    _note_peak(row, t, fy)


@kernel
def _start_contact_samples(row, t, fy):
    row[SAMPLE_A_T] = np.nan
    row[SAMPLE_A_FY] = np.nan
    row[SAMPLE_B_T] = t
    row[SAMPLE_B_FY] = fy
    _note_peak(row, t, fy)


@kernel
def _substep(m, d, row, torque, h):
    t = row[T]
    s = (row[PHI1], row[DPHI1], row[PHI2], row[DPHI2])
    contact = row[CONTACT] > 0.5
    x0 = row[X0]
    remaining = h
    for _ in range(_MAX_SWITCHES):
        s_end = rk4_step(m, d, row, t, s, remaining, torque, contact, x0)
        y_end = _hand_y(m, s_end)
        if not _crossed(contact, y_end):
            t, s = t + remaining, s_end
            remaining = 0.0
            break
        tau = _locate(m, d, row, t, s, remaining, torque, contact, x0, _hand_y(m, s), y_end)
        s = rk4_step(m, d, row, t, s, tau, torque, contact, x0)
        t += tau
        remaining -= tau
        contact = not contact
        if contact:
            if not d.prescribed:
                # Torque drive: the hand is planted where it lands (see the README).
                x0 = hand_position(m, s[0], s[2])[0]
            if np.isnan(row[TOUCHDOWN_TIME]):
                row[TOUCHDOWN_TIME] = t
            _, _, _, fy, _, _, _, _ = evaluate(
                m, d, row, t, s[0], s[1], s[2], s[3], torque, contact, x0
            )
            _start_contact_samples(row, t, fy)
        elif np.isnan(row[LIFTOFF_TIME]):
            row[LIFTOFF_TIME] = t
        row[N_EVENTS] += 1.0
        row[EVENT_T] = t
        row[EVENT_PHI1], row[EVENT_DPHI1], row[EVENT_PHI2], row[EVENT_DPHI2] = s
        row[EVENT_CONTACT] = 1.0 if contact else 0.0
        if remaining <= 0.0:
            break
    if remaining > 0.0:
        # More switches than _MAX_SWITCHES in one substep (chattering): finish in the last mode.
        s = rk4_step(m, d, row, t, s, remaining, torque, contact, x0)
        t += remaining
    row[T] = t
    row[PHI1], row[DPHI1], row[PHI2], row[DPHI2] = s
    row[CONTACT] = 1.0 if contact else 0.0
    row[X0] = x0
    if contact:
        _note_contact_sample(row, t, _force_y(m, d, row, t, s, x0))
    if not (np.isfinite(s[0]) and np.isfinite(s[1]) and np.isfinite(s[2]) and np.isfinite(s[3])):
        row[STATUS] = STATUS_NONFINITE


@kernel
def _force_y(m, d, row, t, s, x0):
    """N, F_y in contact: only the hand's kinematics, none of the accelerations."""
    phi2, dphi2, _ = _arm(d, row, t, s[2], s[3])
    x, y = hand_position(m, s[0], phi2)
    dx, dy = hand_velocity(m, s[0], s[1], phi2, dphi2)
    return ground_force(m, x, y, dx, dy, x0, True)[1]


@kernel
def _store_loads(m, d, row, torque):
    ddphi1, ddphi2, fx, fy, muscle, stop, phi2, dphi2 = evaluate(
        m, d, row, row[T], row[PHI1], row[DPHI1], row[PHI2], row[DPHI2], torque,
        row[CONTACT] > 0.5, row[X0],
    )  # fmt: skip
    row[DDPHI1], row[DDPHI2] = ddphi1, ddphi2
    row[FX], row[FY] = fx, fy
    row[MUSCLE_TORQUE], row[STOP_TORQUE] = muscle, stop


@kernel
def refresh_loads(base: Model, d: Drive, row, torque: float) -> None:
    """Fill the load fields (forces, torques, accelerations) of a row for its current state."""
    _store_loads(_scenario_model(base, row), d, row, torque)


@kernel
def advance(base: Model, d: Drive, row, torque: float, h: float, n_sub: int) -> int:
    """Advance one row by n_sub steps of length h under a constant shoulder torque (N m).

    Returns the row's status; a non-finite state stops the integration at once.
    """
    m = _scenario_model(base, row)
    for _ in range(n_sub):
        _substep(m, d, row, torque, h)
        if row[STATUS] != STATUS_OK:
            break
    _store_loads(m, d, row, torque)
    return int(row[STATUS])


@parallel_kernel
def advance_batch(base: Model, d: Drive, rows, torques, h: float, n_sub: int) -> None:
    """``advance`` for every row of a 2-D state array, in parallel over rows."""
    for i in prange(rows.shape[0]):
        advance(base, d, rows[i], torques[i], h, n_sub)


def new_row(
    *,
    phi1: float,
    dphi1: float,
    phi2: float,
    dphi2: float,
    kx: float,
    ky: float,
    bx: float,
    by: float,
    phi0: float = 0.0,
    lam: float = 0.0,
    x0: float = 0.0,
) -> np.ndarray:
    """A fresh state row at t = 0, hand off the ground, no peak yet."""
    row = np.zeros(ROW_SIZE)
    row[[PHI1, DPHI1, PHI2, DPHI2]] = phi1, dphi1, phi2, dphi2
    row[[KX, KY, BX, BY, PHI0, LAM, X0]] = kx, ky, bx, by, phi0, lam, x0
    row[[TOUCHDOWN_TIME, LIFTOFF_TIME, PEAK_TIME, EVENT_T]] = np.nan
    row[[SAMPLE_A_T, SAMPLE_A_FY, SAMPLE_B_T, SAMPLE_B_FY]] = np.nan
    return row
