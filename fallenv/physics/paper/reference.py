"""A tight-tolerance adaptive reference: scipy ``solve_ivp`` with events.

Independent of the fixed-step integrator's event handling and peak tracking: the contact mode is
switched at terminal events y = 0, the peak of F_y is taken at touchdown instants, at the
events dF_y/dt = 0 inside contact phases and at the end. Uses the same equations of motion
(``evaluate``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from fallenv.core.rows import as_flag
from fallenv.physics.paper.integrator import Drive, arm_of, evaluate
from fallenv.physics.paper.kinematics import hand_acceleration, hand_position, hand_velocity
from fallenv.physics.paper.scenario import Scenario, initial_row, prescribed_drive_spec
from fallenv.physics.paper.state import Field, PhysicalState, in_contact, physical_state


@dataclass(frozen=True)
class ReferenceResult:
    peak_force_y: float
    peak_time: float
    touchdown_time: float
    events: list[tuple[float, bool]]
    """(time, contact after) of every touchdown and lift-off."""
    final_state: np.ndarray
    """(phi1, phi1', phi2, phi2') at ``t_max``."""
    end: PhysicalState
    """The state at ``t_max`` (time, angles, contact mode, anchor), to continue from."""


def reference(
    scenario: Scenario,
    *,
    t_max: float = 3.0,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    drive: Drive | None = None,
    torque: Callable[[float, np.ndarray], float] | None = None,
    start: PhysicalState | None = None,
    method: str = "DOP853",
) -> ReferenceResult:
    """Solve the scenario with DOP853 to ``rtol``; ``torque(t, s)`` (N m) for the torque drive.

    ``method`` is any of ``solve_ivp``'s: an implicit one ("Radau") for a stiff ground, where
    DOP853 would need a step of the order of the contact's time constant.

    Starts from ``start`` (time, angles, rates, contact mode and anchor; for instance an
    environment's ``state``, or the ``end`` of an earlier solve) when given, else from t = 0.
    """
    drive = drive or prescribed_drive_spec()
    m = scenario.model
    row = initial_row(scenario, drive)
    if start is not None:
        row[[Field.T, Field.PHI1, Field.DPHI1, Field.PHI2, Field.DPHI2, Field.X0]] = (
            start.t,
            start.phi1,
            start.dphi1,
            start.phi2,
            start.dphi2,
            start.x0,
        )
        row[Field.CONTACT] = as_flag(start.in_contact)
    torque = torque or (lambda t, s: 0.0)
    s = row[[Field.PHI1, Field.DPHI1, Field.PHI2, Field.DPHI2]].copy()
    t, contact, x0 = float(row[Field.T]), bool(in_contact(row)), float(row[Field.X0])
    arm = arm_of(row)
    peak, peak_t, touchdown = 0.0, math.nan, math.nan
    events: list[tuple[float, bool]] = []

    def full(t, s, contact, x0):
        ddphi1, ddphi2, fx, fy, _, _, phi2, dphi2 = evaluate(
            m, drive, arm, t, s[0], s[1], s[2], s[3], float(torque(t, s)), contact, x0
        )
        return ddphi1, ddphi2, fx, fy, phi2, dphi2

    while t < t_max:

        def rhs(t, s, contact=contact, x0=x0):
            ddphi1, ddphi2, _, _, _, dphi2 = full(t, s, contact, x0)
            return [s[1], ddphi1, dphi2, ddphi2]

        def hand_y(t, s, contact=contact, x0=x0):
            _, _, _, _, phi2, _ = full(t, s, contact, x0)
            y = hand_position(m.body, s[0], phi2)[1]
            # Leave a just-switched mode before looking for the next crossing.
            return y if y != 0.0 else (1e-300 if contact else -1e-300)

        hand_y.terminal = True
        hand_y.direction = 1.0 if contact else -1.0

        def dfy(t, s, contact=contact, x0=x0):
            ddphi1, ddphi2, _, _, phi2, dphi2 = full(t, s, contact, x0)
            dy = hand_velocity(m.body, s[0], s[1], phi2, dphi2)[1]
            ddy = hand_acceleration(m.body, s[0], s[1], ddphi1, phi2, dphi2, ddphi2)[1]
            return (-m.ground.ky * dy - m.ground.by * ddy) if contact else 1.0

        dfy.direction = -1.0
        sol = solve_ivp(
            rhs, (t, t_max), s, method=method, rtol=rtol, atol=atol, events=[hand_y, dfy]
        )
        for te, se in zip(sol.t_events[1], sol.y_events[1], strict=True):
            fy = full(te, se, contact, x0)[3]
            if fy > peak:
                peak, peak_t = fy, te
        if sol.status != 1:
            s = sol.y[:, -1]
            break
        t, s = float(sol.t_events[0][0]), sol.y_events[0][0].copy()
        contact = not contact
        events.append((t, contact))
        if contact:
            if math.isnan(touchdown):
                touchdown = t
            if not drive.prescribed:
                phi2 = s[2]
                x0 = hand_position(m.body, s[0], phi2)[0]
            fy = full(t, s, contact, x0)[3]
            if fy > peak:
                peak, peak_t = fy, t
    s = np.asarray(s)
    fy = full(t_max, s, contact, x0)[3]  # a force still rising at t_max peaks there
    if fy > peak:
        peak, peak_t = fy, t_max
    if drive.prescribed:
        s[2] = full(t_max, s, contact, x0)[4]
    end = row.copy()
    end[[Field.T, Field.PHI1, Field.DPHI1, Field.PHI2, Field.DPHI2]] = t_max, *s
    end[Field.CONTACT], end[Field.X0] = as_flag(contact), x0
    end[Field.PEAK_FY], end[Field.TOUCHDOWN_TIME] = peak, touchdown
    return ReferenceResult(peak, peak_t, touchdown, events, s, physical_state(end))
