"""What adding a model costs: a toy model defined in this one file, through the same
specification as the built-in models, and the whole contract suite passing on it.

The toy: one rigid link (legs to head) pivoting at the feet, falling forward from a lean; an
ankle torque is the action; its top meets the spring-damper ground of (22)-(24) (the core's
``ground_force``). Its integrator is made of the core's pieces: RK4's increment, the guard's
even pieces, the Illinois location of touchdown and lift-off, the running peak of the force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
import pytest
from contract_suite import ContractSuite, EnvCase

from fallenv.core.contact import Ground, ground_force
from fallenv.core.events import illinois_guess, illinois_update
from fallenv.core.jit import kernel, parallel_kernel, prange
from fallenv.core.peaks import note_contact_sample, start_contact_samples
from fallenv.core.rk4 import even_pieces, rk4_increment
from fallenv.core.rows import STATUS_NONFINITE, as_flag, flag, fresh_row, layout
from fallenv.core.table1 import UPRIGHT_PHI1
from fallenv.envs.arguments import (
    ARREST_HOLD,
    ARREST_RATE,
    CONTROL_DT,
    EFFORT_COST_WEIGHT,
    IMPACT_PENALTY,
    INITIAL_LEAN_DEG,
    PHYSICS_DT,
    T_MAX,
    Argument,
    Number,
    Range,
    by_name,
    make_config,
)
from fallenv.envs.info import InfoTable
from fallenv.envs.observation import Observation, observation_bounds
from fallenv.envs.registration import register_spec
from fallenv.envs.single import FallEnv
from fallenv.envs.spec import Engine, FallScenario, FallSpec
from fallenv.envs.vector import FallVectorEnv
from fallenv.render import Frame

# --- physics: the link, its row, its integrator --------------------------------------------------


class Link(NamedTuple):
    """The link (SI units): mass, length, feet to centre of mass, inertia about the feet."""

    m: float = 70.0
    l: float = 1.6  # noqa: E741
    a: float = 0.9
    I_feet: float = 70.0 * (0.3 * 1.6) ** 2 + 70.0 * 0.9**2
    g: float = 9.81


LINK = Link()
Row = layout("ToyRow", tuple((n, "") for n in (
    "t", "phi", "dphi", "contact", "x0", "kx", "ky", "bx", "by", "fx", "fy", "peak_fy",
    "peak_time", "sample_a_t", "sample_a_fy", "sample_b_t", "sample_b_fy", "touchdown_time",
    "impact_speed", "status", "arrest_timer", "arrested", "impact",
)))  # fmt: skip
_PEAK = (Row.PEAK_FY, Row.PEAK_TIME, Row.SAMPLE_A_T, Row.SAMPLE_A_FY, Row.SAMPLE_B_T,
         Row.SAMPLE_B_FY)  # fmt: skip


@kernel
def _top(c, phi, dphi):
    return c.l * np.cos(phi), c.l * np.sin(phi), -c.l * np.sin(phi) * dphi, c.l * np.cos(phi) * dphi


@kernel
def _ground(row):
    return Ground(row[Row.KX], row[Row.KY], row[Row.BX], row[Row.BY], False)


@kernel
def _accel(c, row, phi, dphi, torque, contact, x0):
    x, y, dx, dy = _top(c, phi, dphi)
    fx, fy = ground_force(_ground(row), x, y, dx, dy, x0, contact)
    return (torque - c.m * c.g * c.a * np.cos(phi) + x * fy - y * fx) / c.I_feet, fx, fy


@kernel
def _rk4(c, row, phi, dphi, h, torque, contact, x0):
    k1p, k1v = dphi, _accel(c, row, phi, dphi, torque, contact, x0)[0]
    k2p = dphi + 0.5 * h * k1v
    k2v = _accel(c, row, phi + 0.5 * h * k1p, k2p, torque, contact, x0)[0]
    k3p = dphi + 0.5 * h * k2v
    k3v = _accel(c, row, phi + 0.5 * h * k2p, k3p, torque, contact, x0)[0]
    k4p = dphi + h * k3v
    k4v = _accel(c, row, phi + h * k3p, k4p, torque, contact, x0)[0]
    w = h / 6.0
    return phi + rk4_increment(w, k1p, k2p, k3p, k4p), dphi + rk4_increment(w, k1v, k2v, k3v, k4v)


@kernel
def _substep(c, row, torque, h):
    """One substep: guarded pieces, touchdown and lift-off located (Illinois)."""
    t, phi, dphi = row[Row.T], row[Row.PHI], row[Row.DPHI]
    contact, x0 = flag(row[Row.CONTACT]), row[Row.X0]
    m_top = c.I_feet / (c.l * c.l)  # kg, the link's inertia seen at its top
    rate = np.sqrt(row[Row.KY] / m_top) + row[Row.BY] / m_top
    remaining = h
    for _ in range(64):
        if remaining <= 0.0:
            break
        piece = even_pieces(remaining, rate, 0.5) if contact else remaining
        p, v = _rk4(c, row, phi, dphi, piece, torque, contact, x0)
        y_end = _top(c, p, v)[1]
        if (y_end < 0.0) == contact:
            t, phi, dphi, remaining = t + piece, p, v, remaining - piece
            if contact:
                note_contact_sample(
                    row, t, _accel(c, row, phi, dphi, torque, contact, x0)[2], _PEAK
                )
            continue
        lo, hi, g_lo, g_hi, side = 0.0, piece, _top(c, phi, dphi)[1], y_end, 0
        for _ in range(100):
            if hi - lo < 1e-10:
                break
            tau = illinois_guess(lo, hi, g_lo, g_hi)
            g = _top(c, *_rk4(c, row, phi, dphi, tau, torque, contact, x0))[1]
            lo, hi, g_lo, g_hi, side = illinois_update(lo, hi, g_lo, g_hi, side, tau, g,
                                                       (g < 0.0) != contact)  # fmt: skip
        phi, dphi = _rk4(c, row, phi, dphi, hi, torque, contact, x0)
        t, remaining, contact = t + hi, remaining - hi, not contact
        if contact:
            x, _, _, dy = _top(c, phi, dphi)
            x0 = x
            if np.isnan(row[Row.TOUCHDOWN_TIME]):
                row[Row.TOUCHDOWN_TIME] = t
                row[Row.IMPACT_SPEED] = -dy
            start_contact_samples(row, t, _accel(c, row, phi, dphi, torque, True, x0)[2], _PEAK)
    row[Row.T], row[Row.PHI], row[Row.DPHI] = t, phi, dphi
    row[Row.CONTACT], row[Row.X0] = as_flag(contact), x0
    if not (np.isfinite(phi) and np.isfinite(dphi)):
        row[Row.STATUS] = STATUS_NONFINITE


@kernel
def _loads(c, row, torque):
    _, fx, fy = _accel(c, row, row[Row.PHI], row[Row.DPHI], torque, flag(row[Row.CONTACT]),
                       row[Row.X0])  # fmt: skip
    row[Row.FX], row[Row.FY] = fx, fy


# --- the task: observation, reward, termination --------------------------------------------------

OBSERVATIONS = (
    Observation("cos_phi", "the link's angle from the ground, cos", "-", -1, 1),
    Observation("sin_phi", "the link's angle from the ground, sin", "-", -1, 1),
    Observation("dphi", "the link's angular velocity", "rad/s", -40, 40),
    Observation("top_y", "the top's height", "m", -1, 2),
    Observation("contact", "1 while the top is on the ground", "-", 0, 1),
    Observation("time_fraction", "t / t_max", "-", 0, 1),
    Observation("peak_body_weights", "running peak of F_y / body weight", "-", 0, 50),
)
OBS_LOW, OBS_HIGH = observation_bounds(OBSERVATIONS)
Out = layout("ToyOut", tuple((n, "") for n in (
    "reward", "reward_peak", "reward_impact", "reward_effort", "terminated", "truncated",
    "status",
)))  # fmt: skip


class Task(NamedTuple):
    max_torque: float
    physics_dt: float
    n_sub: int
    control_dt: float
    t_max: float
    body_weight: float
    impact_penalty: float
    effort_cost_weight: float
    arrest_hold: float
    arrest_rate: float


@kernel
def _observe(c, task, row, obs):
    phi, dphi = row[Row.PHI], row[Row.DPHI]
    values = (np.cos(phi), np.sin(phi), dphi, _top(c, phi, dphi)[1], row[Row.CONTACT],
              row[Row.T] / task.t_max, row[Row.PEAK_FY] / task.body_weight)  # fmt: skip
    for i in range(len(values)):
        obs[i] = min(max(values[i], OBS_LOW[i]), OBS_HIGH[i])


@kernel
def task_step(c, task, row, action, obs, out):
    prev_peak, landed = row[Row.PEAK_FY], not np.isnan(row[Row.TOUCHDOWN_TIME])
    for _ in range(task.n_sub):
        _substep(c, row, action * task.max_torque, task.physics_dt)
        if row[Row.STATUS] != 0:
            break
    _loads(c, row, action * task.max_torque)
    impact = not landed and not np.isnan(row[Row.TOUCHDOWN_TIME])
    if impact:
        row[Row.IMPACT] = 1.0
    at_rest = flag(row[Row.CONTACT]) and abs(row[Row.DPHI]) < task.arrest_rate
    row[Row.ARREST_TIMER] = row[Row.ARREST_TIMER] + task.control_dt if at_rest else 0.0
    if row[Row.ARREST_TIMER] >= task.arrest_hold - 1e-9:
        row[Row.ARRESTED] = 1.0
    out[Out.REWARD_PEAK] = -(row[Row.PEAK_FY] - prev_peak) / task.body_weight
    speed = row[Row.IMPACT_SPEED] if impact else 0.0
    out[Out.REWARD_IMPACT] = -task.impact_penalty * speed / 0.5
    out[Out.REWARD_EFFORT] = -task.effort_cost_weight * action * action
    out[Out.REWARD] = out[Out.REWARD_PEAK] + out[Out.REWARD_IMPACT] + out[Out.REWARD_EFFORT]
    terminated = flag(row[Row.ARRESTED])
    out[Out.TERMINATED] = as_flag(terminated)
    out[Out.TRUNCATED] = as_flag(not terminated and row[Row.T] >= task.t_max - 1e-9)
    out[Out.STATUS] = row[Row.STATUS]
    _observe(c, task, row, obs)


@kernel
def task_reset(c, task, row, obs, out):
    out[:] = 0.0
    _observe(c, task, row, obs)


@parallel_kernel
def task_step_batch(c, task, rows, actions, obs, out):
    for i in prange(rows.shape[0]):
        task_step(c, task, rows[i], actions[i], obs[i], out[i])


# --- the specification ---------------------------------------------------------------------------

ARGUMENTS = (
    Argument("v0", 0.0, Range(0.0, 3.0), "m/s, the top's speed at the start"),
    Argument("ground_stiffness", 20000.0, Range(0.0, 1e6), "N/m, the ground's k"),
    Argument("ground_damping", 1000.0, Range(0.0, 1e5), "N s/m, the ground's b"),
    Argument("max_torque", 50.0, Number(0.0, 500.0, low_open=True), "N m at action 1"),
    T_MAX,
    CONTROL_DT,
    PHYSICS_DT,
    INITIAL_LEAN_DEG,
    IMPACT_PENALTY,
    EFFORT_COST_WEIGHT,
    ARREST_HOLD,
    replace(ARREST_RATE, doc="rad/s, the link slower than this is at rest"),
)
ToyConfig = make_config("ToyConfig", ARGUMENTS, module=__name__)


@dataclass(frozen=True)
class ToyScenario(FallScenario):
    v0: float
    ground_stiffness: float
    ground_damping: float


class ToyEngine(Engine):
    rows = Row
    outputs = Out
    info_table = InfoTable(
        values={
            "t": Row.T,
            "force_x": Row.FX,
            "force_y": Row.FY,
            "peak_force_y": Row.PEAK_FY,
            "peak_time": Row.PEAK_TIME,
            "touchdown_time": Row.TOUCHDOWN_TIME,
            "phi": Row.PHI,
        },  # fmt: skip
        times=("peak_time", "touchdown_time"),
        flags={"in_contact": Row.CONTACT, "arrested": Row.ARRESTED, "trunk_impact": Row.IMPACT},
        outputs={
            "reward_peak": Out.REWARD_PEAK,
            "reward_impact": Out.REWARD_IMPACT,
            "reward_effort": Out.REWARD_EFFORT,
        },  # fmt: skip
        peak=Row.PEAK_FY,
        impact=(Row.IMPACT_SPEED, "trunk_impact"),
    )

    def __init__(self, config):
        super().__init__(config)
        self.body_weight = LINK.m * LINK.g
        self.task = by_name(Task, config, n_sub=config.n_sub, body_weight=self.body_weight)

    def start(self, scenario, row, params):
        k, b = scenario.ground_stiffness, scenario.ground_damping
        values = {"phi": UPRIGHT_PHI1 - math.radians(self.config.initial_lean_deg),
                  "dphi": -scenario.v0 / LINK.l, "kx": k, "ky": k, "bx": b, "by": b}  # fmt: skip
        nan = ("touchdown_time", "impact_speed", "peak_time", "sample_a_t", "sample_a_fy",
               "sample_b_t", "sample_b_fy")  # fmt: skip
        row[:] = fresh_row(Row, nan, values)
        _loads(LINK, row, 0.0)

    def refresh(self, row, params, obs, out):
        task_reset(LINK, self.task, row, obs, out)

    def step(self, row, params, action, obs, out):
        task_step(LINK, self.task, row, action, obs, out)

    def step_batch(self, rows, params, actions, obs, out):
        task_step_batch(LINK, self.task, rows, actions, obs, out)

    def frame(self, row, params, label):
        phi = row[Row.PHI]
        return Frame(joints=((LINK.l * math.cos(phi), LINK.l * math.sin(phi)),),
                     force_x=row[Row.FX], force_y=row[Row.FY], t=row[Row.T],
                     in_contact=bool(flag(row[Row.CONTACT])), peak_force_y=row[Row.PEAK_FY],
                     body_weight=self.body_weight, label=label)  # fmt: skip


SPEC = FallSpec(
    name="ToyFall",
    ids={"ToyFall-v0": {}},
    config=ToyConfig,
    scenario=ToyScenario,
    engine=ToyEngine,
    observations=OBSERVATIONS,
    action_size=1,
    doc="A one-link body falling onto the ground (a test's toy).\n\n## Arguments\n{arguments}\n",
    module=__name__,
)


class ToyFallEnv(FallEnv):
    fall_spec = SPEC


class ToyFallVectorEnv(FallVectorEnv):
    fall_spec = SPEC


register_spec(SPEC)

# --- the contract suite, and that the toy falls as a link should ---------------------------------


@pytest.fixture(params=[EnvCase("ToyFall-v0"), EnvCase("ToyFall-v0", {"v0": (0.0, 2.0)})],
                ids=str)  # fmt: skip
def case(request) -> EnvCase:
    return request.param


class TestToyModel(ContractSuite):
    """The whole contract suite, on a model defined in this file alone."""


def test_the_toy_conserves_energy_in_free_fall_and_lands():
    """Without torque and before touchdown, the link's energy stays what it was (RK4 to 1e-9
    J); then its top lands at the speed that energy gives."""
    env = ToyFallEnv(effort_cost_weight=0.0)
    env.reset(seed=0)
    c = LINK

    def energy(row):
        return 0.5 * c.I_feet * row[Row.DPHI] ** 2 + c.m * c.g * c.a * math.sin(row[Row.PHI])

    e0 = energy(env.row)
    while True:
        _, _, terminated, truncated, info = env.step(np.zeros(1, np.float32))
        if info["in_contact"] or terminated or truncated:
            break
        assert energy(env.row) == pytest.approx(e0, rel=1e-8)
    assert info["trunk_impact"] and math.isfinite(info["touchdown_time"])
    # at touchdown the top is at y = 0, phi = 0: all of e0 - m g a sin(0) is kinetic
    expected = c.l * math.sqrt(2 * e0 / c.I_feet)
    assert info["trunk_impact_speed"] == pytest.approx(expected, rel=1e-6)
