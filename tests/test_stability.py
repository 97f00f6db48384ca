"""Stable, accurate stepping over every accepted setting (property-based, hypothesis).

Each drawn setting is simulated by the fixed-step integrator the package uses (with its adaptive
split of stiff steps) and by the independent adaptive reference (``solve_ivp``, Radau, rtol
1e-10): peak F_y must agree to 1e-3 relative (or a thousandth of a body weight, 0.67 N, for
peaks of a few newtons) and touchdown to 1e-3 s. The comparison stops at a
trunk impact (the shoulder within 0.15 m of the ground): the paper's model has no trunk contact,
so after it the body passes through the floor and nothing is a result of the model any more.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import fallenv
from fallenv.core.rk4 import MAX_DT
from fallenv.envs import ForwardFallEnv
from fallenv.physics.paper.reference import reference
from fallenv.physics.paper.scenario import SCENARIO_LIMITS

SCALE = int(os.environ.get("FALLENV_STABILITY_SCALE", "1"))
"""Multiplies the number of drawn settings (CI: 1; a thorough local run: 10 or more)."""
TRUNK_CLEARANCE = 0.15  # m, as ForwardFall-v0's default trunk_clearance
RTOL_PEAK = 1e-3
ATOL_PEAK = 1e-3 * fallenv.BodyParameters().weight  # N: a thousandth of a body weight
ATOL_TOUCHDOWN = 1e-3  # s


def _log_uniform(name: str) -> st.SearchStrategy[float]:
    """Values of a scale parameter over its whole accepted range, every decade alike, and 0."""
    low, high, _ = SCENARIO_LIMITS[name]
    bottom = max(low, high * 1e-5)
    decades = st.floats(math.log10(bottom), math.log10(high))
    return st.one_of(st.just(low), decades.map(lambda e: min(10.0**e, high)))


SETTINGS = {
    "arm_angle_deg": st.floats(*SCENARIO_LIMITS["arm_angle_deg"][:2]),
    "v0": st.floats(*SCENARIO_LIMITS["v0"][:2]),
    "lam": _log_uniform("lam").filter(lambda x: x > 0.0),
    "ground_stiffness": _log_uniform("ground_stiffness"),
    "ground_damping": _log_uniform("ground_damping"),
    "dynamics": st.sampled_from(["paper", "consistent"]),
    "adhesive": st.booleans(),
}


def _trunk_impact_time(tr) -> float:
    """s, the first sample with the shoulder within TRUNK_CLEARANCE of the ground (inf if none)."""
    b = tr.scenario.body
    low = np.flatnonzero(b.l1 * np.sin(tr.phi1) < TRUNK_CLEARANCE)
    return float(tr.t[low[0]]) if low.size else math.inf


def _agree(peak, touchdown, ref) -> None:
    assert peak == pytest.approx(ref.peak_force_y, rel=RTOL_PEAK, abs=ATOL_PEAK)
    if math.isnan(ref.touchdown_time):
        assert math.isnan(touchdown)
    else:
        assert touchdown == pytest.approx(ref.touchdown_time, abs=ATOL_TOUCHDOWN)


@settings(max_examples=40 * SCALE, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(**SETTINGS, dt=st.floats(1e-4, MAX_DT))
# Found by hypothesis: a fast prescribed arm (lam t < 20 for 0.2 s) on a soft ground without
# damping, 4 ms steps: at h lam <= 0.5 (then 0.25) the force at the end was 1.6e-3 (1.1e-3) low;
# ARM_LIMIT is now 0.125.
@example(
    arm_angle_deg=0.0, v0=0.0, lam=97.07097505469802, ground_stiffness=3264.722449513617,
    ground_damping=0.0, dynamics="paper", adhesive=False, dt=0.004077119006934612,
)  # fmt: skip
@example(
    arm_angle_deg=47.0, v0=0.0, lam=100.0, ground_stiffness=10000.0, ground_damping=0.0,
    dynamics="paper", adhesive=False, dt=0.00390625,
)  # fmt: skip
@pytest.mark.slow
def test_simulate_agrees_with_the_reference_over_the_accepted_space(dt, **kwargs):
    t_max = 0.6
    tr = fallenv.simulate(**kwargs, t_max=t_max, dt=dt)
    # Events within the touchdown tolerance of the trunk impact belong to the impact.
    t_end = min(t_max, _trunk_impact_time(tr) - ATOL_TOUCHDOWN)
    if t_end <= 0.0:
        return
    if t_end < t_max:
        tr = fallenv.simulate(**kwargs, t_max=t_end, dt=dt)
    ref = reference(tr.scenario, t_max=t_end, rtol=1e-10, atol=1e-12, method="Radau")
    _agree(tr.peak_force_y, tr.touchdown_time, ref)


@settings(max_examples=8 * SCALE, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    **SETTINGS,
    physics_dt=st.sampled_from([1e-3, 2e-3, 2.5e-3, 5e-3]),
    seed=st.integers(0, 2**31 - 1),
)
# Found by hypothesis: the arm reaches its end stop at 21 rad/s just before touchdown. The located
# entry lands exactly on the stop (depth 0), where the step-size limit did not yet count the arm
# as in the stop; one 4.8 ms RK4 step then crossed the stiff stop and moved touchdown by 2.5 ms.
# At a slightly higher v0 the arm was 0.2 mrad short of the stop: one 5 ms step held the entry and
# the bounce out, both ends outside the stop (now the approach limits the step).
@example(
    arm_angle_deg=0.0, v0=0.5390625, lam=1.0, ground_stiffness=0.0, ground_damping=0.0,
    dynamics="consistent", adhesive=False, physics_dt=0.005, seed=176,
)  # fmt: skip
@example(
    arm_angle_deg=0.0, v0=0.5396808370371354, lam=1.0, ground_stiffness=0.0, ground_damping=0.0,
    dynamics="consistent", adhesive=False, physics_dt=0.005, seed=176,
)  # fmt: skip
@pytest.mark.slow
def test_action_mode_agrees_with_the_reference_over_the_accepted_space(
    physics_dt, seed, arm_angle_deg, lam, **kwargs
):
    """Random actions, held over each 10 ms control step; the reference is solved step by step
    under the same torques (the torque drive, end stops included)."""
    env = ForwardFallEnv(**kwargs, physics_dt=physics_dt, t_max=0.6, effort_cost_weight=0.0)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    start, peak, touchdown = env.state, 0.0, math.nan
    ref_peak, ref_touchdown = 0.0, math.nan
    while True:
        a = float(rng.uniform(-1.0, 1.0))
        _, _, terminated, truncated, info = env.step(np.array([a], np.float32))
        torque = a * env.config.max_torque
        seg = reference(
            env.scenario, t_max=info["t"], drive=env.config.drive(),
            torque=lambda t, s, u=torque: u, start=start, rtol=1e-10, atol=1e-12, method="Radau",
        )  # fmt: skip
        start = seg.end
        ref_peak = max(ref_peak, seg.peak_force_y)
        if math.isnan(ref_touchdown):
            ref_touchdown = seg.touchdown_time
        peak = info["peak_force_y"]
        touchdown = info["touchdown_time"] if math.isfinite(info["touchdown_time"]) else math.nan
        if terminated or truncated:
            break

    class _Ref:
        peak_force_y, touchdown_time = ref_peak, ref_touchdown

    _agree(peak, touchdown, _Ref)
