"""``fallenv.simulate``: one baseline-mode fall, as in the paper's figures, with its loads."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fallenv import integrator as ix
from fallenv.dynamics import joint_forces
from fallenv.kinematics import hand_position
from fallenv.parameters import BodyParameters
from fallenv.scenario import Scenario, initial_row, prescribed_drive_spec
from fallenv.validation import check_positive

DEFAULT_DT = 1e-3
"""s, the fixed RK4 step; the environment's default physics substep too."""


@dataclass(frozen=True)
class Trajectory:
    """Time histories of one fall (SI units; forces are on both hands together).

    Samples are every ``dt`` plus two at each touchdown and lift-off (one either side of the
    switch, at the same time), so the jump of F_y at touchdown shows in the arrays.
    """

    scenario: Scenario
    t: np.ndarray
    phi1: np.ndarray
    dphi1: np.ndarray
    phi2: np.ndarray
    dphi2: np.ndarray
    force_x: np.ndarray
    force_y: np.ndarray
    shoulder_torque: np.ndarray
    """N m, M2z that (21) requires."""
    joint_force_p: np.ndarray
    """N, (n, 2): shoulder joint force P (16)-(17)."""
    joint_force_r: np.ndarray
    """N, (n, 2): feet reaction R (18)-(19)."""
    hand: np.ndarray
    """m, (n, 2): hand position (4)."""
    contact: np.ndarray
    peak_force_y: float
    """N, both hands: supremum of F_y over the run, the touchdown instant included."""
    peak_time: float
    touchdown_time: float
    """s, first touchdown (NaN if the hand never lands)."""
    liftoff_time: float

    @property
    def peak_force_y_per_hand(self) -> float:
        """N, the paper's figures speak of the single hand: half the model's force."""
        return self.peak_force_y / 2.0

    @property
    def peak_body_weights(self) -> float:
        """Peak F_y (both hands) in body weights (m1 + m2) g."""
        return self.peak_force_y / self.scenario.body.weight


def simulate(
    arm_angle_deg: float = 13.5,
    v0: float = 0.0,
    lam: float = 4.0,
    ground_stiffness: float = 16000.0,
    ground_damping: float = 1000.0,
    dynamics: str = "paper",
    t_max: float = 3.0,
    phi0: float | None = None,
    *,
    dt: float = DEFAULT_DT,
    body: BodyParameters | None = None,
    adhesive: bool = True,
) -> Trajectory:
    """Simulate the paper's model with the prescribed arm (20) from (25)-(26) to ``t_max``.

    ``arm_angle_deg`` is the figures' phi_Arm (see the README for the mapping); ``phi0`` (rad),
    when given, is used instead. k_x = k_y = ``ground_stiffness``, b_x = b_y = ``ground_damping``.
    """
    scenario = Scenario.from_arguments(
        arm_angle_deg=None if phi0 is not None else arm_angle_deg,
        phi0=phi0,
        v0=v0,
        lam=lam,
        ground_stiffness=ground_stiffness,
        ground_damping=ground_damping,
        dynamics=dynamics,
        body=body,
        adhesive=adhesive,
    )
    return simulate_scenario(scenario, t_max=t_max, dt=dt)


def simulate_scenario(
    scenario: Scenario, *, t_max: float = 3.0, dt: float = DEFAULT_DT
) -> Trajectory:
    """``simulate`` for a ready ``Scenario``."""
    check_positive("t_max", t_max)
    check_positive("dt", dt)
    m = scenario.model
    drive = prescribed_drive_spec()
    row = initial_row(scenario, drive)
    n_steps = int(math.ceil(t_max / dt - 1e-9))
    samples = [_sample(row)]
    for _ in range(n_steps):
        events = row[ix.N_EVENTS]
        if ix.advance(m, drive, row, 0.0, dt, 1) != ix.STATUS_OK:
            raise FloatingPointError(f"the simulation became non-finite at t = {row[ix.T]:.6f} s")
        if row[ix.N_EVENTS] != events:
            samples.extend(_event_samples(m, drive, row))
        samples.append(_sample(row))
    return _trajectory(scenario, m, np.array(samples), row)


_STATE = [ix.T, ix.PHI1, ix.DPHI1, ix.PHI2, ix.DPHI2, ix.CONTACT, ix.X0]


def _sample(row: np.ndarray) -> np.ndarray:
    return row[_STATE].copy()


def _event_samples(m, drive, row) -> list[np.ndarray]:
    """The last event's state twice: in the old contact mode and in the new one."""
    ev = row[[ix.EVENT_T, ix.EVENT_PHI1, ix.EVENT_DPHI1, ix.EVENT_PHI2, ix.EVENT_DPHI2]]
    new = row[ix.EVENT_CONTACT]
    x0 = row[ix.X0]
    return [np.r_[ev, 1.0 - new, x0], np.r_[ev, new, x0]]


def _trajectory(scenario: Scenario, m, s: np.ndarray, row: np.ndarray) -> Trajectory:
    drive = prescribed_drive_spec()
    n = len(s)
    loads = np.empty((n, 4))
    p = np.empty((n, 2))
    r = np.empty((n, 2))
    hand = np.empty((n, 2))
    work = row.copy()
    for i, (t, phi1, dphi1, phi2, dphi2, contact, x0) in enumerate(s):
        ddphi1, ddphi2, fx, fy, muscle, _, phi2, dphi2 = ix.evaluate(
            m, drive, work, t, phi1, dphi1, phi2, dphi2, 0.0, contact > 0.5, x0
        )
        loads[i] = fx, fy, muscle, dphi2
        px, py, rx, ry = joint_forces(m, phi1, dphi1, ddphi1, phi2, dphi2, ddphi2, fx, fy)
        p[i], r[i] = (px, py), (rx, ry)
        hand[i] = hand_position(m, phi1, phi2)
    return Trajectory(
        scenario=scenario,
        t=s[:, 0],
        phi1=s[:, 1],
        dphi1=s[:, 2],
        phi2=s[:, 3],
        dphi2=loads[:, 3],
        force_x=loads[:, 0],
        force_y=loads[:, 1],
        shoulder_torque=loads[:, 2],
        joint_force_p=p,
        joint_force_r=r,
        hand=hand,
        contact=s[:, 5] > 0.5,
        peak_force_y=float(row[ix.PEAK_FY]),
        peak_time=float(row[ix.PEAK_TIME]),
        touchdown_time=float(row[ix.TOUCHDOWN_TIME]),
        liftoff_time=float(row[ix.LIFTOFF_TIME]),
    )
