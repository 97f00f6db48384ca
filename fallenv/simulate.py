"""``fallenv.simulate``: one baseline-mode fall, as in the paper's figures, with its loads."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fallenv.core.checks import check_bool, check_range
from fallenv.core.rk4 import MAX_DT
from fallenv.core.rows import STATUS_NONFINITE, STATUS_OK, flag
from fallenv.physics.paper.dynamics import joint_forces
from fallenv.physics.paper.integrator import DAMPING_LIMIT, advance, arm_of, evaluate
from fallenv.physics.paper.kinematics import hand_position
from fallenv.physics.paper.parameters import PAPER, BodyParameters
from fallenv.physics.paper.scenario import Scenario, initial_row, prescribed_drive_spec
from fallenv.physics.paper.state import Field

MAX_T = 60.0
"""s, the longest simulated time accepted."""

MAX_SAMPLES = 1_000_000
"""The most steps (samples) one ``simulate`` takes: t_max / dt beyond it is refused, not run for
minutes (dt = 1e-7 s over 3 s is 30 million)."""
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
    arm_angle_deg: float = PAPER.arm_angle_deg,
    v0: float = PAPER.v0,
    lam: float = PAPER.lam,
    ground_stiffness: float = PAPER.ground_stiffness,
    ground_damping: float = PAPER.ground_damping,
    dynamics: str = PAPER.dynamics,
    t_max: float = PAPER.t_max,
    phi0: float | None = None,
    *,
    dt: float = DEFAULT_DT,
    body: BodyParameters | None = None,
    adhesive: bool = True,
) -> Trajectory:
    """Simulate the paper's model with the prescribed arm (20) from (25)-(26) to ``t_max``.

    ``arm_angle_deg`` is the figures' phi_Arm (see the README for the mapping); ``phi0`` (rad),
    when given, is used instead. k_x = k_y = ``ground_stiffness``, b_x = b_y = ``ground_damping``.
    Every argument is checked as the environment checks it (a ValueError names it and its
    range); a state that becomes non-finite raises FloatingPointError.
    """
    check_bool("adhesive", adhesive)
    if body is not None and not isinstance(body, BodyParameters):
        raise ValueError(f"body must be a BodyParameters, got {body!r}")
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
    scenario: Scenario, *, t_max: float = PAPER.t_max, dt: float = DEFAULT_DT
) -> Trajectory:
    """``simulate`` for a ready ``Scenario``: samples every ``dt`` (s, at most ``MAX_DT``) up to
    ``t_max`` (s, at most ``MAX_T``), the last step shortened so that none lies past it."""
    t_max = check_range("t_max", t_max, 0.0, MAX_T, low_open=True)
    dt = check_range("dt", dt, 0.0, MAX_DT, low_open=True)
    if t_max / dt > MAX_SAMPLES:
        raise ValueError(
            f"dt must be >= t_max / {MAX_SAMPLES:,} = {t_max / MAX_SAMPLES:.3g} s (at most "
            f"{MAX_SAMPLES:,} samples), got {dt}"
        )
    m = scenario.model
    _check_joint_damping(m.body, dt)
    drive = prescribed_drive_spec()
    row = initial_row(scenario, drive)
    n_steps = int(math.ceil(t_max / dt - 1e-9))
    samples = [_sample(row)]
    for k in range(n_steps):
        events = row[Field.N_EVENTS]
        # The last step ends at t_max exactly, unless t_max is a whole number of steps.
        h = (
            dt
            if k < n_steps - 1 or t_max - row[Field.T] >= dt * (1 - 1e-9)
            else t_max - row[Field.T]
        )
        t = row[Field.T]
        try:
            status = advance(m.body, drive, row, 0.0, h, 1)
        except (ZeroDivisionError, OverflowError):  # plain Python (NUMBA_DISABLE_JIT=1)
            status = STATUS_NONFINITE
        if status != STATUS_OK:
            raise FloatingPointError(
                f"simulate: the state became non-finite or diverged in the step from "
                f"t = {t:.6f} s ({scenario})"
            )
        if row[Field.N_EVENTS] != events:
            samples.extend(_event_samples(row))
        samples.append(_sample(row))
    return _trajectory(scenario, m, np.array(samples), row)


def _check_joint_damping(body, dt: float) -> None:
    """Refuse a step the joints' viscous damping makes unstable: the integrator splits its steps
    for the ground and the end stops, not for c1 and c2, so dt c / I (I1, I2 the bodies' own
    inertias, lower bounds of their effective ones) must stay within ``DAMPING_LIMIT``."""
    for name, c, inertia in (("c1", body.c1, body.I1), ("c2", body.c2, body.I2)):
        if dt * c / inertia > DAMPING_LIMIT:
            raise ValueError(
                f"{name} = {c:g} N m s needs dt <= {DAMPING_LIMIT * inertia / c:.3g} s for a "
                f"stable step (dt {name} / I <= {DAMPING_LIMIT:g}), got dt = {dt}: lower {name} "
                "or dt"
            )


_STATE = [Field.T, Field.PHI1, Field.DPHI1, Field.PHI2, Field.DPHI2, Field.CONTACT, Field.X0]
_EVENT = [Field.EVENT_T, Field.EVENT_PHI1, Field.EVENT_DPHI1, Field.EVENT_PHI2, Field.EVENT_DPHI2]


def _sample(row: np.ndarray) -> np.ndarray:
    return row[_STATE].copy()


def _event_samples(row: np.ndarray) -> list[np.ndarray]:
    """The last event's state twice: in the old contact mode and in the new one."""
    ev = row[_EVENT]
    new = row[Field.EVENT_CONTACT]
    x0 = row[Field.X0]
    return [np.r_[ev, 1.0 - new, x0], np.r_[ev, new, x0]]


def _trajectory(scenario: Scenario, m, s: np.ndarray, row: np.ndarray) -> Trajectory:
    drive = prescribed_drive_spec()
    n = len(s)
    loads = np.empty((n, 4))
    p = np.empty((n, 2))
    r = np.empty((n, 2))
    hand = np.empty((n, 2))
    arm = arm_of(row)
    for i, (t, phi1, dphi1, phi2, dphi2, contact, x0) in enumerate(s):
        ddphi1, ddphi2, fx, fy, m2z, _, phi2, dphi2 = evaluate(
            m, drive, arm, t, phi1, dphi1, phi2, dphi2, 0.0, flag(contact), x0
        )
        loads[i] = fx, fy, m2z, dphi2
        px, py, rx, ry = joint_forces(m, phi1, dphi1, ddphi1, phi2, dphi2, ddphi2, fx, fy)
        p[i], r[i] = (px, py), (rx, ry)
        hand[i] = hand_position(m.body, phi1, phi2)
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
        contact=flag(s[:, 5]),
        peak_force_y=float(row[Field.PEAK_FY]),
        peak_time=float(row[Field.PEAK_TIME]),
        touchdown_time=float(row[Field.TOUCHDOWN_TIME]),
        liftoff_time=float(row[Field.LIFTOFF_TIME]),
    )
