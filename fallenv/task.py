"""The fall-arrest task on top of the physics: reward, termination and observation kernels.

No Gymnasium here. One state row holds the physics (``fallenv.integrator`` layout) followed by
the task's own fields; ``task_step`` advances one control period and scores it. The single and
the batched environments both call these kernels, so they agree step for step by construction.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from fallenv import integrator as ix
from fallenv._jit import kernel, parallel_kernel, prange
from fallenv.kinematics import hand_position, hand_velocity

# Task fields, after the physics fields of a row.
ARREST_TIMER = ix.ROW_SIZE  # s, how long the body has been at rest on its hands
ARRESTED = ix.ROW_SIZE + 1
TRUNK_IMPACT = ix.ROW_SIZE + 2
LAST_ACTION = ix.ROW_SIZE + 3
ROW_SIZE = ix.ROW_SIZE + 4

# Observation layout (float32). Bounds are in ``OBS_LOW`` / ``OBS_HIGH``.
OBS_NAMES = (
    "cos_phi1",
    "sin_phi1",
    "cos_phi2",
    "sin_phi2",
    "dphi1",
    "dphi2",
    "hand_y",
    "hand_dy",
    "contact",
    "anchor_offset",
    "time_fraction",
    "peak_body_weights",
)
OBS_HIGH = np.array([1, 1, 1, 1, 40, 80, 2.5, 20, 1, 1, 1, 50], dtype=np.float32)
OBS_LOW = np.array([-1, -1, -1, -1, -40, -80, -1, -20, 0, -1, 0, 0], dtype=np.float32)
OBS_SIZE = len(OBS_NAMES)

# Per-step outputs of ``task_step``.
OUT_REWARD, OUT_PEAK, OUT_IMPACT, OUT_TORQUE = 0, 1, 2, 3
OUT_TERMINATED, OUT_TRUNCATED, OUT_STATUS = 4, 5, 6
OUT_SIZE = 7


class Task(NamedTuple):
    """Constants of the task (SI units; see ``ForwardFallEnv`` for their meaning)."""

    action_mode: bool
    max_torque: float
    control_dt: float
    physics_dt: float
    n_sub: int
    t_max: float
    body_weight: float
    impact_penalty: float
    torque_cost_weight: float
    trunk_clearance: float
    arrest_hold: float
    arrest_dphi1: float
    arrest_dphi2: float


@kernel
def _clip(x, low, high):
    return min(max(x, low), high)


@kernel
def observe(m, task: Task, row, obs) -> None:
    """Write the observation of a row into ``obs`` (float32, clipped into its bounds)."""
    phi1, dphi1, phi2, dphi2 = row[ix.PHI1], row[ix.DPHI1], row[ix.PHI2], row[ix.DPHI2]
    x, y = hand_position(m, phi1, phi2)
    _, dy = hand_velocity(m, phi1, dphi1, phi2, dphi2)
    contact = row[ix.CONTACT]
    values = (
        np.cos(phi1),
        np.sin(phi1),
        np.cos(phi2),
        np.sin(phi2),
        dphi1,
        dphi2,
        y,
        dy,
        contact,
        (x - row[ix.X0]) if contact > 0.5 else 0.0,
        row[ix.T] / task.t_max,
        row[ix.PEAK_FY] / task.body_weight,
    )
    for i in range(OBS_SIZE):
        obs[i] = _clip(values[i], OBS_LOW[i], OBS_HIGH[i])


@kernel
def trunk_reached_ground(m, task: Task, row) -> bool:
    """The shoulder (top of body 1, where trunk and head are) is within the clearance."""
    return m.l1 * np.sin(row[ix.PHI1]) < task.trunk_clearance


@kernel
def task_step(base, drive, task: Task, row, action: float, obs, out) -> None:
    """Advance one control period under ``action`` in [-1, 1] and score it into ``out``."""
    m = ix._scenario_model(base, row)
    torque = action * task.max_torque if task.action_mode else 0.0
    row[LAST_ACTION] = action
    prev_peak = row[ix.PEAK_FY]
    status = ix.advance(base, drive, row, torque, task.physics_dt, task.n_sub)
    out[OUT_STATUS] = status
    reward_peak = -(row[ix.PEAK_FY] - prev_peak) / task.body_weight
    reward_torque = -task.torque_cost_weight * action * action if task.action_mode else 0.0
    impact = trunk_reached_ground(m, task, row)
    if impact:
        row[TRUNK_IMPACT] = 1.0
    at_rest = (
        row[ix.CONTACT] > 0.5
        and abs(row[ix.DPHI1]) < task.arrest_dphi1
        and abs(row[ix.DPHI2]) < task.arrest_dphi2
        and not impact
    )
    row[ARREST_TIMER] = row[ARREST_TIMER] + task.control_dt if at_rest else 0.0
    if row[ARREST_TIMER] >= task.arrest_hold - 1e-9:
        row[ARRESTED] = 1.0
    reward_impact = 0.0
    terminated = False
    if task.action_mode:
        if impact:
            reward_impact = -task.impact_penalty
            terminated = True
        elif row[ARRESTED] > 0.5:
            terminated = True
    out[OUT_PEAK] = reward_peak
    out[OUT_IMPACT] = reward_impact
    out[OUT_TORQUE] = reward_torque
    out[OUT_REWARD] = reward_peak + reward_impact + reward_torque
    out[OUT_TERMINATED] = 1.0 if terminated else 0.0
    out[OUT_TRUNCATED] = 1.0 if (not terminated and row[ix.T] >= task.t_max - 1e-9) else 0.0
    observe(m, task, row, obs)


@parallel_kernel
def task_step_batch(base, drive, task: Task, rows, actions, obs, out) -> None:
    """``task_step`` for every row, in parallel."""
    for i in prange(rows.shape[0]):
        task_step(base, drive, task, rows[i], actions[i], obs[i], out[i])


@kernel
def observe_row(base, task: Task, row, obs) -> None:
    observe(ix._scenario_model(base, row), task, row, obs)
