"""The fall-arrest task on the elbow model: observation, reward and termination kernels.

No Gymnasium here. A task row is the elbow model's state row (``fallenv.physics.elbow.state``)
followed by ``TASK_FIELDS``; ``task_step`` advances the physics one control period under the
agent's action (two net activations, or the four muscle groups' excitations: ``ACTUATIONS``) and
scores it, the single and the batched environments both call it.

The reward has the structure of ``ForwardFall-v0``'s: the increase of the running peak of the
hands' vertical force in body weights, an effort cost, and a trunk-impact penalty, here growing
with the torso's speed at impact (DeGoede & Ashton-Miller 2003 count a torso impact faster than
0.5 m/s as a failed arrest), so that the hands slowing the trunk pays even when they cannot stop
it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from fallenv.core.jit import kernel, parallel_kernel, prange
from fallenv.core.rows import as_flag, flag, layout
from fallenv.envs.observation import Observation, observation_bounds
from fallenv.physics.elbow.integrator import EV_CHEST, EV_HAND, EV_HEAD, _advance, is_on
from fallenv.physics.elbow.kinematics import (
    absolute_rates,
    body1_point,
    hand_point,
    hand_point_velocity,
    trig,
)
from fallenv.physics.elbow.model import unpack
from fallenv.physics.elbow.state import ELBOW_FIELDS, HISTORY_FIELDS

TASK_FIELDS: tuple[tuple[str, str], ...] = (
    ("arrest_timer", "s, how long the body has been at rest on its hands or trunk"),
    ("arrested", "flag: the fall was arrested"),
    ("failed_arrest", "flag: the torso landed faster than failed_speed"),
    ("last_shoulder", "the last action's shoulder net excitation (flexors - extensors)"),
    ("last_elbow", "the last action's elbow net excitation (flexors - extensors)"),
)
"""(name, meaning) of the task's fields, after the elbow model's fields of a row."""

TaskField = layout("ElbowTaskField", ELBOW_FIELDS, HISTORY_FIELDS, TASK_FIELDS)
"""Index of every field of a task row: the physics fields keep their indices."""

ROW_SIZE = len(TaskField)

OBSERVATIONS = (
    Observation("cos_phi1", "body 1's angle from the ground (standing: pi/2), cos", "-", -1, 1),
    Observation("sin_phi1", "body 1's angle from the ground, sin", "-", -1, 1),
    Observation("cos_phi2", "shoulder angle, body 1 to the upper arms, cos", "-", -1, 1),
    Observation("sin_phi2", "shoulder angle, sin", "-", -1, 1),
    Observation("phi3", "elbow flexion (straight: 0)", "rad", -1, 3),
    Observation("dphi1", "body 1's angular velocity", "rad/s", -40, 40),
    Observation("dphi2", "shoulder angular velocity", "rad/s", -80, 80),
    Observation("dphi3", "elbow angular velocity", "rad/s", -80, 80),
    Observation("act_shoulder_flexion", "activation of the shoulder flexors", "-", 0, 1),
    Observation("act_shoulder_extension", "activation of the shoulder extensors", "-", 0, 1),
    Observation("act_elbow_flexion", "activation of the elbow flexors", "-", 0, 1),
    Observation("act_elbow_extension", "activation of the elbow extensors", "-", 0, 1),
    Observation("hand_y", "hand (wrist) height", "m", -1, 2.5),
    Observation("hand_dy", "hand vertical velocity", "m/s", -20, 20),
    Observation("hand_contact", "1 while the hands are on the floor", "-", 0, 1),
    Observation("chest_y", "height of the lower of chest and face", "m", -1, 2.5),
    Observation("trunk_contact", "1 while chest or face is on the floor", "-", 0, 1),
    Observation("time_fraction", "t / t_max", "-", 0, 1),
    Observation("peak_body_weights", "running peak of the hands' F_y / body weight", "-", 0, 50),
)
"""The observation (float32), each value clipped into its bounds."""
OBS_NAMES = tuple(o.name for o in OBSERVATIONS)
OBS_LOW, OBS_HIGH = observation_bounds(OBSERVATIONS)
OBS_SIZE = len(OBSERVATIONS)

OUTPUTS = ("reward", "reward_peak", "reward_impact", "reward_effort", "terminated", "truncated")
OUTPUTS += ("status", "hand_x", "hand_y", "elbow_x", "elbow_y")
"""Per-step outputs of ``task_step``, one float each."""
Out = layout("ElbowOut", tuple((name, "") for name in OUTPUTS))
OUT_SIZE = len(Out)


ACTUATIONS = ("net", "excitations")
"""``net``: two values, the shoulder's and the elbow's net activation (a positive value excites
the flexors, a negative one the extensors, never both); ``excitations``: four values, one per
muscle group, excitation = (a + 1) / 2, so that agonist and antagonist can co-contract."""

ACTION_SIZES = {"net": 2, "excitations": 4}
"""Values of an action, by actuation."""


class Task(NamedTuple):
    """Constants of the task: the environment's arguments of these names (SI units; see
    ``ForwardFallElbowEnv`` for their meaning), ``n_sub``, ``body_weight`` and
    ``failed_speed`` (DeGoede & Ashton-Miller's 0.5 m/s)."""

    control_dt: float
    physics_dt: float
    n_sub: int
    t_max: float
    body_weight: float
    impact_penalty: float
    failed_speed: float
    effort_cost_weight: float
    arrest_hold: float
    arrest_body_rate: float
    arrest_rate: float
    elbow_locked: bool
    four_excitations: bool
    """The action gives the four excitations (``actuation="excitations"``), not two net
    activations."""
    reaction_time: float
    """s, every excitation is held at zero in the control steps that start before this."""
    unarrested_penalty: float
    """body weights charged on the last step of an episode without an arrest (a failed arrest,
    or t_max reached)."""


@kernel
def _clip(x, low, high):
    return min(max(x, low), high)


@kernel
def _points(params, row):
    """(hand x, y, hand vy, elbow x, y, chest y) of a row."""
    m = unpack(params)
    c, pts = m.chain, m.points
    tr = trig(row[TaskField.PHI1], row[TaskField.PHI2], row[TaskField.PHI3])
    w1, w2, w3 = absolute_rates(row[TaskField.DPHI1], row[TaskField.DPHI2], row[TaskField.DPHI3])
    hx, hy = hand_point(c, tr)
    _, hvy = hand_point_velocity(c, tr, w1, w2, w3)
    ex = c.l1 * tr[1] + c.l2 * tr[3]
    ey = c.l1 * tr[0] + c.l2 * tr[2]
    _, chest_y = body1_point(tr, pts.chest_d, pts.chest_e)
    _, head_y = body1_point(tr, pts.head_d, pts.head_e)
    return hx, hy, hvy, ex, ey, min(chest_y, head_y)


@kernel
def trunk_in_contact(row: np.ndarray) -> bool:
    """Whether the chest or the head is on the floor."""
    modes = int(row[TaskField.MODES])
    return is_on(modes, EV_CHEST) or is_on(modes, EV_HEAD)


@kernel
def hand_in_contact(row: np.ndarray) -> bool:
    """Whether the hands are on the floor."""
    return is_on(int(row[TaskField.MODES]), EV_HAND)


@kernel
def observation(params: np.ndarray, task: Task, row: np.ndarray, obs: np.ndarray) -> None:
    """Write the observation of a row into ``obs`` (float32, clipped into its bounds)."""
    _, hy, hvy, _, _, chest_y = _points(params, row)
    phi1, phi2 = row[TaskField.PHI1], row[TaskField.PHI2]
    values = (
        np.cos(phi1),
        np.sin(phi1),
        np.cos(phi2),
        np.sin(phi2),
        row[TaskField.PHI3],
        row[TaskField.DPHI1],
        row[TaskField.DPHI2],
        row[TaskField.DPHI3],
        row[TaskField.ACT_SHOULDER_FLEXION],
        row[TaskField.ACT_SHOULDER_EXTENSION],
        row[TaskField.ACT_ELBOW_FLEXION],
        row[TaskField.ACT_ELBOW_EXTENSION],
        hy,
        hvy,
        as_flag(hand_in_contact(row)),
        chest_y,
        as_flag(trunk_in_contact(row)),
        row[TaskField.T] / task.t_max,
        row[TaskField.PEAK_HAND_FY] / task.body_weight,
    )
    for i in range(OBS_SIZE):
        obs[i] = _clip(values[i], OBS_LOW[i], OBS_HIGH[i])


@kernel
def excitations(task: Task, a0: float, a1: float, a2: float, a3: float) -> tuple:
    """The model's six controls of an action: excitations of the shoulder flexors, shoulder
    extensors, elbow flexors and elbow extensors, then zero external torques.

    Net actuation (a0, a1; a2, a3 unused): a positive shoulder value excites the shoulder
    flexors, a negative one the extensors (likewise at the elbow: positive flexes). Four
    excitations: e_k = (a_k + 1) / 2. With the elbow locked its muscles stay unexcited.
    """
    a0, a1 = _clip(a0, -1.0, 1.0), _clip(a1, -1.0, 1.0)
    if task.four_excitations:
        e0, e1 = 0.5 * (a0 + 1.0), 0.5 * (a1 + 1.0)
        e2, e3 = 0.5 * (_clip(a2, -1.0, 1.0) + 1.0), 0.5 * (_clip(a3, -1.0, 1.0) + 1.0)
    else:
        e0, e1, e2, e3 = max(a0, 0.0), max(-a0, 0.0), max(a1, 0.0), max(-a1, 0.0)
    if task.elbow_locked:
        e2, e3 = 0.0, 0.0
    return e0, e1, e2, e3, 0.0, 0.0


@kernel
def update_task_state(task: Task, row: np.ndarray, impact_before: bool) -> float:
    """After a physics advance: note a failed arrest, run the arrest timer. Returns the torso's
    impact speed (m/s) if the trunk first touched during this step, else 0."""
    speed = 0.0
    if not impact_before and not np.isnan(row[TaskField.TRUNK_IMPACT_TIME]):
        speed = max(row[TaskField.TRUNK_IMPACT_SPEED], 0.0)
        if speed > task.failed_speed:
            row[TaskField.FAILED_ARREST] = 1.0
    supported = hand_in_contact(row) or trunk_in_contact(row)
    rate = task.arrest_rate
    at_rest = (
        supported
        and abs(row[TaskField.DPHI1]) < task.arrest_body_rate
        and abs(row[TaskField.DPHI2]) < rate
        and abs(row[TaskField.DPHI3]) < rate
        and not flag(row[TaskField.FAILED_ARREST])
    )
    timer = row[TaskField.ARREST_TIMER] + task.control_dt if at_rest else 0.0
    row[TaskField.ARREST_TIMER] = timer
    if timer >= task.arrest_hold - 1e-9:
        row[TaskField.ARRESTED] = 1.0
    return speed


@kernel
def reward(
    task: Task, row: np.ndarray, prev_peak: float, effort: float, impact_speed: float
) -> tuple[float, float, float]:
    """(reward_peak, reward_impact, reward_effort) of the step that led to ``row``.

    reward_peak = -(increase of the running peak of the hands' F_y) / W; reward_impact =
    -impact_penalty x (torso impact speed / failed_speed) on the step the trunk first touches
    (so impact_penalty body weights at the failed-arrest line, more the faster it lands);
    reward_effort = -effort_cost_weight x ``effort`` (``effort_of``).
    """
    reward_peak = -(row[TaskField.PEAK_HAND_FY] - prev_peak) / task.body_weight
    reward_impact = -task.impact_penalty * impact_speed / task.failed_speed
    return reward_peak, reward_impact, -task.effort_cost_weight * effort


@kernel
def effort_of(task: Task, a0: float, a1: float, u: tuple) -> float:
    """The squared action: a0^2 + a1^2 of net activations (the elbow's 0 when locked), the sum
    of the four squared excitations of ``u`` (``excitations``) otherwise."""
    if task.four_excitations:
        return u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + u[3] * u[3]
    return a0 * a0 + a1 * a1


@kernel
def termination(task: Task, row: np.ndarray) -> tuple[bool, bool]:
    """(terminated, truncated): ends at an arrest or a failed arrest; truncated at t_max."""
    terminated = flag(row[TaskField.ARRESTED]) or flag(row[TaskField.FAILED_ARREST])
    truncated = not terminated and row[TaskField.T] >= task.t_max - 1e-9
    return terminated, truncated


@kernel
def _outputs(params, task, row, out, obs):
    hx, hy, _, ex, ey, _ = _points(params, row)
    out[Out.HAND_X], out[Out.HAND_Y] = hx, hy
    out[Out.ELBOW_X], out[Out.ELBOW_Y] = ex, ey
    observation(params, task, row, obs)


@kernel
def task_step(
    params: np.ndarray,
    task: Task,
    row: np.ndarray,
    a0: float,
    a1: float,
    a2: float,
    a3: float,
    obs: np.ndarray,
    out: np.ndarray,
) -> None:
    """Advance one control period under the action (a0, a1: net activations; or a0..a3: the
    four excitations, ``ACTUATIONS``) and score it into ``out``.

    ``params``: the model's ``ElbowModelParameters.vector()`` (its ground patched per episode).
    """
    if task.elbow_locked and not task.four_excitations:
        a1 = 0.0
    u = excitations(task, a0, a1, a2, a3)
    reacting = row[TaskField.T] < task.reaction_time - 1e-12
    if reacting:
        u = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    row[TaskField.LAST_SHOULDER], row[TaskField.LAST_ELBOW] = u[0] - u[1], u[2] - u[3]
    prev_peak = row[TaskField.PEAK_HAND_FY]
    if np.isnan(prev_peak):
        prev_peak = 0.0
    impact_before = not np.isnan(row[TaskField.TRUNK_IMPACT_TIME])
    controls = np.array(u)
    out[Out.STATUS] = _advance(unpack(params), row, controls, task.physics_dt, task.n_sub)
    speed = update_task_state(task, row, impact_before)
    effort = 0.0 if reacting else effort_of(task, a0, a1, u)
    reward_peak, reward_impact, reward_effort = reward(task, row, prev_peak, effort, speed)
    terminated, truncated = termination(task, row)
    # Not arrested, by a fast trunk landing or by never coming to rest before t_max: the same
    # price, a step at the failed-arrest line that the continuous impact term does not make.
    if truncated or (terminated and flag(row[TaskField.FAILED_ARREST])):
        reward_impact -= task.unarrested_penalty
    out[Out.REWARD_PEAK] = reward_peak
    out[Out.REWARD_IMPACT] = reward_impact
    out[Out.REWARD_EFFORT] = reward_effort
    out[Out.REWARD] = reward_peak + reward_impact + reward_effort
    out[Out.TERMINATED] = as_flag(terminated)
    out[Out.TRUNCATED] = as_flag(truncated)
    _outputs(params, task, row, out, obs)


@kernel
def task_reset(
    params: np.ndarray, task: Task, row: np.ndarray, obs: np.ndarray, out: np.ndarray
) -> None:
    """The observation and outputs of a freshly reset row: no reward, nothing ended yet."""
    out[:] = 0.0
    _outputs(params, task, row, out, obs)


@parallel_kernel
def task_step_batch(
    params: np.ndarray,
    task: Task,
    rows: np.ndarray,
    actions: np.ndarray,
    obs: np.ndarray,
    out: np.ndarray,
) -> None:
    """``task_step`` for every row, in parallel (``params``: one model vector per row;
    ``actions``: (n, 2) net activations or (n, 4) excitations)."""
    four = actions.shape[1] == 4
    for i in prange(rows.shape[0]):
        a2 = actions[i, 2] if four else 0.0
        a3 = actions[i, 3] if four else 0.0
        task_step(params[i], task, rows[i], actions[i, 0], actions[i, 1], a2, a3, obs[i], out[i])
