"""ForwardFall-v0's task on the paper's model: observation, reward and termination kernels.

No Gymnasium here (the observation table is plain data). A task row is the physics row
(``fallenv.physics.paper.state``) followed by ``TASK_FIELDS``. As in dm_control's ``Task`` and
Gymnasium's functional environments, the task is asked separately for the observation, the
reward and the termination; ``task_step`` composes them around one ``advance`` of the physics.
The single and the batched environments both call these kernels, so they agree step for step by
construction.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from fallenv.core.jit import kernel, parallel_kernel, prange
from fallenv.core.rows import as_flag, flag, layout
from fallenv.envs.observation import Observation, observation_bounds
from fallenv.physics.paper.integrator import Drive, advance, refresh_loads
from fallenv.physics.paper.kinematics import hand_position, hand_velocity
from fallenv.physics.paper.parameters import Body
from fallenv.physics.paper.state import PHYSICS_FIELDS, in_contact

TASK_FIELDS: tuple[tuple[str, str], ...] = (
    ("arrest_timer", "s, how long the body has been at rest on its hands"),
    ("arrested", "flag: the fall was arrested"),
    ("trunk_impact", "flag: the trunk reached the ground"),
    ("last_action", "the last action, in [-1, 1]"),
    ("trunk_impact_speed", "m/s, the shoulder's downward speed at the trunk impact (once flagged)"),
)
"""(name, meaning) of the task's fields, after the physics fields of a row."""

TaskField = layout("TaskField", PHYSICS_FIELDS, TASK_FIELDS)
"""Index of every field of a task row: the physics fields keep their indices."""

ROW_SIZE = len(TaskField)

OBSERVATIONS = (
    Observation("cos_phi1", "body 1's angle from the ground (standing: pi/2), cos", "-", -1, 1),
    Observation("sin_phi1", "body 1's angle from the ground, sin", "-", -1, 1),
    Observation("cos_phi2", "shoulder angle, body 1 to the arms (hanging: 0), cos", "-", -1, 1),
    Observation("sin_phi2", "shoulder angle, sin", "-", -1, 1),
    Observation("dphi1", "body 1's angular velocity", "rad/s", -40, 40),
    Observation("dphi2", "shoulder angular velocity", "rad/s", -80, 80),
    Observation("hand_y", "hand height (negative: ground compressed)", "m", -1, 2.5),
    Observation("hand_dy", "hand vertical velocity", "m/s", -20, 20),
    Observation("contact", "1 while the hand is on the ground", "-", 0, 1),
    Observation(
        "anchor_offset", "hand x minus the anchor x0 of (22), 0 off the ground", "m", -1, 1
    ),
    Observation("time_fraction", "t / t_max", "-", 0, 1),
    Observation("peak_body_weights", "running peak of F_y / body weight", "-", 0, 50),
)
"""The observation (float32), each value clipped into its bounds."""
OBS_NAMES = tuple(o.name for o in OBSERVATIONS)
OBS_LOW, OBS_HIGH = observation_bounds(OBSERVATIONS)
OBS_SIZE = len(OBSERVATIONS)

OUTPUTS = ("reward", "reward_peak", "reward_impact", "reward_effort", "terminated", "truncated")
OUTPUTS += ("status", "hand_x", "hand_y")
"""Per-step outputs of ``task_step``, one float each (the hand's position, m, is read out here
so that the front ends need not call a kernel per environment)."""
Out = layout("Out", tuple((name, "") for name in OUTPUTS))
OUT_SIZE = len(Out)


FAILED_ARREST_SPEED = 0.5
"""m/s, trunk impact speed above which an arrest has failed (DeGoede and Ashton-Miller 2003);
impacts slower than it cost only ``impact_penalty``, also with ``impact_penalty_per_speed``."""


class Task(NamedTuple):
    """Constants of the task: the environment's arguments of these names (SI units; see
    ``ForwardFallEnv`` for their meaning), ``n_sub`` and ``body_weight``."""

    max_torque: float
    control_dt: float
    physics_dt: float
    n_sub: int
    t_max: float
    body_weight: float
    impact_penalty: float
    effort_cost_weight: float
    trunk_clearance: float
    arrest_hold: float
    arrest_body_rate: float
    arrest_rate: float
    impact_penalty_per_speed: float
    """body weights per m/s of trunk impact speed above ``FAILED_ARREST_SPEED`` (0: v0's flat
    penalty)."""


@kernel
def _clip(x, low, high):
    return min(max(x, low), high)


@kernel
def observation(body: Body, task: Task, row: np.ndarray, obs: np.ndarray) -> None:
    """Write the observation of a row into ``obs`` (float32, clipped into its bounds)."""
    phi1, dphi1 = row[TaskField.PHI1], row[TaskField.DPHI1]
    phi2, dphi2 = row[TaskField.PHI2], row[TaskField.DPHI2]
    x, y = hand_position(body, phi1, phi2)
    _, dy = hand_velocity(body, phi1, dphi1, phi2, dphi2)
    contact = in_contact(row)
    values = (
        np.cos(phi1),
        np.sin(phi1),
        np.cos(phi2),
        np.sin(phi2),
        dphi1,
        dphi2,
        y,
        dy,
        as_flag(contact),
        (x - row[TaskField.X0]) if contact else 0.0,
        row[TaskField.T] / task.t_max,
        row[TaskField.PEAK_FY] / task.body_weight,
    )
    for i in range(OBS_SIZE):
        obs[i] = _clip(values[i], OBS_LOW[i], OBS_HIGH[i])


@kernel
def trunk_reached_ground(body: Body, task: Task, row: np.ndarray) -> bool:
    """The shoulder (top of body 1, where trunk and head are) is within the clearance."""
    return body.l1 * np.sin(row[TaskField.PHI1]) < task.trunk_clearance


@kernel
def shoulder_crossing_speed(
    body: Body, clearance: float, t0: float, phi1_0: float, dphi1_0: float, row: np.ndarray
) -> float:
    """m/s, the shoulder's downward speed l1 cos(phi1) |phi1'| where its height l1 sin(phi1)
    crossed ``clearance`` in the control step from (t0, phi1_0, phi1_0') to the row's state.

    The height is the cubic Hermite interpolant of its values and rates at both ends of the
    step (exact for a cubic; the shoulder's path is smooth, as the rates are continuous through
    touchdowns), its crossing found by bisection: at a 10 ms step the speed at the step's end
    would overstate the crossing's by up to the shoulder's acceleration times 10 ms.
    """
    phi1, dphi1 = row[TaskField.PHI1], row[TaskField.DPHI1]
    h = row[TaskField.T] - t0
    y0 = body.l1 * np.sin(phi1_0) - clearance
    y1 = body.l1 * np.sin(phi1) - clearance
    if not (h > 0.0 and y0 >= 0.0 > y1):  # no crossing inside the step: the speed at its end
        return max(-body.l1 * np.cos(phi1) * dphi1, 0.0)
    v0 = h * body.l1 * np.cos(phi1_0) * dphi1_0  # rates per unit of s = (t - t0) / h
    v1 = h * body.l1 * np.cos(phi1) * dphi1
    lo, hi = 0.0, 1.0
    for _ in range(60):
        s = 0.5 * (lo + hi)
        s2, s3 = s * s, s * s * s
        y = (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * v0
        y += (3 * s2 - 2 * s3) * y1 + (s3 - s2) * v1
        if y >= 0.0:
            lo = s
        else:
            hi = s
    s = 0.5 * (lo + hi)
    s2 = s * s
    dy = (6 * s2 - 6 * s) * y0 + (3 * s2 - 4 * s + 1) * v0 + (6 * s - 6 * s2) * y1
    dy += (3 * s2 - 2 * s) * v1
    return max(-dy / h, 0.0)  # downward is positive


@kernel
def note_trunk_impact(
    body: Body, task: Task, row: np.ndarray, t0: float, phi1_0: float, dphi1_0: float
) -> None:
    """At the first trunk impact, store its speed (``shoulder_crossing_speed``) in the row."""
    if not had_trunk_impact(row) and trunk_reached_ground(body, task, row):
        row[TaskField.TRUNK_IMPACT_SPEED] = shoulder_crossing_speed(
            body, task.trunk_clearance, t0, phi1_0, dphi1_0, row
        )


@kernel
def impact_penalty(task: Task, speed: float) -> float:
    """Body weights, the penalty of a trunk impact at ``speed`` (m/s): ``impact_penalty`` plus
    ``impact_penalty_per_speed`` per m/s above ``FAILED_ARREST_SPEED``."""
    if task.impact_penalty_per_speed == 0.0:
        return task.impact_penalty  # ForwardFall-v0: flat, the speed plays no part
    excess = max(speed - FAILED_ARREST_SPEED, 0.0)
    return task.impact_penalty + task.impact_penalty_per_speed * excess


@kernel
def is_arrested(row: np.ndarray) -> bool:
    """Whether the fall has been arrested (at rest on the hands for the hold time)."""
    return flag(row[TaskField.ARRESTED])


@kernel
def had_trunk_impact(row: np.ndarray) -> bool:
    """Whether the trunk has reached the ground."""
    return flag(row[TaskField.TRUNK_IMPACT])


@kernel
def update_task_state(body: Body, task: Task, row: np.ndarray) -> bool:
    """After a physics advance: note a trunk impact, run the arrest timer; returns the impact."""
    impact = trunk_reached_ground(body, task, row)
    if impact:
        row[TaskField.TRUNK_IMPACT] = 1.0
    at_rest = (
        in_contact(row)
        and abs(row[TaskField.DPHI1]) < task.arrest_body_rate
        and abs(row[TaskField.DPHI2]) < task.arrest_rate
        and not impact
    )
    timer = row[TaskField.ARREST_TIMER] + task.control_dt if at_rest else 0.0
    row[TaskField.ARREST_TIMER] = timer
    if timer >= task.arrest_hold - 1e-9:
        row[TaskField.ARRESTED] = 1.0
    return impact


@kernel
def reward(
    task: Task, prescribed: bool, row: np.ndarray, prev_peak: float, action: float, impact: bool
) -> tuple[float, float, float]:
    """(reward_peak, reward_impact, reward_effort) of the step that led to ``row``.

    reward_peak = -(increase of the running peak of F_y) / W; the impact penalty
    (``impact_penalty``, growing with the impact speed in ForwardFall-v1) and the effort cost
    apply in action mode only (with the prescribed arm the action is ignored).
    """
    reward_peak = -(row[TaskField.PEAK_FY] - prev_peak) / task.body_weight
    if prescribed:
        return reward_peak, 0.0, 0.0
    reward_impact = -impact_penalty(task, row[TaskField.TRUNK_IMPACT_SPEED]) if impact else 0.0
    return reward_peak, reward_impact, -task.effort_cost_weight * action * action


@kernel
def termination(task: Task, prescribed: bool, row: np.ndarray, impact: bool) -> tuple[bool, bool]:
    """(terminated, truncated): action mode ends at trunk impact or arrest; both at t_max."""
    terminated = not prescribed and (impact or is_arrested(row))
    truncated = not terminated and row[TaskField.T] >= task.t_max - 1e-9
    return terminated, truncated


@kernel
def task_step(
    body: Body,
    drive: Drive,
    task: Task,
    row: np.ndarray,
    action: float,
    obs: np.ndarray,
    out: np.ndarray,
) -> None:
    """Advance one control period under ``action`` in [-1, 1] and score it into ``out``."""
    torque = 0.0 if drive.prescribed else action * task.max_torque
    row[TaskField.LAST_ACTION] = action
    prev_peak = row[TaskField.PEAK_FY]
    t0, phi1_0, dphi1_0 = row[TaskField.T], row[TaskField.PHI1], row[TaskField.DPHI1]
    out[Out.STATUS] = advance(body, drive, row, torque, task.physics_dt, task.n_sub)
    note_trunk_impact(body, task, row, t0, phi1_0, dphi1_0)
    impact = update_task_state(body, task, row)
    reward_peak, reward_impact, reward_effort = reward(
        task, drive.prescribed, row, prev_peak, action, impact
    )
    terminated, truncated = termination(task, drive.prescribed, row, impact)
    out[Out.REWARD_PEAK] = reward_peak
    out[Out.REWARD_IMPACT] = reward_impact
    out[Out.REWARD_EFFORT] = reward_effort
    out[Out.REWARD] = reward_peak + reward_impact + reward_effort
    out[Out.TERMINATED] = as_flag(terminated)
    out[Out.TRUNCATED] = as_flag(truncated)
    out[Out.HAND_X], out[Out.HAND_Y] = hand_position(body, row[TaskField.PHI1], row[TaskField.PHI2])
    observation(body, task, row, obs)


@kernel
def task_reset(body: Body, task: Task, row: np.ndarray, obs: np.ndarray, out: np.ndarray) -> None:
    """The observation and outputs of a freshly reset row: no reward, nothing ended yet."""
    out[:] = 0.0
    out[Out.HAND_X], out[Out.HAND_Y] = hand_position(body, row[TaskField.PHI1], row[TaskField.PHI2])
    observation(body, task, row, obs)


def pack(body: Body, drive: Drive, task: Task) -> np.ndarray:
    """The constants of a step as one float64 vector, for the entry kernels below (``unpack``
    rebuilds the records inside compiled code). Numba types a record argument field by field
    on every call from Python, about 4 us each: three of them cost more than the physics of a
    small batch's step, an array costs nothing."""
    return np.array([*body, *drive, *task], dtype=np.float64)


_BODY, _DRIVE = len(Body._fields), len(Drive._fields)
PACKED_SIZE = _BODY + _DRIVE + len(Task._fields)


@kernel
def unpack(c: np.ndarray) -> tuple[Body, Drive, Task]:
    """The records of a ``pack`` vector (inside compiled code: a few nanoseconds)."""
    d, t = _BODY, _BODY + _DRIVE
    body = Body(c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10])
    drive = Drive(c[d] > 0.5, c[d + 1], c[d + 2], c[d + 3], c[d + 4])
    task = Task(c[t], c[t + 1], c[t + 2], int(c[t + 3]), c[t + 4], c[t + 5], c[t + 6],
                c[t + 7], c[t + 8], c[t + 9], c[t + 10], c[t + 11], c[t + 12])  # fmt: skip
    return body, drive, task


@kernel
def task_step_packed(
    consts: np.ndarray, row: np.ndarray, action: float, obs: np.ndarray, out: np.ndarray
) -> None:
    """``task_step`` with its constants as a ``pack`` vector (the front ends' entry)."""
    body, drive, task = unpack(consts)
    task_step(body, drive, task, row, action, obs, out)


@kernel
def loads_packed(consts: np.ndarray, row: np.ndarray) -> None:
    """``refresh_loads`` at zero torque (a fresh row's loads) with a ``pack`` vector."""
    body, drive, _ = unpack(consts)
    refresh_loads(body, drive, row, 0.0)


@kernel
def task_reset_packed(
    consts: np.ndarray, row: np.ndarray, obs: np.ndarray, out: np.ndarray
) -> None:
    """``task_reset`` with its constants as a ``pack`` vector."""
    body, _, task = unpack(consts)
    task_reset(body, task, row, obs, out)


@parallel_kernel
def task_step_batch(
    consts: np.ndarray,
    rows: np.ndarray,
    actions: np.ndarray,
    obs: np.ndarray,
    out: np.ndarray,
) -> None:
    """``task_step`` for every row, in parallel (``consts``: a ``pack`` vector)."""
    for i in prange(rows.shape[0]):
        # Unpacked per row: a record captured by the parallel loop fails numba's parfor lowering.
        body, drive, task = unpack(consts)
        task_step(body, drive, task, rows[i], actions[i], obs[i], out[i])
