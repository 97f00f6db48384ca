"""The ``info`` of every front end, read out of task rows in one place.

``infos`` gives the keys as arrays over a batch (the vector environments); ``info`` gives one
environment's as Python scalars (the single environment and SB3's per-environment dicts). Both
read the same table of keys, so they cannot drift apart.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fallenv.core.rows import flag
from fallenv.envs.task import Out, TaskField

_flag_scalar = getattr(flag, "py_func", flag)  # the same function, without numba's dispatch cost

_FIELDS = {
    "t": TaskField.T,
    "force_x": TaskField.FX,
    "force_y": TaskField.FY,
    "peak_force_y": TaskField.PEAK_FY,
    "peak_time": TaskField.PEAK_TIME,
    "touchdown_time": TaskField.TOUCHDOWN_TIME,
    "shoulder_torque": TaskField.M2Z,
    "shoulder_stop_torque": TaskField.STOP_TORQUE,
    "phi1": TaskField.PHI1,
    "phi2": TaskField.PHI2,
}
"""Keys copied from a row's fields (SI units)."""
_TIMES = ("peak_time", "touchdown_time")
"""Times of events, +inf until they happen, in every front end alike. Not NaN: Gymnasium's
check_env compares two runs' infos with ==, and NaN != NaN would fail its determinism check;
+inf compares equal, stays a float (no object arrays in vector infos) and orders right
(``touchdown_time <= t`` is False before touchdown)."""
_FLAGS = {
    "in_contact": TaskField.CONTACT,
    "arrested": TaskField.ARRESTED,
    "trunk_impact": TaskField.TRUNK_IMPACT,
}
"""Keys read from a row's flags, as booleans."""
_OUTPUTS = {
    "reward_peak": Out.REWARD_PEAK,
    "reward_impact": Out.REWARD_IMPACT,
    "reward_torque": Out.REWARD_TORQUE,
    "hand_x": Out.HAND_X,
    "hand_y": Out.HAND_Y,
}
"""Keys copied from the step's outputs (rewards are zero after a reset)."""
# ``trunk_impact_speed``: m/s, the shoulder's downward speed at the trunk impact
# (``fallenv.envs.task.shoulder_crossing_speed``), NaN without one: not +inf like the times,
# since it is a measurement that does not exist, not an event still to come; see NoImpactSpeed.


class NoImpactSpeed(np.float64):
    """NaN, the ``trunk_impact_speed`` of an episode without a trunk impact, that compares
    ``==`` to another of its kind.

    Gymnasium's check_env asserts that two runs with one seed give equal infos, comparing
    scalars with ``==`` and arrays with ``np.allclose`` (``data_equivalence``, gymnasium 1.4),
    so a plain NaN (float, numpy scalar or array alike) fails it. Everything else is NaN's:
    ``math.isnan``, ``np.isnan`` and ``x != x`` are True, arithmetic gives plain NaN. A numpy
    scalar, not a float subclass, so that Gymnasium's sync vector env batches it as float64
    (it makes object arrays of unknown types). Vector infos hold a plain NaN.
    """

    def __eq__(self, other: object) -> bool:
        return isinstance(other, NoImpactSpeed) or bool(np.float64.__eq__(self, other))

    __hash__ = np.float64.__hash__


NO_IMPACT_SPEED = NoImpactSpeed(math.nan)
"""``info["trunk_impact_speed"]`` before (and without) a trunk impact (immutable, shared)."""


def _add_derived(values: dict[str, Any], body_weight: float) -> dict[str, Any]:
    """Keys computed from the others (scalars or arrays alike)."""
    peak = values["peak_force_y"]
    values["peak_force_y_per_hand"] = peak / 2.0
    values["peak_body_weights"] = peak / body_weight
    return values


def infos(rows: np.ndarray, out: np.ndarray, body_weight: float) -> dict:
    """The info keys of a batch of task rows (2-D) and their step outputs, as arrays."""
    values: dict[str, Any] = {k: rows[:, i].copy() for k, i in _FIELDS.items()}
    for key in _TIMES:
        values[key][np.isnan(values[key])] = np.inf
    values.update({k: _flag_scalar(rows[:, i]) for k, i in _FLAGS.items()})
    values.update({k: out[:, i].copy() for k, i in _OUTPUTS.items()})
    speed = rows[:, TaskField.TRUNK_IMPACT_SPEED]
    values["trunk_impact_speed"] = np.where(values["trunk_impact"], speed, np.nan)
    return _add_derived(values, body_weight)


def info(row: np.ndarray, out: np.ndarray, body_weight: float) -> dict:
    """The info of one environment (row and outputs 1-D), as Python scalars."""
    r, o = row.tolist(), out.tolist()
    values: dict[str, Any] = {k: r[i] for k, i in _FIELDS.items()}
    for key in _TIMES:
        if values[key] != values[key]:
            values[key] = math.inf
    values.update({k: bool(_flag_scalar(r[i])) for k, i in _FLAGS.items()})
    values.update({k: o[i] for k, i in _OUTPUTS.items()})
    impact = values["trunk_impact"]
    values["trunk_impact_speed"] = r[TaskField.TRUNK_IMPACT_SPEED] if impact else NO_IMPACT_SPEED
    return _add_derived(values, body_weight)
