"""One fall scenario: the model, the drive and the initial state row, built from user arguments."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fallenv.core.checks import check_choice, check_non_negative, check_range
from fallenv.physics.paper.arm_profile import arm_angle_from_phi0, resolve_phi0
from fallenv.physics.paper.contact import paper_anchor
from fallenv.physics.paper.initial import INITIAL_PHI1, initial_dphi1
from fallenv.physics.paper.integrator import Drive, refresh_loads
from fallenv.physics.paper.parameters import (
    DYNAMICS,
    PAPER,
    BodyParameters,
    Ground,
    GroundParameters,
    Model,
    model,
)
from fallenv.physics.paper.shoulder import RANGE_OF_MOTION_DEG, STOP_DAMPING, STOP_STIFFNESS
from fallenv.physics.paper.state import ROW_SIZE, new_row

SCENARIO_LIMITS: dict[str, tuple[float, float, bool]] = {
    # name: (low, high, low_open); the same for fallenv.simulate and the environments.
    "arm_angle_deg": (0.0, 89.0, False),
    "phi0": (0.0, math.pi, True),
    "lam": (0.0, 100.0, True),
    "v0": (0.0, 5.0, False),
    "ground_stiffness": (0.0, 1e6, False),
    "ground_damping": (0.0, 1e5, False),
}
"""Accepted values of the scenario's parameters (SI units; deg for arm_angle_deg). Beyond them
the model means little and its results are not verified: v0 = 5 m/s (a run) already gives
phi1'(0) = -34 rad/s through (26); lam = 100 1/s raises the arms within 10 ms; k and b are 60
and 100 times the paper's ground. Every accepted setting agrees with the adaptive reference
(tests/test_stability.py)."""


def check_scenario_value(name: str, value: float) -> float:
    """``value`` as a float if it is an accepted ``name`` (``SCENARIO_LIMITS``), else an error."""
    low, high, low_open = SCENARIO_LIMITS[name]
    return check_range(name, value, low, high, low_open=low_open)


@dataclass(frozen=True)
class Scenario:
    """A forward fall: initial speed, arm profile, ground and equations (SI units).

    Defaults are the paper's figure scenario (``fallenv.physics.paper.parameters.PAPER``).
    """

    v0: float = PAPER.v0
    """m/s, walking speed at the stumble, (25)-(26)."""
    phi0: float = field(default_factory=lambda: resolve_phi0(PAPER.arm_angle_deg, None))
    """rad, final shoulder angle of (20)."""
    lam: float = PAPER.lam
    """1/s, speed of raising the arms in (20)."""
    ground: GroundParameters = GroundParameters()
    body: BodyParameters = BodyParameters()
    dynamics: str = PAPER.dynamics

    def __post_init__(self) -> None:
        for name in ("v0", "phi0", "lam"):
            check_scenario_value(name, getattr(self, name))
        check_range("phi0", self.phi0, 0.0, math.pi, low_open=True, high_open=True)
        check_choice("dynamics", self.dynamics, DYNAMICS)
        if not isinstance(self.ground, GroundParameters):
            raise ValueError(f"ground must be a GroundParameters, got {self.ground!r}")
        if not isinstance(self.body, BodyParameters):
            raise ValueError(f"body must be a BodyParameters, got {self.body!r}")

    @classmethod
    def from_arguments(
        cls,
        *,
        arm_angle_deg: float | None = PAPER.arm_angle_deg,
        phi0: float | None = None,
        v0: float = PAPER.v0,
        lam: float = PAPER.lam,
        ground_stiffness: float = PAPER.ground_stiffness,
        ground_damping: float = PAPER.ground_damping,
        dynamics: str = PAPER.dynamics,
        body: BodyParameters | None = None,
        adhesive: bool = True,
    ) -> Scenario:
        """The figures' arguments: phi_Arm (deg) or phi0 (rad), k = k_x = k_y, b = b_x = b_y."""
        body = body or BodyParameters()
        if arm_angle_deg is not None and phi0 is None:
            check_scenario_value("arm_angle_deg", arm_angle_deg)
        check_scenario_value("ground_stiffness", ground_stiffness)
        check_scenario_value("ground_damping", ground_damping)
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
        """The kernels' ``Model`` of this scenario."""
        return model(self.body, self.ground, self.dynamics)

    @property
    def arm_angle_deg(self) -> float:
        """deg, the figures' phi_Arm that ``phi0`` maps to."""
        return arm_angle_from_phi0(self.phi0, self.body)


def prescribed_drive_spec() -> Drive:
    """The paper's drive: the arm follows (20); the end stops play no part."""
    return Drive(True, -math.inf, math.inf, 0.0, 0.0)


def torque_drive_spec(
    range_of_motion_deg: tuple[float, float] = RANGE_OF_MOTION_DEG,
    stop_stiffness: float = STOP_STIFFNESS,
    stop_damping: float = STOP_DAMPING,
) -> Drive:
    """The action mode's drive: the shoulder torque is given, soft end stops at the range."""
    low, high = range_of_motion_deg
    check_range("range_of_motion_deg[0]", low, -180.0, 0.0)
    check_range("range_of_motion_deg[1]", high, 0.0, 180.0, low_open=True)
    return Drive(
        False,
        math.radians(low),
        math.radians(high),
        check_non_negative("stop_stiffness", stop_stiffness),
        check_non_negative("stop_damping", stop_damping),
    )


def initial_row(scenario: Scenario, drive: Drive, *, lean: float = 0.0) -> np.ndarray:
    """The state row at t = 0 of a scenario (``fill_initial_row``)."""
    row = np.empty(ROW_SIZE)
    fill_initial_row(
        row, scenario.body, drive, v0=scenario.v0, phi0=scenario.phi0, lam=scenario.lam,
        ground=scenario.ground.record(), consistent=scenario.dynamics == "consistent", lean=lean,
    )  # fmt: skip
    return row


def fill_initial_row(
    row: np.ndarray,
    body: BodyParameters,
    drive: Drive,
    *,
    v0: float,
    phi0: float,
    lam: float,
    ground: Ground,
    consistent: bool,
    lean: float,
    loads: bool = True,
) -> None:
    """Write the state at t = 0 into ``row``: phi1 = pi/2 - lean (rad), phi1' from (26) for v0
    (m/s), arms along the body, the scenario's ground and equations, the loads; no validation
    (the environments' reset path). In the prescribed drive phi2'(0) = phi0 lam, as (20)
    implies; in the torque drive the arm starts at rest. A row longer than ``ROW_SIZE`` (a
    task's) has its further fields zeroed. ``loads=False`` leaves the load fields zero, for a
    caller that fills them itself (``refresh_loads`` at zero torque).
    """
    b = body.record()
    values = {
        "phi1": INITIAL_PHI1 - lean,
        "dphi1": initial_dphi1(v0, body),
        "phi2": 0.0,
        "dphi2": phi0 * lam if drive.prescribed else 0.0,
        "kx": ground.kx,
        "ky": ground.ky,
        "bx": ground.bx,
        "by": ground.by,
        "adhesive": float(ground.adhesive),
        "consistent": float(consistent),
        "phi0": phi0,
        "lam": lam,
        "x0": paper_anchor(b, phi0),
    }
    row[:] = new_row(len(row), **values)
    if loads:
        refresh_loads(b, drive, row, 0.0)
