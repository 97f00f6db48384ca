"""One fall scenario: the model, the drive and the initial state row, built from user arguments."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fallenv.arm_profile import resolve_phi0
from fallenv.contact import paper_anchor
from fallenv.initial import INITIAL_PHI1, initial_dphi1
from fallenv.integrator import Drive, new_row, refresh_loads
from fallenv.parameters import BodyParameters, GroundParameters, Model, model
from fallenv.shoulder import (
    LIMIT_DAMPING,
    LIMIT_STIFFNESS,
    RANGE_OF_MOTION_DEG,
    range_of_motion_rad,
)
from fallenv.validation import check_non_negative, check_range


@dataclass(frozen=True)
class Scenario:
    """A forward fall: initial speed, arm profile, ground and equations (SI units)."""

    v0: float = 0.0
    """m/s, walking speed at the stumble, (25)-(26)."""
    phi0: float = field(default_factory=lambda: resolve_phi0(13.5, None))
    """rad, final shoulder angle of (20)."""
    lam: float = 4.0
    """1/s, speed of raising the arms in (20)."""
    ground: GroundParameters = GroundParameters()
    body: BodyParameters = BodyParameters()
    dynamics: str = "paper"

    def __post_init__(self) -> None:
        check_non_negative("v0", self.v0)
        check_range("phi0", self.phi0, 0.0, math.pi, low_open=True, high_open=True)
        check_range("lam", self.lam, 0.0, math.inf, low_open=True, high_open=True)

    @classmethod
    def from_arguments(
        cls,
        *,
        arm_angle_deg: float | None = 13.5,
        phi0: float | None = None,
        v0: float = 0.0,
        lam: float = 4.0,
        ground_stiffness: float = 16000.0,
        ground_damping: float = 1000.0,
        dynamics: str = "paper",
        body: BodyParameters | None = None,
        adhesive: bool = True,
    ) -> Scenario:
        """The figures' arguments: phi_Arm (deg) or phi0 (rad), k = k_x = k_y, b = b_x = b_y."""
        body = body or BodyParameters()
        return cls(
            v0=v0,
            phi0=resolve_phi0(arm_angle_deg, phi0, body),
            lam=lam,
            ground=GroundParameters.isotropic(ground_stiffness, ground_damping, adhesive),
            body=body,
            dynamics=dynamics,
        )

    @property
    def model(self) -> Model:
        return model(self.body, self.ground, self.dynamics)

    @property
    def arm_angle_deg(self) -> float:
        from fallenv.arm_profile import arm_angle_from_phi0

        return arm_angle_from_phi0(self.phi0, self.body)


def prescribed_drive_spec() -> Drive:
    """The paper's drive: the arm follows (20); the end stops play no part."""
    return Drive(True, -math.inf, math.inf, 0.0, 0.0)


def torque_drive_spec(
    range_of_motion_deg: tuple[float, float] = RANGE_OF_MOTION_DEG,
    stop_stiffness: float = LIMIT_STIFFNESS,
    stop_damping: float = LIMIT_DAMPING,
) -> Drive:
    low, high = range_of_motion_deg
    check_range("range_of_motion_deg[0]", low, -180.0, 0.0)
    check_range("range_of_motion_deg[1]", high, 0.0, 180.0, low_open=True)
    lo, hi = range_of_motion_rad(low, high)
    return Drive(
        False,
        lo,
        hi,
        check_non_negative("stop_stiffness", stop_stiffness),
        check_non_negative("stop_damping", stop_damping),
    )


def initial_row(scenario: Scenario, drive: Drive, *, lean: float = 0.0) -> np.ndarray:
    """The state row at t = 0: phi1 = pi/2 - lean, phi1' from (26), arms along the body.

    In the prescribed drive phi2'(0) = phi0 lam, as (20) implies; in the torque drive the arm
    starts at rest.
    """
    g = scenario.ground
    return initial_state_row(
        scenario.model, scenario.body, drive, scenario.v0, scenario.phi0, scenario.lam,
        g.kx, g.ky, g.bx, g.by, lean,
    )  # fmt: skip


def initial_state_row(
    m: Model,
    body: BodyParameters,
    drive: Drive,
    v0: float,
    phi0: float,
    lam: float,
    kx: float,
    ky: float,
    bx: float,
    by: float,
    lean: float,
) -> np.ndarray:
    """``initial_row`` from plain numbers (the environments' reset path; no validation)."""
    row = new_row(
        phi1=INITIAL_PHI1 - lean,
        dphi1=initial_dphi1(v0, body),
        phi2=0.0,
        dphi2=phi0 * lam if drive.prescribed else 0.0,
        kx=kx,
        ky=ky,
        bx=bx,
        by=by,
        phi0=phi0,
        lam=lam,
        x0=paper_anchor(m, phi0),
    )
    refresh_loads(m, drive, row, 0.0)
    return row
