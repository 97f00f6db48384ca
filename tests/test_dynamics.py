"""The equations of motion against independent derivations and invariants.

- the printed (13)-(19) transcribed again, with kinematics differentiated by sympy;
- the consistent variant against Lagrange's equations of the same two-link chain (sympy);
- residuals of (14), (15) and (21) at the solved accelerations;
- energy conservation of the consistent variant, and its failure in the printed one.
"""

import math

import numpy as np
import pytest
import sympy as sp

from fallenv.physics.paper import integrator as ix
from fallenv.physics.paper.dynamics import (
    mechanical_energy,
    prescribed_drive,
    residuals,
    shoulder_torque_required,
    torque_drive,
)
from fallenv.physics.paper.parameters import BodyParameters, GroundParameters, model
from fallenv.physics.paper.scenario import Scenario, initial_row, torque_drive_spec
from fallenv.physics.paper.state import Field as F

BODY = BodyParameters()


def _symbols():
    t = sp.symbols("t")
    q1, q2 = sp.Function("q1")(t), sp.Function("q2")(t)
    return t, q1, q2


def _kinematics(t, q1, q2, b=BODY):
    al = sp.pi - q1 - q2
    c1 = sp.Matrix([b.a1 * sp.cos(q1), b.a1 * sp.sin(q1)])
    c2 = sp.Matrix([b.l1 * sp.cos(q1) + b.a2 * sp.cos(al), b.l1 * sp.sin(q1) - b.a2 * sp.sin(al)])
    hand = sp.Matrix([b.l1 * sp.cos(q1) + b.l2 * sp.cos(al), b.l1 * sp.sin(q1) - b.l2 * sp.sin(al)])
    return al, c1, c2, hand


def _states(n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield (
            rng.uniform(-0.3, 1.8),  # phi1
            rng.uniform(-8, 8),  # phi1'
            rng.uniform(-0.5, 2.5),  # phi2
            rng.uniform(-10, 10),  # phi2'
            rng.uniform(-200, 200),  # M2z
            rng.uniform(-2000, 2000),  # F_x
            rng.uniform(-500, 8000),  # F_y
        )


def _printed_equations_solver():
    """(14) and (15) with (16)-(19), transcribed from the paper, solved symbolically."""
    t, q1, q2 = _symbols()
    b = BODY
    al, c1, c2, _ = _kinematics(t, q1, q2)
    M, Fx, Fy = sp.symbols("M Fx Fy")
    dd1, dd2 = sp.symbols("dd1 dd2")
    acc1 = c1.diff(t, 2)
    acc2 = c2.diff(t, 2)
    sub = {q1.diff(t, 2): dd1, q2.diff(t, 2): dd2}
    x1dd, y1dd = (e.subs(sub) for e in acc1)
    x2dd, y2dd = (e.subs(sub) for e in acc2)
    px = Fx - b.m2 * x2dd  # (16)
    py = Fy - b.m2 * y2dd - b.m2 * b.g  # (17)
    rx = b.m1 * x1dd + b.m2 * x2dd - Fx  # (18)
    ry = b.m1 * y1dd + b.m2 * y2dd + b.m1 * b.g + b.m2 * b.g - Fy  # (19)
    s1, co1 = sp.sin(q1), sp.cos(q1)
    eq14 = sp.Eq(
        b.I1 * dd1 + b.c1 * q1.diff(t),
        -M + b.a1 * rx * s1 - b.a1 * ry * co1 + (b.l1 - b.a1) * py * co1 - (b.l1 - b.a1) * px * s1,
    )
    eq15 = sp.Eq(
        b.I2 * dd2 + b.c2 * q2.diff(t),
        M
        + b.a2 * py * sp.cos(al)
        + b.a2 * px * sp.sin(al)
        + (b.l2 - b.a2) * Fy * sp.cos(al)
        + (b.l2 - b.a2) * Fx * sp.sin(al),
    )
    v1, v2, p1, p2 = sp.symbols("v1 v2 p1 p2")
    state = {q1.diff(t): v1, q2.diff(t): v2}
    eqs = [e.subs(state).subs({q1: p1, q2: p2}) for e in (eq14, eq15)]
    return _linear_solver(eqs, [dd1, dd2], (p1, v1, p2, v2, M, Fx, Fy))


def _linear_solver(eqs, unknowns, args):
    """The solution of equations linear in ``unknowns``, as a function of ``args``: sympy
    gives the system's matrix and right-hand side (no symbolic solve, which takes seconds to
    simplify), numpy solves it at each point."""
    A, rhs = sp.linear_eq_to_matrix(eqs, unknowns)
    matrix = sp.lambdify(args, A, "numpy")
    vector = sp.lambdify(args, rhs, "numpy")

    def solve(*values):
        return tuple(np.linalg.solve(np.array(matrix(*values), float),
                                     np.array(vector(*values), float)).ravel())  # fmt: skip

    return solve


def _lagrange_solver():
    """The two-link chain from Lagrange's equations, generalised forces from joint torques,
    joint damping and the hand force (the physics the consistent variant must match)."""
    t, q1, q2 = _symbols()
    b = BODY
    _, c1, c2, hand = _kinematics(t, q1, q2)
    th2 = q1 + q2 - sp.pi
    kinetic = (
        b.m1 * (c1.diff(t).dot(c1.diff(t))) / 2
        + b.I1 * q1.diff(t) ** 2 / 2
        + b.m2 * (c2.diff(t).dot(c2.diff(t))) / 2
        + b.I2 * th2.diff(t) ** 2 / 2
    )
    potential = b.g * (b.m1 * c1[1] + b.m2 * c2[1])
    lag = kinetic - potential
    M, Fx, Fy = sp.symbols("M Fx Fy")
    force = sp.Matrix([Fx, Fy])
    gen = [
        -b.c1 * q1.diff(t) + force.dot(hand.diff(q1)),
        M - b.c2 * q2.diff(t) + force.dot(hand.diff(q2)),
    ]
    eqs = [
        sp.Eq(lag.diff(q.diff(t)).diff(t) - lag.diff(q), qf)
        for q, qf in zip((q1, q2), gen, strict=True)
    ]
    dd1, dd2, v1, v2, p1, p2 = sp.symbols("dd1 dd2 v1 v2 p1 p2")
    sub = {q1.diff(t, 2): dd1, q2.diff(t, 2): dd2}
    state = {q1.diff(t): v1, q2.diff(t): v2}
    eqs = [e.subs(sub).subs(state).subs({q1: p1, q2: p2}) for e in eqs]
    f = _linear_solver(eqs, [dd1, dd2], (p1, v1, p2, v2, M, Fx, Fy))
    # the torque a prescribed phi2'' needs: (15) solved for M
    torque = _linear_solver([eqs[1]], [M], (p1, v1, p2, v2, dd1, dd2, Fx, Fy))
    return f, lambda *values: torque(*values)[0]


@pytest.fixture(scope="module")
def printed():
    return _printed_equations_solver()


@pytest.fixture(scope="module")
def lagrange():
    return _lagrange_solver()


def test_paper_variant_matches_a_fresh_transcription_of_the_printed_equations(printed):
    m = model(dynamics="paper")
    for p1, v1, p2, v2, torque, fx, fy in _states(25, 1):
        expected = printed(p1, v1, p2, v2, torque, fx, fy)
        got = torque_drive(m, p1, v1, p2, v2, torque, fx, fy)
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)


def test_consistent_variant_matches_lagrange(lagrange):
    solve, _ = lagrange
    m = model(dynamics="consistent")
    for p1, v1, p2, v2, torque, fx, fy in _states(25, 2):
        expected = solve(p1, v1, p2, v2, torque, fx, fy)
        got = torque_drive(m, p1, v1, p2, v2, torque, fx, fy)
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)


def test_paper_variant_differs_from_lagrange(lagrange):
    # The printed (15) uses I2 phi2'' for body 2's angular acceleration: a real difference.
    solve, _ = lagrange
    m = model(dynamics="paper")
    p1, v1, p2, v2, torque, fx, fy = next(_states(1, 3))
    expected = solve(p1, v1, p2, v2, torque, fx, fy)
    got = torque_drive(m, p1, v1, p2, v2, torque, fx, fy)
    assert abs(got[1] - expected[1]) > 1e-3 * abs(expected[1])


def test_prescribed_drive_torque_matches_lagrange(lagrange):
    _, torque_needed = lagrange
    m = model(dynamics="consistent")
    for p1, v1, p2, v2, dd2, fx, fy in _states(25, 4):
        dd1, torque = prescribed_drive(m, p1, v1, p2, v2, dd2, fx, fy)
        assert torque == pytest.approx(torque_needed(p1, v1, p2, v2, dd1, dd2, fx, fy), rel=1e-9)


@pytest.mark.parametrize("dynamics", ["paper", "consistent"])
def test_residuals_vanish_at_solved_accelerations(dynamics):
    m = model(dynamics=dynamics)
    for p1, v1, p2, v2, torque, fx, fy in _states(50, 5):
        dd1, dd2 = torque_drive(m, p1, v1, p2, v2, torque, fx, fy)
        r14, r15 = residuals(m, p1, v1, dd1, p2, v2, dd2, torque, fx, fy)
        scale = abs(torque) + abs(fx) + abs(fy) + 100.0
        assert abs(r14) < 1e-10 * scale and abs(r15) < 1e-10 * scale
        # Prescribed drive: with phi2'' given, (21) substituted into (14).
        dd1p, m2z = prescribed_drive(m, p1, v1, p2, v2, dd2, fx, fy)
        assert dd1p == pytest.approx(dd1, rel=1e-9, abs=1e-9)
        assert m2z == pytest.approx(torque, rel=1e-9, abs=1e-9)
        r14, r15 = residuals(m, p1, v1, dd1p, p2, v2, dd2, m2z, fx, fy)
        assert abs(r14) < 1e-10 * scale and abs(r15) < 1e-10 * scale
        # (21) evaluated directly gives the same torque.
        assert shoulder_torque_required(m, p1, v1, dd1p, p2, v2, dd2, fx, fy) == pytest.approx(
            m2z, rel=1e-9, abs=1e-9
        )


def _free_swing_energy_drift(dynamics: str, dt: float = 1e-3, t_end: float = 1.0) -> float:
    """Relative change of mechanical energy over a free swing: no damping, torque, contact."""
    body = BodyParameters(c1=0.0, c2=0.0)
    # A ground with k = b = 0 exerts no force: the swing may pass through it.
    scenario = Scenario(
        v0=0.5, body=body, ground=GroundParameters(0.0, 0.0, 0.0, 0.0), dynamics=dynamics
    )
    drive = torque_drive_spec(stop_stiffness=0.0, stop_damping=0.0)
    row = initial_row(scenario, drive, lean=0.1)
    row[F.DPHI2] = 3.0  # swing the arm too, so both terms of the coupling are exercised
    m = scenario.model
    e0 = mechanical_energy(m, row[F.PHI1], row[F.DPHI1], row[F.PHI2], row[F.DPHI2])
    ix.advance(m.body, drive, row, 0.0, dt, round(t_end / dt))
    e1 = mechanical_energy(m, row[F.PHI1], row[F.DPHI1], row[F.PHI2], row[F.DPHI2])
    b = m.body
    kinetic_scale = abs(e0 - b.g * (b.m1 * b.a1 + b.m2 * (b.l1 - b.a2))) + 1.0
    return abs(e1 - e0) / max(abs(e0), kinetic_scale)


def test_consistent_variant_conserves_energy():
    assert _free_swing_energy_drift("consistent") < 1e-8


def test_paper_variant_does_not_conserve_energy():
    assert _free_swing_energy_drift("paper") > 1e-4


def test_energy_balance_with_damping_and_torque():
    """Consistent variant: dE/dt equals the power of the shoulder torque minus joint damping."""
    m = model(dynamics="consistent")
    for p1, v1, p2, v2, torque, _, _ in _states(20, 6):
        dd1, dd2 = torque_drive(m, p1, v1, p2, v2, torque, 0.0, 0.0)
        h = 1e-6
        e = [
            mechanical_energy(
                m, p1 + s * h * v1, v1 + s * h * dd1, p2 + s * h * v2, v2 + s * h * dd2
            )
            for s in (-1.0, 1.0)
        ]
        de_dt = (e[1] - e[0]) / (2 * h)
        power = torque * v2 - m.body.c1 * v1 * v1 - m.body.c2 * v2 * v2
        assert de_dt == pytest.approx(power, rel=1e-5, abs=1e-4)


def test_consistent_differs_from_paper_by_little_in_baseline():
    # The model notes: on the figure scenarios the two variants differ by well under 1 %.
    from fallenv import simulate

    for kw in ({}, {"v0": 2.0, "lam": 8.0}):
        a = simulate(dynamics="paper", **kw)
        b = simulate(dynamics="consistent", **kw)
        assert a.peak_force_y != b.peak_force_y
        assert abs(a.peak_force_y / b.peak_force_y - 1) < 0.01
        assert abs(a.touchdown_time - b.touchdown_time) < 0.01 * a.touchdown_time


def test_upright_equilibrium_without_arm_motion():
    m = model(dynamics="consistent")
    dd1, dd2 = torque_drive(m, math.pi / 2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert abs(dd1) < 1e-12 and abs(dd2) < 1e-12
