"""The ``info`` of every front end, read out of task rows by one table per model.

An ``InfoTable`` says where each key comes from: a row field, a time that is +inf until it
happens, a flag, a bit of a modes field, a field that is NaN until something happened, a step
output. ``info`` gives one environment's keys as Python scalars (the single environment, SB3's
per-environment dicts), ``infos`` a batch's as arrays in one compiled pass (the vector
environments); both read the same table, so they cannot drift apart. Every table also gives the
running peak's per-hand and body-weight figures and the trunk's impact speed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fallenv.core.jit import kernel

NOT_YET = math.inf
"""What an event's time reads before the event: +inf, in every front end. Not NaN: Gymnasium's
check_env compares two runs' infos with ==, and NaN != NaN would fail its determinism check;
+inf compares equal, stays a float (no object arrays in vector infos) and orders right
(``touchdown_time <= t`` is False before touchdown)."""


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

# Where a float key comes from (``_fill``'s codes).
_VALUE, _TIME, _OUTPUT, _SPEED, _PER_HAND, _BODY_WEIGHTS = range(6)
# Where a boolean key comes from.
_FLAG, _BIT, _HAPPENED = range(3)


@dataclass(frozen=True)
class InfoTable:
    """Where each info key of a model's environments comes from (row and output indices)."""

    values: Mapping[str, int]
    """key -> row field, as it is (SI units)."""
    times: tuple[str, ...]
    """keys of ``values`` that are events' times: NaN in the row, ``NOT_YET`` in the info."""
    outputs: Mapping[str, int]
    """key -> step output (rewards are zero after a reset)."""
    peak: int
    """row field of the running peak of F_y (both hands): the keys peak_force_y_per_hand and
    peak_body_weights."""
    impact: tuple[int, str]
    """(row field of the trunk's impact speed, boolean key that says there was one): the key
    trunk_impact_speed, NaN without an impact (``NO_IMPACT_SPEED`` in the single env)."""
    flags: Mapping[str, int] = field(default_factory=dict)
    """key -> row flag field (stored 0.0 / 1.0)."""
    bits: Mapping[str, tuple[int, int]] = field(default_factory=dict)
    """key -> (row field of modes, bit)."""
    happened: Mapping[str, int] = field(default_factory=dict)
    """key -> row field that is NaN until an event: True once it is not."""
    aliases: Mapping[str, str] = field(default_factory=dict)
    """deprecated key -> the key whose value it repeats (kept for one release)."""

    def __post_init__(self) -> None:
        floats = [(k, _VALUE, i) for k, i in self.values.items()]
        floats = [(k, _TIME if k in self.times else c, i) for k, c, i in floats]
        floats += [(k, _OUTPUT, i) for k, i in self.outputs.items()]
        floats += [("trunk_impact_speed", _SPEED, self.impact[0])]
        floats += [("peak_force_y_per_hand", _PER_HAND, self.peak)]
        floats += [("peak_body_weights", _BODY_WEIGHTS, self.peak)]
        bools = [(k, _FLAG, i, 0) for k, i in self.flags.items()]
        bools += [(k, _BIT, i, bit) for k, (i, bit) in self.bits.items()]
        bools += [(k, _HAPPENED, i, 0) for k, i in self.happened.items()]
        names = [f[0] for f in floats] + [b[0] for b in bools]
        if len(set(names)) != len(names) or self.impact[1] not in names:
            raise ValueError(f"info keys must be unique and name {self.impact[1]!r}: {names}")
        gate = names.index(self.impact[1]) - len(floats)
        setattr_ = object.__setattr__
        # The single environment's info, read per step: (key, index) pairs, looped over directly.
        setattr_(self, "_values", tuple(self.values.items()))
        setattr_(self, "_flags", tuple(self.flags.items()))
        setattr_(self, "_bits", tuple((k, i, bit) for k, (i, bit) in self.bits.items()))
        setattr_(self, "_happened", tuple(self.happened.items()))
        setattr_(self, "_outputs", tuple(self.outputs.items()))
        setattr_(self, "_aliases", tuple(self.aliases.items()))
        setattr_(self, "_float_keys", tuple(f[0] for f in floats))
        setattr_(self, "_bool_keys", tuple(b[0] for b in bools))
        setattr_(self, "_float_codes", np.array([f[1:] for f in floats], dtype=np.int64))
        setattr_(self, "_bool_codes", np.array([b[1:] for b in bools], dtype=np.int64))
        setattr_(self, "_gate", gate)

    def info(self, row: np.ndarray, out: np.ndarray, body_weight: float) -> dict[str, Any]:
        """The info of one environment (row and outputs 1-D), as Python scalars."""
        r, o = row.tolist(), out.tolist()
        values: dict[str, Any] = {k: r[i] for k, i in self._values}
        for key in self.times:
            if values[key] != values[key]:
                values[key] = NOT_YET
        for k, i in self._flags:
            values[k] = r[i] > 0.5
        for k, i, bit in self._bits:
            values[k] = (int(r[i]) >> bit) & 1 == 1
        for k, i in self._happened:
            values[k] = r[i] == r[i]
        for k, i in self._outputs:
            values[k] = o[i]
        speed, gate = self.impact
        values["trunk_impact_speed"] = r[speed] if values[gate] else NO_IMPACT_SPEED
        peak = r[self.peak]
        values["peak_force_y_per_hand"] = peak / 2.0
        values["peak_body_weights"] = peak / body_weight
        for old, new in self._aliases:
            values[old] = values[new]
        return values

    def infos(self, rows: np.ndarray, out: np.ndarray, body_weight: float) -> dict[str, Any]:
        """The info keys of a batch of rows (2-D) and their outputs, as arrays (rows of two
        fresh arrays, filled by one compiled call: a numpy operation per key cost more than
        the physics of a step of small batches)."""
        n = rows.shape[0]
        values = np.empty((len(self._float_keys), n))
        flags = np.empty((len(self._bool_keys), n), dtype=np.bool_)
        _fill(rows, out, float(body_weight), self._float_codes, self._bool_codes, self._gate,
              values, flags)  # fmt: skip
        result = {**dict(zip(self._float_keys, values, strict=True)),
                  **dict(zip(self._bool_keys, flags, strict=True))}  # fmt: skip
        for old, new in self.aliases.items():
            result[old] = result[new].copy()
        return result


@kernel
def _fill(rows, out, body_weight, float_codes, bool_codes, gate, values, flags):
    """Every info key of a batch in one pass (``InfoTable``'s codes: kind, index[, bit])."""
    for e in range(rows.shape[0]):
        for k in range(bool_codes.shape[0]):
            kind, i, bit = bool_codes[k, 0], bool_codes[k, 1], bool_codes[k, 2]
            if kind == _FLAG:
                flags[k, e] = rows[e, i] > 0.5
            elif kind == _BIT:
                flags[k, e] = (int(rows[e, i]) >> bit) & 1 == 1
            else:
                flags[k, e] = not np.isnan(rows[e, i])
        for k in range(float_codes.shape[0]):
            kind, i = float_codes[k, 0], float_codes[k, 1]
            v = out[e, i] if kind == _OUTPUT else rows[e, i]
            if kind == _TIME and np.isnan(v):
                v = NOT_YET
            elif kind == _SPEED and not flags[gate, e]:
                v = np.nan
            elif kind == _PER_HAND:
                v = v / 2.0
            elif kind == _BODY_WEIGHTS:
                v = v / body_weight
            values[k, e] = v
