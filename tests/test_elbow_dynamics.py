"""The elbow model's equations of motion against independent derivations and invariants.

- Lagrange's equations derived by sympy from the points' positions alone (not from the closed
  form's D matrix), free and with the elbow locked;
- the 3x3 solve against numpy;
- energy conservation without damping, torques and contact;
- energy balance with damping, joint torques and a hand force.
"""

import math

import numpy as np
import pytest
import sympy as sp

from fallenv.physics.elbow import dynamics as dyn
from fallenv.physics.elbow.kinematics import hand_position, hand_velocity
from fallenv.physics.elbow.segments import ChainParameters

CHAIN = ChainParameters()
C = CHAIN.record()


def _lagrange_residual(chain):
    """f(q, q', q'', loads) -> residuals of Lagrange's equations, derived by sympy."""
    t = sp.symbols("t")
    q = [sp.Function(f"q{i}")(t) for i in (1, 2, 3)]
    th1 = q[0]
    th2 = q[0] + q[1] - sp.pi
    th3 = th2 + q[2]
    e = [sp.Matrix([sp.cos(th), sp.sin(th)]) for th in (th1, th2, th3)]
    c = chain
    com1 = c.a1 * e[0]
    shoulder = c.l1 * e[0]
    com2 = shoulder + c.a2 * e[1]
    elbow = shoulder + c.l2 * e[1]
    com3 = elbow + c.a3 * e[2]
    hand = elbow + c.l3 * e[2]
    kinetic = sum(
        m * v.dot(v) / 2 + inertia * w**2 / 2
        for m, v, inertia, w in (
            (c.m1, com1.diff(t), c.I1, th1.diff(t)),
            (c.m2, com2.diff(t), c.I2, th2.diff(t)),
            (c.m3, com3.diff(t), c.I3, th3.diff(t)),
        )
    )
    potential = c.g * (c.m1 * com1[1] + c.m2 * com2[1] + c.m3 * com3[1])
    lag = kinetic - potential
    q1f, tau2, tau3, fx, fy = sp.symbols("Q1 tau2 tau3 Fx Fy")
    force = sp.Matrix([fx, fy])
    gen = [
        q1f - c.c1 * q[0].diff(t) + force.dot(hand.diff(q[0])),
        tau2 - c.c2 * q[1].diff(t) + force.dot(hand.diff(q[1])),
        tau3 - c.c3 * q[2].diff(t) + force.dot(hand.diff(q[2])),
    ]
    res = [lag.diff(qi.diff(t)).diff(t) - lag.diff(qi) - gi for qi, gi in zip(q, gen, strict=True)]
    p = sp.symbols("p1:4")
    v = sp.symbols("v1:4")
    a = sp.symbols("a1:4")
    sub = {}
    for i in range(3):
        sub[q[i].diff(t, 2)] = a[i]
    res = [r.subs(sub) for r in res]
    sub = {q[i].diff(t): v[i] for i in range(3)}
    res = [r.subs(sub) for r in res]
    sub = {q[i]: p[i] for i in range(3)}
    res = [r.subs(sub) for r in res]
    return sp.lambdify((*p, *v, *a, q1f, tau2, tau3, fx, fy), res, "math")


@pytest.fixture(scope="module")
def lagrange():
    return _lagrange_residual(CHAIN)


def _states(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield (
            rng.uniform(-0.3, 1.8), rng.uniform(-8, 8),  # phi1, phi1'
            rng.uniform(-0.8, 2.8), rng.uniform(-10, 10),  # phi2, phi2'
            rng.uniform(0.0, 2.5), rng.uniform(-15, 15),  # phi3, phi3'
            rng.uniform(-300, 300),  # Q1 (trunk contact)
            rng.uniform(-200, 200), rng.uniform(-150, 150),  # tau2, tau3
            rng.uniform(-2000, 2000), rng.uniform(-500, 8000),  # Fx, Fy
        )  # fmt: skip


def test_accelerations_satisfy_lagrange_equations_derived_by_sympy(lagrange):
    for p1, v1, p2, v2, p3, v3, q1, t2, t3, fx, fy in _states(40, 1):
        acc = dyn.accelerations(C, p1, v1, p2, v2, p3, v3, q1, t2, t3, fx, fy, False)
        res = lagrange(p1, p2, p3, v1, v2, v3, *acc, q1, t2, t3, fx, fy)
        scale = 100.0 + abs(q1) + abs(t2) + abs(t3) + abs(fx) + abs(fy)
        assert max(abs(r) for r in res) < 1e-9 * scale, res


def test_locked_elbow_satisfies_the_first_two_equations_and_holds_with_the_locking_torque(
    lagrange,
):
    for p1, v1, p2, v2, _, _, q1, t2, _, fx, fy in _states(25, 2):
        acc = dyn.accelerations(C, p1, v1, p2, v2, 0.0, 0.0, q1, t2, 123.0, fx, fy, True)
        assert acc[2] == 0.0
        hold = dyn.locking_torque(C, p1, v1, p2, v2, q1, t2, fx, fy)
        res = lagrange(p1, p2, 0.0, v1, v2, 0.0, *acc, q1, t2, hold, fx, fy)
        scale = 100.0 + abs(q1) + abs(t2) + abs(fx) + abs(fy)
        assert max(abs(r) for r in res) < 1e-9 * scale, res
        # The free chain under the locking torque does not bend the elbow.
        free = dyn.accelerations(C, p1, v1, p2, v2, 0.0, 0.0, q1, t2, hold, fx, fy, False)
        np.testing.assert_allclose(free, acc, rtol=1e-9, atol=1e-9)


def test_mass_matrix_and_solve_against_numpy():
    for p1, _, p2, _, p3, _, q1, t2, t3, _, _ in _states(20, 3):
        mm = dyn.mass_matrix(C, p1, p2, p3)
        full = np.array([[mm[0], mm[1], mm[2]], [mm[1], mm[3], mm[4]], [mm[2], mm[4], mm[5]]])
        assert np.all(np.linalg.eigvalsh(full) > 0)
        r = np.array([q1, t2, t3])
        np.testing.assert_allclose(dyn.solve3(mm, *r), np.linalg.solve(full, r), rtol=1e-12)


def test_straight_paper_arm_is_table_1_body_2():
    arm = CHAIN.straight_arm()
    assert arm.m == pytest.approx(7.4, rel=1e-14)
    assert arm.l == pytest.approx(0.53, rel=1e-14)
    assert arm.a == pytest.approx(0.22, rel=1e-14)
    assert math.isclose(arm.I, 0.232, rel_tol=1e-13)


def _rk4(f, s, h, n):
    for _ in range(n):
        k1 = f(s)
        k2 = f(s + 0.5 * h * k1)
        k3 = f(s + 0.5 * h * k2)
        k4 = f(s + h * k3)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return s


def test_energy_is_conserved_without_damping_torque_and_contact():
    c = ChainParameters(c1=0.0, c2=0.0, c3=0.0).record()

    def f(s):
        acc = dyn.accelerations(c, s[0], s[1], s[2], s[3], s[4], s[5], 0, 0, 0, 0, 0, False)
        return np.array([s[1], acc[0], s[3], acc[1], s[5], acc[2]])

    s0 = np.array([math.pi / 2 - 0.1, -0.5, 0.3, 3.0, 0.4, -4.0])
    e0 = dyn.mechanical_energy(c, *s0)
    s1 = _rk4(f, s0, 1e-4, 10000)
    e1 = dyn.mechanical_energy(c, *s1)
    kinetic0 = e0 - dyn.mechanical_energy(c, s0[0], 0, s0[2], 0, s0[4], 0)
    assert abs(s1[0] - s0[0]) > 0.1, "the chain must move"
    assert abs(e1 - e0) / kinetic0 < 1e-8


def test_energy_balance_with_damping_torques_and_hand_force():
    """dE/dt equals the power of joint torques, damping, trunk and hand forces."""
    for p1, v1, p2, v2, p3, v3, q1, t2, t3, fx, fy in _states(20, 4):
        acc = dyn.accelerations(C, p1, v1, p2, v2, p3, v3, q1, t2, t3, fx, fy, False)
        h = 1e-6
        e = [
            dyn.mechanical_energy(
                C, p1 + s * h * v1, v1 + s * h * acc[0], p2 + s * h * v2, v2 + s * h * acc[1],
                p3 + s * h * v3, v3 + s * h * acc[2],
            )
            for s in (-1.0, 1.0)
        ]  # fmt: skip
        hx, hy = hand_velocity(C, p1, v1, p2, v2, p3, v3)
        power = q1 * v1 + t2 * v2 + t3 * v3 + fx * hx + fy * hy
        power -= C.c1 * v1 * v1 + C.c2 * v2 * v2 + C.c3 * v3 * v3
        assert (e[1] - e[0]) / (2 * h) == pytest.approx(power, rel=1e-5, abs=1e-3)


def test_hand_reaches_the_paper_hand_with_the_elbow_straight():
    from fallenv.physics.paper.kinematics import hand_position as paper_hand
    from fallenv.physics.paper.parameters import BodyParameters

    b = BodyParameters().record()
    for phi1, phi2 in ((1.2, 0.4), (math.pi / 2, 0.0), (0.7, 1.9)):
        np.testing.assert_allclose(
            hand_position(C, phi1, phi2, 0.0), paper_hand(b, phi1, phi2), atol=1e-15
        )


def test_flexion_is_positive_and_points_the_forearm_forward():
    # Standing, arm hanging, elbow flexed 90 degrees: the hand is in front of the elbow.
    x, y = hand_position(C, math.pi / 2, 0.0, math.pi / 2)
    assert x == pytest.approx(C.l3, abs=1e-15)
    assert y == pytest.approx(C.l1 - C.l2, abs=1e-15)


def test_moment_of_inertia_about_the_feet():
    b = CHAIN
    expected = b.I1 + b.m1 * b.a1**2 + 0.232 + 7.4 * (b.l1 - 0.22) ** 2
    assert dyn.moment_of_inertia_about_feet(C, 0.0, 0.0) == pytest.approx(expected, rel=1e-12)
