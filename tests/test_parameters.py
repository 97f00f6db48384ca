"""Table 1 validation, the initial condition (26) and the phi_Arm <-> phi0 mapping, by hand."""

import math

import pytest

from fallenv import simulate
from fallenv.physics.paper.arm_profile import arm_angle_from_phi0, phi0_from_arm_angle
from fallenv.physics.paper.initial import initial_dphi1
from fallenv.physics.paper.parameters import BodyParameters, GroundParameters, model


def test_initial_rotation_rate_as_printed():
    # (26): -(61.0 + 7.4) * 2 * 1.03 / 10.3 = -13.68 rad/s
    assert initial_dphi1(2.0) == pytest.approx(-68.4 * 2.0 * 1.03 / 10.3, rel=1e-15)
    assert initial_dphi1(2.0) == pytest.approx(-13.68, abs=5e-3)
    assert initial_dphi1(0.0) == 0.0


def test_arm_angle_mapping_by_hand():
    # phi1c = asin(0.53/1.4 cos 13.5 deg) = 21.60 deg; phi0 = 90 + 13.5 - 21.60 = 81.90 deg
    phi1c = math.degrees(math.asin(0.53 / 1.4 * math.cos(math.radians(13.5))))
    assert phi1c == pytest.approx(21.60, abs=0.01)
    assert math.degrees(phi0_from_arm_angle(13.5)) == pytest.approx(90 + 13.5 - phi1c, abs=1e-9)
    assert math.degrees(phi0_from_arm_angle(13.5)) == pytest.approx(81.9, abs=0.05)
    # The model notes: phi0 = 90 deg corresponds to phi_Arm = 20.7 deg.
    assert arm_angle_from_phi0(math.pi / 2) == pytest.approx(20.7, abs=0.05)


@pytest.mark.parametrize("arm", [0.0, 5.0, 13.5, 20.0, 45.0, 80.0])
def test_arm_angle_mapping_round_trip_and_geometry(arm):
    body = BodyParameters()
    phi0 = phi0_from_arm_angle(arm)
    assert arm_angle_from_phi0(phi0) == pytest.approx(arm, abs=1e-9)
    # With the arm at phi0 and the hand on the ground, the arm is arm degrees from the vertical.
    phi1c = math.pi / 2 + math.radians(arm) - phi0
    shoulder_y = body.l1 * math.sin(phi1c)
    assert shoulder_y == pytest.approx(body.l2 * math.cos(math.radians(arm)), rel=1e-12)


def test_simulate_accepts_phi0_or_arm_angle():
    a = simulate(arm_angle_deg=13.5, t_max=0.2)
    b = simulate(phi0=phi0_from_arm_angle(13.5), t_max=0.2)
    assert a.scenario.phi0 == b.scenario.phi0
    assert a.phi2[-1] == b.phi2[-1]


@pytest.mark.parametrize(
    "field, value",
    [
        ("m1", 0.0),
        ("m2", -1.0),
        ("l1", 0.0),
        ("l2", -0.5),
        ("a1", 1.5),  # a1 must be < l1
        ("a1", 0.0),
        ("a2", 0.6),  # a2 must be < l2
        ("I1", 0.0),
        ("I2", -0.1),
        ("I", 0.0),
        ("r", 0.0),
        ("c1", -0.1),
        ("c2", -1.0),
        ("g", 0.0),
        ("m1", math.nan),
        ("I1", math.inf),
    ],
)
def test_invalid_body_parameter_names_itself(field, value):
    with pytest.raises(ValueError, match=rf"^{field} must be .* got"):
        BodyParameters(**{field: value})


@pytest.mark.parametrize("field", ["kx", "ky", "bx", "by"])
@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf])
def test_invalid_ground_parameter_names_itself(field, value):
    with pytest.raises(ValueError, match=rf"^{field} must be finite and in \[0, inf\)"):
        GroundParameters(**{field: value})


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"v0": -1.0}, "v0"),
        ({"v0": math.nan}, "v0"),
        ({"lam": 0.0}, "lam"),
        ({"lam": math.inf}, "lam"),
        ({"ground_stiffness": -5.0}, "ground_stiffness"),
        ({"ground_damping": math.nan}, "ground_damping"),
        ({"arm_angle_deg": 95.0}, "arm_angle_deg"),
        ({"arm_angle_deg": -1.0}, "arm_angle_deg"),
        ({"phi0": 4.0}, "phi0"),
        ({"dynamics": "exact"}, "dynamics"),
        ({"t_max": 0.0}, "t_max"),
        ({"dt": -1e-3}, "dt"),
    ],
)
def test_invalid_simulate_argument_names_itself(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name} must be"):
        simulate(**kwargs)


def test_model_rejects_unknown_dynamics():
    with pytest.raises(ValueError, match="dynamics must be one of"):
        model(dynamics="Paper")


def test_a_joint_damping_the_step_cannot_integrate_is_refused_with_its_bound():
    """c1 = c2 = 1e6 N m s diverged at t = 3 ms (FloatingPointError); now refused, naming the
    parameter and the largest stable dt. At that dt the same body integrates."""
    stiff = BodyParameters(c1=1e6, c2=1e6)
    with pytest.raises(ValueError, match=r"c1 = 1e\+06 N m s needs dt <= 9.9e-06 s"):
        simulate(body=stiff, v0=1.0)
    with pytest.raises(ValueError, match=r"c2 = 1e\+06 N m s needs dt <= 2.32e-07 s"):
        simulate(body=stiff, v0=1.0, dt=9.9e-6)
    tr = simulate(body=stiff, v0=1.0, dt=2.3e-7, t_max=0.01)
    assert all(math.isfinite(x) for x in tr.phi1)
    assert simulate(body=BodyParameters(c2=100.0)).peak_force_y > 0.0  # a moderate one runs


def test_a_step_that_would_take_millions_of_samples_is_refused():
    with pytest.raises(ValueError, match=r"dt must be >= t_max / 1,000,000"):
        simulate(dt=1e-7)
