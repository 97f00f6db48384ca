"""The trunk can land (its impact speed reported), and the two starts of the fall."""

import math

import numpy as np
import pytest

from fallenv.physics.elbow import integrator as ix
from fallenv.physics.elbow.dynamics import moment_of_inertia_about_feet
from fallenv.physics.elbow.initial import (
    initial_row,
    release_from_lean,
    standing_centre_of_mass_height,
    stumble,
    stumble_rate,
)
from fallenv.physics.elbow.kinematics import body1_point, body1_point_velocity, trig
from fallenv.physics.elbow.model import ElbowModelParameters
from fallenv.physics.elbow.state import Field as F
from fallenv.physics.elbow.trunk import (
    TORSO_IMPACT_SPEED_LIMIT,
    TrunkPoints,
    is_failed_arrest,
)
from fallenv.physics.paper.initial import initial_dphi1
from fallenv.physics.paper.parameters import BodyParameters

P = ElbowModelParameters()


def _fall(p, row, controls, t_end):
    v = p.vector()
    for _ in range(round(t_end / 0.01)):
        ix.advance(v, row, controls, 1e-3, 10)
    return row


def test_passive_fall_lands_on_the_chest_first_and_fails():
    # Arms held back along the body (shoulder extensors), elbows straight: the hand never lands.
    row = _fall(P, release_from_lean(P, 5.0), np.array([0.0, 0.3, 0.0, 0.2, 0.0, 0.0]), 2.0)
    assert math.isnan(row[F.TOUCHDOWN_TIME])
    assert row[F.TRUNK_IMPACT_POINT] == 0.0  # the chest
    speed = row[F.TRUNK_IMPACT_SPEED]
    assert speed > 2.0 and is_failed_arrest(speed)
    # It lands where the chest point meets the floor: tan(phi1) = e / d.
    pts = P.points.record(P.chain.l1)
    assert math.tan(math.atan2(pts.chest_e, pts.chest_d)) == pytest.approx(0.12 / 1.35)
    assert row[F.CHEST_FY] >= 0.0


def test_reported_speed_is_the_points_speed_into_the_floor():
    row = _fall(P, release_from_lean(P, 5.0), np.array([0.0, 0.3, 0.0, 0.2, 0.0, 0.0]), 2.0)
    # Re-run to the impact instant and compare with the kinematics there.
    ref = release_from_lean(P, 5.0)
    v = P.vector()
    ix.advance(v, ref, np.array([0.0, 0.3, 0.0, 0.2, 0.0, 0.0]), 1e-3,
               math.floor(row[F.TRUNK_IMPACT_TIME] / 1e-3))  # fmt: skip
    tr = trig(ref[F.PHI1], ref[F.PHI2], ref[F.PHI3])
    pts = P.points.record(P.chain.l1)
    _, y = body1_point(tr, pts.chest_d, pts.chest_e)
    _, vy = body1_point_velocity(tr, ref[F.DPHI1], pts.chest_d, pts.chest_e)
    assert 0.0 < y < 0.01
    assert row[F.TRUNK_IMPACT_SPEED] == pytest.approx(-vy, rel=0.02)


def test_a_strong_arrest_keeps_the_trunk_off_the_floor():
    row = _fall(P, release_from_lean(P, 10.0, phi2=1.0, phi3=0.3),
                np.array([0.5, 0.1, 0.2, 0.6, 0.0, 0.0]), 1.5)  # fmt: skip
    assert not math.isnan(row[F.TOUCHDOWN_TIME])
    assert math.isnan(row[F.TRUNK_IMPACT_TIME]) or row[F.TRUNK_IMPACT_SPEED] < 1.0


def test_a_buckling_arrest_lands_the_trunk_faster_than_the_limit():
    # Elbow flexors as active as the (weaker) extensors: the elbows give way after touchdown.
    row = _fall(P, release_from_lean(P, 10.0, phi2=1.0, phi3=0.6),
                np.array([0.5, 0.1, 0.4, 0.4, 0.0, 0.0]), 1.5)  # fmt: skip
    assert row[F.TOUCHDOWN_TIME] < row[F.TRUNK_IMPACT_TIME]
    assert is_failed_arrest(row[F.TRUNK_IMPACT_SPEED])
    assert row[F.PHI3] > 1.5, "the elbows are bent"


def test_failure_criterion():
    assert TORSO_IMPACT_SPEED_LIMIT == 0.5
    assert is_failed_arrest(0.51) and not is_failed_arrest(0.5)
    assert not is_failed_arrest(math.nan)


def test_trunk_points_validation():
    with pytest.raises(ValueError, match="chest_forward"):
        TrunkPoints(chest_forward=0.0)
    with pytest.raises(ValueError, match="head_along"):
        TrunkPoints(head_along=2.0)


def test_stumble_with_the_bodys_own_inertia():
    c = P.chain.record()
    i_feet = moment_of_inertia_about_feet(c, 0.0, 0.0)
    b = BodyParameters()
    assert i_feet == pytest.approx(b.I1 + b.m1 * b.a1**2 + b.I2 + b.m2 * (b.l1 - b.a2) ** 2)
    assert i_feet == pytest.approx(82.7, abs=0.05)  # against Table 1's I = 10.3 kg m^2
    r = standing_centre_of_mass_height(P)
    assert r == pytest.approx((b.m1 * b.a1 + b.m2 * (b.l1 - b.a2)) / b.mass, rel=1e-12)
    assert r == pytest.approx(b.r, abs=0.005)  # Table 1's r = 1.03 m
    actual, printed = stumble_rate(P, 2.0), stumble_rate(P, 2.0, "paper")
    assert printed == pytest.approx(initial_dphi1(2.0), rel=1e-12)  # (26) as printed
    assert actual == pytest.approx(-b.mass * 2.0 * r / i_feet, rel=1e-12)
    assert actual == pytest.approx(-1.70, abs=0.005)
    assert printed / actual == pytest.approx(8.0, abs=0.05)
    # Angular momentum about the feet after the stumble is M v0 r.
    row = stumble(P, 2.0)
    assert i_feet * -row[F.DPHI1] == pytest.approx(b.mass * 2.0 * r, rel=1e-12)
    assert row[F.PHI1] == math.pi / 2 and row[F.DPHI2] == 0.0


def test_release_from_a_lean():
    row = release_from_lean(P, 15.0, phi3=0.2)
    assert row[F.PHI1] == pytest.approx(math.radians(75.0))
    assert row[F.DPHI1] == row[F.DPHI2] == row[F.DPHI3] == 0.0
    assert row[F.PHI3] == 0.2 and row[F.T] == 0.0
    assert row[F.DDPHI1] < 0.0, "it starts to fall forward"
    with pytest.raises(ValueError, match="lean_deg"):
        release_from_lean(P, -1.0)
    with pytest.raises(ValueError, match="inertia"):
        stumble(P, 1.0, inertia="other")
    with pytest.raises(ValueError, match="activations"):
        initial_row(P, activations=(2.0, 0.0, 0.0, 0.0))
