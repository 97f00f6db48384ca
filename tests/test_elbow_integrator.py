"""The elbow model's fixed-step integrator against the adaptive reference, and its invariants."""

import math

import numpy as np
import pytest

from fallenv.core.rows import STATUS_NONFINITE, STATUS_OK
from fallenv.physics.elbow import integrator as ix
from fallenv.physics.elbow.contact import ContactParameters
from fallenv.physics.elbow.dynamics import mechanical_energy
from fallenv.physics.elbow.initial import release_from_lean, stumble
from fallenv.physics.elbow.model import ElbowModelParameters
from fallenv.physics.elbow.muscles import JointRanges, MuscleParameters
from fallenv.physics.elbow.reference import reference
from fallenv.physics.elbow.segments import ChainParameters
from fallenv.physics.elbow.state import STATE_FIELDS
from fallenv.physics.elbow.state import Field as F
from fallenv.physics.paper.parameters import GroundParameters

DEFAULT = ElbowModelParameters()
ARREST = np.array([0.5, 0.1, 0.2, 0.6, 0.0, 0.0])  # excitations (shoulder f/e, elbow f/e)

SCENARIOS = {
    "lean, free elbow": (DEFAULT, dict(lean_deg=10.0, phi2=1.0, phi3=0.3), ARREST, 1.2),
    "stumble, free elbow": (DEFAULT, dict(v0=1.0, phi2=0.3, phi3=0.2), ARREST, 0.9),
    "weak arrest, trunk lands": (
        ElbowModelParameters(muscles=MuscleParameters.preset("older_female")),
        dict(lean_deg=10.0, phi2=1.2, phi3=0.3), np.array([0.3, 0.0, 0.1, 0.3, 0, 0]), 1.3,
    ),
    "locked elbow": (ElbowModelParameters(elbow="locked"), dict(lean_deg=10.0, phi2=1.0),
                     ARREST, 1.2),
    "paper contact": (ElbowModelParameters(contact="paper"),
                      dict(lean_deg=10.0, phi2=1.0, phi3=0.3), ARREST, 1.2),
    "padded": (ElbowModelParameters(hand=ContactParameters(k=8000.0)),
               dict(lean_deg=10.0, phi2=1.0, phi3=0.3), ARREST, 1.2),
}  # fmt: skip


def _initial(p, kwargs):
    kwargs = dict(kwargs)
    if "v0" in kwargs:
        return stumble(p, kwargs.pop("v0"), **kwargs)
    return release_from_lean(p, kwargs.pop("lean_deg"), **kwargs)


def _run(p, row0, controls, h, t_end, per_call=10):
    row = row0.copy()
    v = p.vector()
    n = round(t_end / h)
    while n > 0:
        k = min(per_call, n)
        assert ix.advance(v, row, controls, h, k) == STATUS_OK
        n -= k
    return row


def _state(row):
    return np.array([row[f] for f in STATE_FIELDS])


@pytest.fixture(scope="module", params=list(SCENARIOS))
def solved(request):
    p, kwargs, controls, t_end = SCENARIOS[request.param]
    row0 = _initial(p, kwargs)
    return request.param, p, row0, controls, t_end, reference(p, row0, controls, t_end)


def test_peaks_and_onsets_agree_with_the_reference_at_the_default_step(solved):
    name, p, row0, controls, t_end, ref = solved
    row = _run(p, row0, controls, 1e-3, t_end)
    assert row[F.T] == pytest.approx(t_end, abs=1e-12)
    assert not math.isnan(ref.touchdown_time), "the window must include a touchdown"
    assert abs(row[F.TOUCHDOWN_TIME] - ref.touchdown_time) < 1e-4
    assert row[F.PEAK_HAND_FY] == pytest.approx(ref.peak_hand_fy, rel=1e-3)
    assert abs(row[F.PEAK_TIME] - ref.peak_time) < 1e-3
    if name == "weak arrest, trunk lands":
        assert not math.isnan(ref.trunk_impact_time)
    if math.isnan(ref.trunk_impact_time):
        assert math.isnan(row[F.TRUNK_IMPACT_TIME])
    else:
        assert abs(row[F.TRUNK_IMPACT_TIME] - ref.trunk_impact_time) < 1e-4
        assert row[F.TRUNK_IMPACT_SPEED] == pytest.approx(ref.trunk_impact_speed, rel=1e-3)
    np.testing.assert_allclose(_state(row), ref.final_state, atol=1e-4)


def _observed_orders(p, row0, controls, t_end, steps):
    ref = reference(p, row0, controls, t_end, rtol=1e-12, atol=1e-13)
    errors = []
    for h in steps:
        row = _run(p, row0, controls, h, t_end, per_call=50)
        errors.append(np.abs(_state(row)[:6] - ref.final_state[:6]).max())
    return np.log2(np.array(errors[:-1]) / np.array(errors[1:])), errors, ref


# Unguarded steps (the guard would split them differently at each h) need a friction law soft
# enough for the largest step (v_t = 0.5 m/s), and a window that holds the touchdown, a friction
# branch change or a generator reaching omega_max, but no end stop or trunk contact.
SOFT_FRICTION = ContactParameters(mu_s=0.5, mu_d=0.4, v_t=0.5)
CONVERGENCE_CONTROLS = np.array([0.5, 0.1, 0.4, 0.4, 0.0, 0.0])


def test_fourth_order_convergence_through_hunt_crossley_contact():
    p = ElbowModelParameters(hand=SOFT_FRICTION, trunk=SOFT_FRICTION, rate_limit=math.inf)
    row0 = release_from_lean(p, 10.0, phi2=1.0, phi3=0.6)
    steps = (5e-4, 2.5e-4, 1.25e-4, 6.25e-5)
    orders, errors, ref = _observed_orders(p, row0, CONVERGENCE_CONTROLS, 0.975, steps)
    kinds = {e[1] for e in ref.events}
    assert ix.EV_HAND in kinds, "the window must include a touchdown"
    assert kinds & {ix.EV_HAND_STICK, ix.EV_FAST + 2}, "and a friction or a muscle event"
    assert np.all(orders > 3.5) and np.all(orders < 4.6), (orders, errors)


def test_fourth_order_convergence_through_the_papers_contact():
    # The paper's law as printed (adhesive) on the paper's arm (elbow locked). With a free
    # elbow its damping b acts on the light forearm: stiff, only the guard's split steps help.
    p = ElbowModelParameters(contact="paper", ground=GroundParameters(), elbow="locked",
                             rate_limit=math.inf)  # fmt: skip
    row0 = release_from_lean(p, 10.0, phi2=1.0)
    orders, errors, ref = _observed_orders(p, row0, CONVERGENCE_CONTROLS, 1.0,
                                           (2e-3, 1e-3, 5e-4, 2.5e-4))  # fmt: skip
    assert any(e[1] == ix.EV_HAND for e in ref.events), "the window must include a touchdown"
    assert np.all(orders > 3.5) and np.all(orders < 4.6), (orders, errors)


def test_guard_keeps_a_stiff_contact_stable():
    stiff = ContactParameters(k=2e5, c=0.2)
    guarded = ElbowModelParameters(hand=stiff)
    row0 = release_from_lean(guarded, 10.0, phi2=1.0, phi3=0.3)
    ref = reference(guarded, row0, ARREST, 1.1)
    row = _run(guarded, row0, ARREST, 1e-3, 1.1)
    assert row[F.N_STEPS] > 1.3 * 1100, "the guard must have split steps"
    assert row[F.PEAK_HAND_FY] == pytest.approx(ref.peak_hand_fy, rel=1e-3)
    guarded_error = np.abs(_state(row)[:6] - ref.final_state[:6]).max()
    assert guarded_error < 1e-4
    unguarded = ElbowModelParameters(hand=stiff, rate_limit=math.inf)
    row = row0.copy()
    status = ix.advance(unguarded.vector(), row, ARREST, 1e-3, 1100)
    error = np.abs(_state(row)[:6] - ref.final_state[:6]).max()
    assert status == STATUS_NONFINITE or error > 100 * guarded_error, (error, guarded_error)


def test_hand_never_pulled_and_reports_are_consistent():
    p, kwargs, controls, _ = SCENARIOS["lean, free elbow"]
    row = _initial(p, kwargs)
    v = p.vector()
    forces = []
    for _ in range(120):
        ix.advance(v, row, controls, 1e-3, 10)
        forces.append(row[F.HAND_FY])
        assert row[F.HAND_FY] <= row[F.PEAK_HAND_FY] + 1e-9
    assert min(forces) >= 0.0 and max(forces) > 0.0
    assert row[F.N_EVENTS] >= 2


def test_batch_equals_single_rows():
    p, kwargs, controls, _ = SCENARIOS["stumble, free elbow"]
    row0 = _initial(p, kwargs)
    rows = np.stack([row0, row0, row0])
    ctrl = np.stack([controls, 0.5 * controls, np.zeros(6)])
    ix.advance_batch(p.vector(), rows, ctrl, 1e-3, 300)
    for i in range(3):
        single = row0.copy()
        ix.advance(p.vector(), single, ctrl[i], 1e-3, 300)
        np.testing.assert_array_equal(rows[i], single)


def test_non_finite_state_stops_with_a_status():
    row = release_from_lean(DEFAULT, 10.0)
    row[F.DPHI2] = np.nan
    assert ix.advance(DEFAULT.vector(), row, ARREST, 1e-3, 5) == STATUS_NONFINITE


def test_delay_holds_the_excitation_back():
    delayed = ElbowModelParameters(muscles=MuscleParameters(delay=0.03))
    v, v0 = delayed.vector(), DEFAULT.vector()
    row, now = release_from_lean(delayed, 5.0), release_from_lean(DEFAULT, 5.0)
    on = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    for _ in range(3):  # 30 ms
        ix.advance(v, row, on, 1e-3, 10)
        ix.advance(v0, now, on, 1e-3, 10)
    assert row[F.ACT_SHOULDER_FLEXION] == 0.0 < now[F.ACT_SHOULDER_FLEXION]
    ix.advance(v, row, on, 1e-3, 10)
    assert row[F.ACT_SHOULDER_FLEXION] > 0.0
    # ... by exactly the delay: 10 ms of activation after 40 ms equals 10 ms from rest.
    fresh = release_from_lean(DEFAULT, 5.0)
    ix.advance(v0, fresh, on, 1e-3, 10)
    # (equal up to RK4's error: events may split the two runs' steps differently)
    assert row[F.ACT_SHOULDER_FLEXION] == pytest.approx(fresh[F.ACT_SHOULDER_FLEXION], rel=1e-5)


@pytest.mark.parametrize("delay", [0.0235, 0.02351, 0.0299])
def test_delay_off_the_substep_grid_is_exact(delay):
    """A delay that is no whole number of 1-ms substeps acts at its own time, not the substep's:
    40 ms after a command, the activation is that of (40 ms - delay) from rest."""
    delayed = ElbowModelParameters(muscles=MuscleParameters(delay=delay))
    row = release_from_lean(delayed, 5.0)
    on = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    for _ in range(4):  # 40 ms in 1-ms substeps
        ix.advance(delayed.vector(), row, on, 1e-3, 10)
    fresh = release_from_lean(DEFAULT, 5.0)
    n = 200
    ix.advance(DEFAULT.vector(), fresh, on, (0.04 - delay) / n, n)
    # RK4's error at 1 ms is about 2e-5 here; rounding the delay to a substep costs 5e-2.
    assert row[F.ACT_SHOULDER_FLEXION] == pytest.approx(fresh[F.ACT_SHOULDER_FLEXION], rel=1e-4)


def _no_contact_model(**kwargs):
    nothing = ContactParameters(k=0.0, c=0.0, mu_s=0.0, mu_d=0.0)
    return ElbowModelParameters(hand=nothing, trunk=nothing, ranges=JointRanges.free(), **kwargs)


def test_energy_is_conserved_by_the_integrator():
    p = _no_contact_model(chain=ChainParameters(c1=0.0, c2=0.0, c3=0.0))
    row = release_from_lean(p, 6.0, dphi2=3.0, phi3=0.4, dphi3=-4.0)
    c = p.chain.record()

    def energy(r):
        return mechanical_energy(c, r[F.PHI1], r[F.DPHI1], r[F.PHI2], r[F.DPHI2], r[F.PHI3],
                                 r[F.DPHI3])  # fmt: skip

    e0 = energy(row)
    kinetic0 = e0 - mechanical_energy(c, row[F.PHI1], 0, row[F.PHI2], 0, row[F.PHI3], 0)
    assert ix.advance(p.vector(), row, np.zeros(6), 1e-4, 10000) == STATUS_OK
    assert abs(energy(row) - e0) / kinetic0 < 1e-8
    assert row[F.PHI1] < 0.5, "the body must have fallen through the (absent) floor"


def test_locked_elbow_equals_the_papers_consistent_torque_drive():
    from fallenv.physics.paper import integrator as paper_ix
    from fallenv.physics.paper.scenario import Scenario, initial_row, torque_drive_spec
    from fallenv.physics.paper.state import Field as PF

    p = _no_contact_model(elbow="locked")
    scenario = Scenario(ground=GroundParameters(0.0, 0.0, 0.0, 0.0), dynamics="consistent")
    drive = torque_drive_spec(stop_stiffness=0.0, stop_damping=0.0)
    errors = []
    for torque in (0.0, 25.0, -40.0):
        paper = initial_row(scenario, drive)
        paper[[PF.PHI1, PF.PHI2, PF.DPHI1, PF.DPHI2]] = (math.pi / 2 - 0.1, 0.3, -1.0, 2.0)
        ours = release_from_lean(p, math.degrees(0.1), phi2=0.3, dphi1=-1.0, dphi2=2.0)
        controls = np.array([0.0, 0.0, 0.0, 0.0, torque, 0.0])
        for _ in range(100):  # 1 s, in steps fine enough that the two step rules do not matter
            paper_ix.advance(scenario.model.body, drive, paper, torque, 1e-4, 100)
            ix.advance(p.vector(), ours, controls, 1e-4, 100)
        got = ours[[F.PHI1, F.DPHI1, F.PHI2, F.DPHI2]]
        want = paper[[PF.PHI1, PF.DPHI1, PF.PHI2, PF.DPHI2]]
        errors.append(np.abs(got - want).max())
        assert ours[F.PHI3] == 0.0 and ours[F.DPHI3] == 0.0
        assert abs(got[0] - (math.pi / 2 - 0.1)) > 0.5
    assert max(errors) < 1e-8, errors


def test_end_stops_never_pull_and_match_the_shoulders_law_entering():
    st = DEFAULT.ranges.record()
    k, d = st.elbow_stiffness, st.elbow_damping
    from fallenv.physics.paper.shoulder import stop_torque

    for depth in (1e-3, 0.02, 0.1):
        for rate in (-3.0, 0.0, 2.0):
            tau = ix._stop(-depth, rate, st.elbow_low, st.elbow_high, k, d, True, False)
            assert tau >= 0.0, "the low stop only pushes towards flexion"
            if rate <= 0.0:  # moving further in: the same law as the shoulder's stops
                assert tau == pytest.approx(
                    stop_torque(-depth, rate, st.elbow_low, st.elbow_high, k, d)
                )
            high = ix._stop(st.elbow_high + depth, -rate, st.elbow_low, st.elbow_high, k, d,
                            False, True)  # fmt: skip
            assert high <= 0.0
    assert ix._stop(0.5, 1.0, st.elbow_low, st.elbow_high, k, d, False, False) == 0.0
    # Leaving fast: clipped, never pulling the joint back in.
    assert ix._stop(-0.01, 100.0, st.elbow_low, st.elbow_high, k, d, True, False) == 0.0


def test_the_elbow_stop_holds_a_straight_arm_landing():
    p, kwargs, controls, _ = SCENARIOS["lean, free elbow"]
    row = _run(p, _initial(p, kwargs), controls, 1e-3, 1.2)
    assert row[F.TOUCHDOWN_TIME] < 1.2
    assert -math.radians(3.0) < row[F.PHI3] < math.radians(145.0)
