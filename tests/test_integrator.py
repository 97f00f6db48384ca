"""The fixed-step integrator against a tight adaptive reference, and its order of convergence."""

import math

import numpy as np
import pytest

from fallenv.core.rows import STATUS_NONFINITE, STATUS_OK
from fallenv.physics.paper import integrator as ix
from fallenv.physics.paper.reference import reference
from fallenv.physics.paper.scenario import (
    Scenario,
    initial_row,
    prescribed_drive_spec,
    torque_drive_spec,
)
from fallenv.physics.paper.state import Field as F
from fallenv.physics.paper.state import physical_state
from fallenv.simulate import DEFAULT_DT, simulate_scenario


def _run(scenario, drive, dt, t_end, torque=0.0, lean=0.0):
    row = initial_row(scenario, drive, lean=lean)
    n = round(t_end / dt)
    assert ix.advance(scenario.model.body, drive, row, torque, dt, n) == STATUS_OK
    return row


def _observed_orders(scenario, drive, t_end, torque=0.0, lean=0.0, steps=(4e-3, 2e-3, 1e-3, 5e-4)):
    row0 = initial_row(scenario, drive, lean=lean)
    ref = reference(scenario, t_max=t_end, rtol=1e-12, atol=1e-13, drive=drive,
                    torque=lambda t, s: torque, start=physical_state(row0))  # fmt: skip
    errors = []
    for dt in steps:
        row = _run(scenario, drive, dt, t_end, torque, lean)
        assert row[F.T] == pytest.approx(t_end, abs=1e-12)
        errors.append(abs(row[F.PHI1] - ref.final_state[0]))
    return np.log2(np.array(errors[:-1]) / np.array(errors[1:])), errors, ref


def test_prescribed_drive_converges_at_fourth_order_through_contact():
    scenario = Scenario(v0=1.0)
    orders, errors, ref = _observed_orders(
        scenario, prescribed_drive_spec(), 0.4, steps=(8e-3, 4e-3, 2e-3, 1e-3)
    )
    assert ref.events, "the window must include a touchdown"
    assert np.all(orders > 3.5) and np.all(orders < 4.6), (orders, errors)


def test_torque_drive_converges_at_fourth_order_through_contact():
    scenario = Scenario(v0=0.5, dynamics="consistent")
    # Steps up to 2 ms: at 4 ms the contact's damping on the free arm's small effective mass
    # exceeds DAMPING_LIMIT and the step is split adaptively, which is no longer a fixed step.
    orders, errors, ref = _observed_orders(
        scenario, torque_drive_spec(), 0.7, torque=10.0, lean=0.05, steps=(2e-3, 1e-3, 5e-4, 2.5e-4)
    )
    assert ref.events, "the window must include a touchdown"
    assert np.all(orders > 3.5) and np.all(orders < 4.6), (orders, errors)


def test_touchdown_located_to_a_microsecond():
    scenario = Scenario(v0=1.0)
    drive = prescribed_drive_spec()
    ref = reference(scenario, t_max=0.5, rtol=1e-12, atol=1e-13)
    row = _run(scenario, drive, DEFAULT_DT, 0.5)
    assert abs(row[F.TOUCHDOWN_TIME] - ref.touchdown_time) < 1e-6
    # The located instant is on the ground: the hand's height there is at round-off level.
    from fallenv.physics.paper.kinematics import hand_position

    m = scenario.model
    tr = simulate_scenario(scenario, t_max=0.5)
    i = int(np.flatnonzero(tr.t == row[F.TOUCHDOWN_TIME])[0])
    assert abs(hand_position(m.body, tr.phi1[i], tr.phi2[i])[1]) < 1e-9


def test_peak_is_taken_at_the_touchdown_instant_not_the_next_sample():
    # A coarse step that only sampled after touchdown would under-report the peak.
    scenario = Scenario(v0=0.0)  # here F_y decays from its touchdown value
    tr = simulate_scenario(scenario, t_max=2.0, dt=5e-3)
    after = tr.t > tr.touchdown_time
    assert tr.peak_time == tr.touchdown_time
    assert tr.peak_force_y > np.max(tr.force_y[after]) * 1.001
    ref = reference(scenario, t_max=2.0)
    assert tr.peak_force_y == pytest.approx(ref.peak_force_y, rel=1e-4)


def test_a_peak_inside_contact_is_located_where_the_force_turns():
    # Fig. 6's fall at v0 = 2 m/s peaks 17 ms after touchdown, between samples; the parabola
    # through three samples put that peak 6 us late.
    scenario = Scenario(v0=2.0, lam=2.0)
    ref = reference(scenario, t_max=0.3, rtol=1e-12, atol=1e-13)
    assert ref.peak_time > ref.touchdown_time + 0.01
    tr = simulate_scenario(scenario, t_max=0.3)
    assert abs(tr.peak_time - ref.peak_time) < 1e-8
    assert tr.peak_force_y == pytest.approx(ref.peak_force_y, rel=1e-8)


def test_a_spike_inside_one_long_step_is_not_missed():
    # A prescribed arm driving the hand into a stiff, damped ground: F_y rises to 170 body
    # weights and turns within 2 ms of touchdown, inside one 5-ms step (the parabola needs three
    # samples, so the running peak at the step's end was F_y there, 1.4e-3 low).
    scenario = Scenario.from_arguments(
        arm_angle_deg=84.19, v0=4.652, lam=8.742, ground_stiffness=116559.0,
        ground_damping=2920.5, dynamics="consistent", adhesive=False,
    )  # fmt: skip
    ref = reference(scenario, t_max=0.04, rtol=1e-12, atol=1e-13)
    assert 0.035 < ref.touchdown_time < ref.peak_time < 0.04
    tr = simulate_scenario(scenario, t_max=0.04, dt=5e-3)
    assert tr.peak_force_y == pytest.approx(ref.peak_force_y, rel=1e-6)
    assert tr.peak_force_y > tr.force_y[-1] * 1.001


def test_nonfinite_state_stops_with_status():
    scenario = Scenario()
    drive = torque_drive_spec()
    row = initial_row(scenario, drive)
    row[F.DPHI1] = math.nan
    assert ix.advance(scenario.model.body, drive, row, 0.0, 1e-3, 5) == STATUS_NONFINITE


def test_batch_equals_rows():
    scenario = Scenario(v0=0.7)
    drive = torque_drive_spec()
    rows = np.stack([initial_row(scenario, drive, lean=0.01 * i) for i in range(6)])
    torques = np.linspace(-60, 60, 6)
    singles = rows.copy()
    for _ in range(40):
        ix.advance_batch(scenario.model.body, drive, rows, torques, 1e-3, 10)
        for i in range(len(singles)):
            ix.advance(scenario.model.body, drive, singles[i], torques[i], 1e-3, 10)
    np.testing.assert_array_equal(rows, singles)


@pytest.mark.parametrize("torque", [-150.0, 150.0])
def test_end_stops_hold_a_full_torque_without_blowing_up(torque):
    from fallenv.physics.paper.shoulder import RANGE_OF_MOTION_DEG

    scenario = Scenario(v0=1.0, dynamics="consistent")
    drive = torque_drive_spec()
    row = initial_row(scenario, drive, lean=0.02)
    phi2 = []
    for _ in range(300):
        assert ix.advance(scenario.model.body, drive, row, torque, 1e-3, 10) == STATUS_OK
        phi2.append(math.degrees(row[F.PHI2]))
    low, high = RANGE_OF_MOTION_DEG
    assert low - 8.0 < min(phi2) and max(phi2) < high + 8.0


@pytest.mark.parametrize("before_stop", [0.0, 2e-4, 1e-3])
def test_arm_entering_its_end_stop_fast_is_resolved_within_a_long_step(before_stop):
    """The arm reaches the upper stop at 21 rad/s, pulled back by -100 N m, inside (or exactly at
    the start of) a 5 ms step. A piece that starts exactly on the stop (depth 0, where a located
    entry lands) is in it, so the stop's stiffness limits the step from there. Short of the stop,
    the entry and the bounce back out fit inside one 5 ms step whose ends are both outside the
    stop: the approach limits the step."""
    scenario = Scenario(v0=0.0, dynamics="consistent")
    drive = torque_drive_spec()
    row = initial_row(scenario, drive)
    row[F.PHI1], row[F.DPHI1] = 0.8, -3.0
    row[F.PHI2], row[F.DPHI2] = drive.phi2_max - before_stop, 21.0
    start = physical_state(row)
    torque = -100.0
    assert ix.advance(scenario.model.body, drive, row, torque, 5e-3, 2) == STATUS_OK
    ref = reference(scenario, t_max=start.t + 0.01, rtol=1e-11, atol=1e-12, drive=drive,
                    torque=lambda t, s: torque, start=start, method="Radau")  # fmt: skip
    # In the stop, steps are held to STOP_LIMIT (2e-4 of an oscillation's amplitude per step);
    # a step across the bounce missed by 0.13 rad and 15 rad/s.
    angles, rates = [row[F.PHI1], row[F.PHI2]], [row[F.DPHI1], row[F.DPHI2]]
    np.testing.assert_allclose(angles, ref.final_state[[0, 2]], rtol=0, atol=1e-3)
    np.testing.assert_allclose(rates, ref.final_state[[1, 3]], rtol=0, atol=0.05)


@pytest.mark.parametrize("seed", [0, 2, 5])
def test_whole_episode_of_end_stop_bounces_converges_at_the_default_substep(seed):
    """Issue 20's setting: random torques of up to 1466 N m bounce the arm off both end stops
    for a whole episode. At 1 ms the peak is that of 0.1 ms to 1e-3 (it was 3 % off at seed 5:
    1e-4 rad lost per bounce to the stops' damping, stepped at its stability bound)."""
    from fallenv.accuracy import episode
    from fallenv.envs import ForwardFallEnv

    kw = dict(v0=0.0, ground_stiffness=87012.7, ground_damping=23044.06,
              dynamics="consistent", max_torque=1466.37)  # fmt: skip
    coarse, fine, finer = (episode(ForwardFallEnv, kw, h, seed) for h in (1e-3, 1e-4, 5e-5))
    assert fine["peak_force_y"] == pytest.approx(finer["peak_force_y"], rel=1e-4)
    assert coarse["peak_force_y"] == pytest.approx(fine["peak_force_y"], rel=1e-3)
    assert coarse["touchdown_time"] == pytest.approx(fine["touchdown_time"], abs=1e-3)


def _textbook_rk4(m, drive, arm, t, s, h, torque, contact, x0):
    """Classical RK4 written out in Python floats (IEEE doubles, as the compiled kernels)."""

    def rates(t, p1, v1, p2, v2):
        dd1, dd2, *_, phi2, dphi2 = ix.evaluate(m, drive, arm, t, p1, v1, p2, v2, torque,
                                                contact, x0)  # fmt: skip
        return v1, dd1, dphi2, dd2

    k1 = rates(t, *s)
    k2 = rates(t + 0.5 * h, *(x + 0.5 * h * k for x, k in zip(s, k1, strict=True)))
    k3 = rates(t + 0.5 * h, *(x + 0.5 * h * k for x, k in zip(s, k2, strict=True)))
    k4 = rates(t + h, *(x + h * k for x, k in zip(s, k3, strict=True)))
    w = h / 6.0
    return tuple(x + w * (a + 2.0 * b + 2.0 * c + d)
                 for x, a, b, c, d in zip(s, k1, k2, k3, k4, strict=True))  # fmt: skip


@pytest.mark.parametrize("prescribed", [False, True])
@pytest.mark.parametrize("contact", [False, True])
def test_rk4_step_is_the_textbook_formula_to_the_bit(prescribed, contact):
    # The compiled step runs its four stages as a loop (one inlined copy of the right-hand
    # side): it must still perform exactly the operations of the formula as written.
    scenario = Scenario(v0=0.8)
    drive = prescribed_drive_spec() if prescribed else torque_drive_spec()
    row = initial_row(scenario, drive)
    m, arm = ix.model_of(scenario.model.body, row), ix.arm_of(row)
    s = (1.1, -2.3, 0.4 if not prescribed else row[F.PHI2], 3.1)
    for h in (1e-3, 3.7e-4):
        got = ix.rk4_step(m, drive, arm, 0.05, s, h, 40.0, contact, 0.6)
        want = _textbook_rk4(m, drive, arm, 0.05, s, h, 40.0, contact, 0.6)
        if prescribed:  # the arm's angle and rate are then (20)'s own, not the quadrature's
            assert got[:2] == want[:2]
            assert got[2:] == ix.exponential_profile(*arm, 0.05 + h)[:2]
        else:
            assert got == want
