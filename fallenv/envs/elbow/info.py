"""The ``info`` of every ``ForwardFallElbow-v0`` front end, read out of task rows in one place.

As ``fallenv.envs.info``: ``infos`` gives the keys as arrays over a batch, ``info`` one
environment's as Python scalars, both from the same tables.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fallenv.core.jit import kernel
from fallenv.core.rows import flag
from fallenv.envs.elbow.task import Out, TaskField
from fallenv.envs.info import NO_IMPACT_SPEED
from fallenv.physics.elbow.integrator import EV_CHEST, EV_HAND, EV_HEAD

_flag_scalar = getattr(flag, "py_func", flag)

NOT_YET = math.inf
"""What an event's time reads before the event: +inf, in every front end (not NaN, which
Gymnasium's check_env would see as a non-deterministic info: it compares with ==)."""

_FIELDS = {
    "t": TaskField.T,
    "force_x": TaskField.HAND_FX,
    "force_y": TaskField.HAND_FY,
    "peak_force_y": TaskField.PEAK_HAND_FY,
    "peak_time": TaskField.PEAK_TIME,
    "touchdown_time": TaskField.TOUCHDOWN_TIME,
    "trunk_impact_time": TaskField.TRUNK_IMPACT_TIME,
    "phi1": TaskField.PHI1,
    "phi2": TaskField.PHI2,
    "phi3": TaskField.PHI3,
    "shoulder_torque": TaskField.MUSCLE_SHOULDER,
    "elbow_torque": TaskField.MUSCLE_ELBOW,
    "shoulder_stop_torque": TaskField.STOP_SHOULDER,
    "elbow_stop_torque": TaskField.STOP_ELBOW,
}
"""Keys copied from a row's fields (SI units; forces on both hands)."""
_NOT_YET = ("peak_time", "touchdown_time", "trunk_impact_time")
_FLAGS = {"arrested": TaskField.ARRESTED, "failed_arrest": TaskField.FAILED_ARREST}
_OUTPUTS = {
    "reward_peak": Out.REWARD_PEAK,
    "reward_impact": Out.REWARD_IMPACT,
    "reward_effort": Out.REWARD_EFFORT,
    "hand_x": Out.HAND_X,
    "hand_y": Out.HAND_Y,
}
_MODES = {"in_contact": EV_HAND, "chest_contact": EV_CHEST, "head_contact": EV_HEAD}
"""Keys read from the row's contact modes, as booleans."""


def _add_derived(values: dict[str, Any], body_weight: float) -> dict[str, Any]:
    peak = values["peak_force_y"]
    values["peak_force_y_per_hand"] = peak / 2.0
    values["peak_body_weights"] = peak / body_weight
    return values


_FLOAT_KEYS = (*_FIELDS, "trunk_impact_speed", *_OUTPUTS,
               "peak_force_y_per_hand", "peak_body_weights")  # fmt: skip
_BOOL_KEYS = ("trunk_impact", *_FLAGS, *_MODES)
_FIELD_COLUMNS = tuple(int(i) for i in _FIELDS.values())
_NOT_YET_KEYS = tuple(list(_FIELDS).index(k) for k in _NOT_YET)
_FLAG_COLUMNS = tuple(int(i) for i in _FLAGS.values())
_OUTPUT_COLUMNS = tuple(int(i) for i in _OUTPUTS.values())
_MODE_BITS = tuple(_MODES.values())


@kernel
def _fill(rows, out, body_weight, values, flags):
    """Every info key of a batch in one pass: floats into ``values``, booleans into ``flags``
    (rows in the order of ``_FLOAT_KEYS`` and ``_BOOL_KEYS``)."""
    nf = len(_FIELD_COLUMNS)
    for e in range(rows.shape[0]):
        for k in range(nf):
            values[k, e] = rows[e, _FIELD_COLUMNS[k]]
        for k in _NOT_YET_KEYS:
            if np.isnan(values[k, e]):
                values[k, e] = NOT_YET
        values[nf, e] = rows[e, TaskField.TRUNK_IMPACT_SPEED]  # NaN without an impact
        for k in range(len(_OUTPUT_COLUMNS)):
            values[nf + 1 + k, e] = out[e, _OUTPUT_COLUMNS[k]]
        peak = rows[e, TaskField.PEAK_HAND_FY]
        values[nf + 1 + len(_OUTPUT_COLUMNS), e] = peak / 2.0
        values[nf + 2 + len(_OUTPUT_COLUMNS), e] = peak / body_weight
        flags[0, e] = not np.isnan(rows[e, TaskField.TRUNK_IMPACT_TIME])
        for k in range(len(_FLAG_COLUMNS)):
            flags[1 + k, e] = rows[e, _FLAG_COLUMNS[k]] > 0.5
        modes = int(rows[e, TaskField.MODES])
        for k in range(len(_MODE_BITS)):
            flags[1 + len(_FLAG_COLUMNS) + k, e] = (modes >> _MODE_BITS[k]) & 1 == 1


def infos(rows: np.ndarray, out: np.ndarray, body_weight: float) -> dict:
    """The info keys of a batch of task rows (2-D) and their step outputs, as arrays (rows of
    two fresh arrays, filled by one compiled call: a numpy operation per key cost more than
    the physics of a step of small batches)."""
    n = rows.shape[0]
    values = np.empty((len(_FLOAT_KEYS), n))
    flags = np.empty((len(_BOOL_KEYS), n), dtype=np.bool_)
    _fill(rows, out, float(body_weight), values, flags)
    return {**dict(zip(_FLOAT_KEYS, values, strict=True)),
            **dict(zip(_BOOL_KEYS, flags, strict=True))}  # fmt: skip


def info(row: np.ndarray, out: np.ndarray, body_weight: float) -> dict:
    """The info of one environment (row and outputs 1-D), as Python scalars."""
    r, o = row.tolist(), out.tolist()
    values: dict[str, Any] = {k: r[i] for k, i in _FIELDS.items()}
    impact = r[TaskField.TRUNK_IMPACT_TIME] == r[TaskField.TRUNK_IMPACT_TIME]
    for key in _NOT_YET:
        if values[key] != values[key]:
            values[key] = NOT_YET
    values["trunk_impact"] = bool(impact)
    # NaN without an impact, as in ForwardFall-v1, in the form check_env accepts.
    values["trunk_impact_speed"] = r[TaskField.TRUNK_IMPACT_SPEED] if impact else NO_IMPACT_SPEED
    values.update({k: bool(_flag_scalar(r[i])) for k, i in _FLAGS.items()})
    modes = int(r[TaskField.MODES])
    values.update({k: bool((modes >> bit) & 1) for k, bit in _MODES.items()})
    values.update({k: o[i] for k, i in _OUTPUTS.items()})
    return _add_derived(values, body_weight)
