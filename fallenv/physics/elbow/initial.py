"""Start of the fall: a release from a forward lean, or the stumble of (25)-(26).

The stumble: walking at v0, the feet stop at an obstacle; (25)-(26) turn the body's momentum
into a rotation about the feet, phi1'(0) = -(m1 + m2) v0 r / I. The paper prints I = 10.3 kg m^2
"around the legs axis" (Table 1), but the equations of motion give the body, arms along it, a
moment of inertia about the feet of I_feet = M11(phi2 = phi3 = 0) = 82.7 kg m^2 (I1 + m1 a1^2 =
71.9 for body 1 alone). Read as conservation of the angular momentum (m1 + m2) v0 r about the
feet through the impact, the consistent rate uses I_feet (and the centre of mass height r of
the model, 1.028 m against Table 1's 1.03 m): phi1'(0) = -1.70 rad/s at v0 = 2 m/s, where the
printed I gives -13.7 rad/s, 8.0 times faster. ``inertia="paper"`` keeps the printed value.

The release: leaning forward by ``lean`` and let go at rest, as in the cable- and lean-release
falls of the experimental literature (e.g. Borrelli et al. 2019; Kim & Ashton-Miller 2003).
"""

from __future__ import annotations

import math

import numpy as np

from fallenv.core.checks import check_choice, check_non_negative, check_range
from fallenv.core.table1 import UPRIGHT_PHI1, BodyParameters
from fallenv.physics.elbow.dynamics import moment_of_inertia_about_feet
from fallenv.physics.elbow.integrator import refresh_loads, sync_modes
from fallenv.physics.elbow.model import ElbowModelParameters
from fallenv.physics.elbow.state import new_row

INERTIAS = ("actual", "paper")
"""``actual``: the model's moment of inertia about the feet in (26); ``paper``: Table 1's I."""


def standing_centre_of_mass_height(p: ElbowModelParameters) -> float:
    """m, height of the centre of mass standing upright with the arms along the body."""
    c = p.chain
    y = c.m1 * c.a1 + c.m2 * (c.l1 - c.a2) + c.m3 * (c.l1 - c.l2 - c.a3)
    return y / c.mass


def stumble_rate(p: ElbowModelParameters, v0: float, inertia: str = "actual") -> float:
    """rad/s, phi1'(0) of (26) for a walking speed v0 (m/s).

    ``actual``: -M v0 r / I_feet with the model's I_feet and r; ``paper``: as printed, with
    Table 1's I = 10.3 kg m^2 and r = 1.03 m (the paper's (26) as printed).
    """
    v0 = check_non_negative("v0", v0)
    check_choice("inertia", inertia, INERTIAS)
    if inertia == "paper":
        b = BodyParameters()
        return -p.chain.mass * v0 * b.r / b.I
    c = p.chain.record()
    i_feet = moment_of_inertia_about_feet(c, 0.0, 0.0)
    return -p.chain.mass * v0 * standing_centre_of_mass_height(p) / i_feet


def initial_row(
    p: ElbowModelParameters,
    *,
    phi1: float = UPRIGHT_PHI1,
    dphi1: float = 0.0,
    phi2: float = 0.0,
    dphi2: float = 0.0,
    phi3: float = 0.0,
    dphi3: float = 0.0,
    activations: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
) -> np.ndarray:
    """The state row at t = 0 for the given angles (rad), rates (rad/s) and activations, with
    every mode set from the state and the loads filled in."""
    for name, value in (("phi1", phi1), ("dphi1", dphi1), ("phi2", phi2), ("dphi2", dphi2),
                        ("phi3", phi3), ("dphi3", dphi3)):  # fmt: skip
        check_range(name, value, -100.0, 100.0)
    for i, a in enumerate(activations):
        check_range(f"activations[{i}]", a, 0.0, 1.0)
    row = new_row(
        phi1=phi1, dphi1=dphi1, phi2=phi2, dphi2=dphi2, phi3=phi3, dphi3=dphi3,
        act_shoulder_flexion=activations[0], act_shoulder_extension=activations[1],
        act_elbow_flexion=activations[2], act_elbow_extension=activations[3],
    )  # fmt: skip
    v = p.vector()
    sync_modes(v, row)
    refresh_loads(v, row, np.zeros(6))
    return row


def release_from_lean(p: ElbowModelParameters, lean_deg: float, **kwargs: float) -> np.ndarray:
    """Leaning forward by ``lean_deg`` (deg) from upright, at rest; other initial values by
    keyword (``initial_row``)."""
    lean = math.radians(check_range("lean_deg", lean_deg, 0.0, 89.0))
    return initial_row(p, phi1=UPRIGHT_PHI1 - lean, **kwargs)


def stumble(
    p: ElbowModelParameters, v0: float, inertia: str = "actual", **kwargs: float
) -> np.ndarray:
    """Upright, arms along the body, rotating forward at ``stumble_rate`` (26)."""
    return initial_row(p, dphi1=stumble_rate(p, v0, inertia), **kwargs)
