"""``exponential``: the paper's arm profile (20) realised as a shoulder torque in action mode.

The reference is phi2(t) = phi0 (1 - exp(-lam t)). Each control step the torque is computed by
inverse dynamics: the shoulder torque M2z that (14)-(15) require (``prescribed_drive``, the
substitution of (21)) for the arm acceleration

    phi2''_cmd = phi2''_ref + kp (phi2_ref - phi2) + kd (phi2'_ref - phi2')

at the current state and ground force, minus the passive end-stop torque, clipped to
``max_torque``. The PD term corrects the error that holding the torque over a control period
leaves, and the start: in action mode the arms start at rest while (20) has phi2'(0) = phi0 lam.
"""

from __future__ import annotations

import math

import numpy as np

from fallenv import integrator as ix
from fallenv.arm_profile import exponential_profile, phi0_from_arm_angle
from fallenv.dynamics import prescribed_drive
from fallenv.env import ForwardFallEnv
from fallenv.shoulder import limit_torque

PAPER_ARM_ANGLE_DEG = 13.5
"""deg, phi_Arm of the paper's figures."""
PAPER_LAM = 4.0
"""1/s, lambda of the paper's figures."""


class ExponentialPolicy:
    """Track (20) with computed-torque control.

    Args:
        arm_angle_deg: phi_Arm in degrees (the figures' parameter); ignored if ``phi0`` is given.
        phi0: rad, final shoulder angle of (20).
        lam: 1/s, speed of (20).
        kp: 1/s^2, proportional gain on the tracking error (natural frequency 40 rad/s).
        kd: 1/s, derivative gain (critically damped with ``kp``).
        name: the policy's name in tables.
    """

    def __init__(
        self,
        arm_angle_deg: float = PAPER_ARM_ANGLE_DEG,
        phi0: float | None = None,
        lam: float = PAPER_LAM,
        kp: float = 1600.0,
        kd: float = 80.0,
        name: str = "exponential",
    ) -> None:
        self.phi0 = float(phi0) if phi0 is not None else phi0_from_arm_angle(arm_angle_deg)
        self.lam = float(lam)
        self.kp = float(kp)
        self.kd = float(kd)
        self.name = name
        self._env: ForwardFallEnv | None = None

    def reset(self, env: ForwardFallEnv) -> None:
        self._env = env
        self._m = env.scenario.model
        self._drive = env.config.drive()
        self._max_torque = env.config.max_torque

    def reference(self, t: float) -> tuple[float, float, float]:
        """(phi2 in rad, phi2' in rad/s, phi2'' in rad/s^2) of (20) at time t."""
        return exponential_profile(self.phi0, self.lam, t)

    def torque(self, row: np.ndarray) -> float:
        """N m, the commanded shoulder torque at the state ``row`` (before clipping)."""
        phi1, dphi1 = row[ix.PHI1], row[ix.DPHI1]
        phi2, dphi2 = row[ix.PHI2], row[ix.DPHI2]
        ref, dref, ddref = self.reference(row[ix.T])
        dd_cmd = ddref + self.kp * (ref - phi2) + self.kd * (dref - dphi2)
        _, m2z = prescribed_drive(self._m, phi1, dphi1, phi2, dphi2, dd_cmd, row[ix.FX], row[ix.FY])
        d = self._drive
        stop = limit_torque(phi2, dphi2, d.phi2_min, d.phi2_max, d.stop_stiffness, d.stop_damping)
        return float(m2z - stop)

    def act(self, obs: np.ndarray) -> np.ndarray:
        if self._env is None:
            raise RuntimeError("call reset(env) after env.reset() before act()")
        a = self.torque(self._env._row) / self._max_torque
        if not math.isfinite(a):
            a = 0.0
        return np.array([min(max(a, -1.0), 1.0)], dtype=np.float32)
