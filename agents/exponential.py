"""``exponential``: the paper's arm profile (20) realised as a shoulder torque in action mode
(in ForwardFallElbow-v0: by the shoulder's muscles, the elbow held straight,
``agents.strategies.ElbowExponential``).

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
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import PAPER_IDS
from agents.strategies import ELBOW_IDS, ElbowExponential, excitation_error
from fallenv.envs import ForwardFallEnv
from fallenv.envs.elbow import ForwardFallElbowEnv
from fallenv.physics.paper.arm_profile import exponential_profile, phi0_from_arm_angle
from fallenv.physics.paper.dynamics import prescribed_drive
from fallenv.physics.paper.shoulder import stop_torque
from fallenv.physics.paper.state import PhysicalState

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

    envs = PAPER_IDS + ELBOW_IDS

    @staticmethod
    def accepts(config: Any) -> str | None:
        """Why the profile cannot be played in ``config`` (None: it can): in the elbow model
        it needs the four excitations."""
        return excitation_error(config) if hasattr(config, "actuation") else None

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
        self.arm_angle_deg, self.phi0_given = float(arm_angle_deg), phi0
        self.lam = float(lam)
        self.kp = float(kp)
        self.kd = float(kd)
        self.name = name
        self._env: ForwardFallEnv | None = None
        self._elbow: ElbowExponential | None = None

    def reset(self, env: ForwardFallEnv) -> None:
        """Read the scenario's model and the torque limit of the episode ``env`` just began."""
        self._env = env
        if isinstance(env, ForwardFallElbowEnv):
            self._elbow = ElbowExponential(self.arm_angle_deg, self.phi0_given, self.lam)
            self._elbow.reset(env)
            return
        self._elbow = None
        self._m = env.scenario.model
        self._drive = env.config.drive()
        self._max_torque = env.config.max_torque

    def reference(self, t: float) -> tuple[float, float, float]:
        """(phi2 in rad, phi2' in rad/s, phi2'' in rad/s^2) of (20) at time t."""
        return exponential_profile(self.phi0, self.lam, t)

    def torque(self, state: PhysicalState) -> float:
        """N m, the commanded shoulder torque at ``state`` (before clipping)."""
        phi1, dphi1, phi2, dphi2 = state.phi1, state.dphi1, state.phi2, state.dphi2
        ref, dref, ddref = self.reference(state.t)
        dd_cmd = ddref + self.kp * (ref - phi2) + self.kd * (dref - dphi2)
        _, m2z = prescribed_drive(
            self._m, phi1, dphi1, phi2, dphi2, dd_cmd, state.force_x, state.force_y
        )
        d = self._drive
        stop = stop_torque(phi2, dphi2, d.phi2_min, d.phi2_max, d.stop_stiffness, d.stop_damping)
        return float(m2z - stop)

    def act(self, obs: np.ndarray) -> np.ndarray:
        if self._env is None:
            raise RuntimeError("call reset(env) after env.reset() before act()")
        if self._elbow is not None:
            return self._elbow.act(self._env.row)
        a = self.torque(self._env.state) / self._max_torque
        if not math.isfinite(a):
            a = 0.0
        return np.array([min(max(a, -1.0), 1.0)], dtype=np.float32)


def tuned(path: str | Path | None = None, **kwargs: Any) -> ExponentialPolicy:
    """``exponential_tuned``: phi0 and lam from ``configs/exponential_tuned.yaml`` (written by
    ``train/tune_exponential.py``), or from ``path``."""
    params = tuned_parameters(TUNED_FILE if path is None else path)
    return ExponentialPolicy(**{**params, **kwargs, "name": "exponential_tuned"})


tuned.envs = PAPER_IDS


TUNED_FILE = Path(__file__).resolve().parent.parent / "configs" / "exponential_tuned.yaml"
"""Where ``train/tune_exponential.py`` stores the tuned phi0 and lam."""


def tuned_parameters(path: str | Path = TUNED_FILE) -> dict[str, float]:
    """{"phi0": rad, "lam": 1/s} of ``exponential_tuned``."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: run train/tune_exponential.py first")
    with open(path) as f:
        data = yaml.safe_load(f)
    try:
        return {"phi0": float(data["phi0"]), "lam": float(data["lam"])}
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{path} must hold numbers phi0 (rad) and lam (1/s): {e}") from e
