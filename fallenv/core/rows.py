"""Named rows: a simulation's whole state in one float64 array, indexed by name.

A model lists its fields once as ``(name, meaning)`` pairs; ``layout`` numbers them into an
``IntEnum`` (``row[Field.PHI1]``: a compile-time constant for numba), so a batch of simulations
is a 2-D array stepped row by row in compiled code and the single and batched environments run
the same arithmetic. A task appends its own fields after the model's with the same function.

Flags are stored as 0.0 and 1.0 and read through ``flag``; the ``status`` field of every row is
``STATUS_OK`` until its state becomes non-finite. ``flat_layout`` names the leaves of a nested
record of parameters, so a model whose kernels take its parameters as one flat vector (cheaper
for numba to type than a nested record) still reads every value by name.
"""

from __future__ import annotations

import typing
from collections.abc import Iterable, Mapping
from enum import IntEnum

import numpy as np

from fallenv.core.jit import kernel

Fields = tuple[tuple[str, str], ...]
"""(name, meaning) of each field of a row, in order."""

STATUS_OK = 0
"""The ``status`` field of a row whose state stayed finite."""
STATUS_NONFINITE = 1
"""The ``status`` field of a row whose state became non-finite (or diverged)."""


def layout(name: str, *groups: Fields) -> type[IntEnum]:
    """An ``IntEnum`` of the upper-cased field names of ``groups``, numbered in order from 0."""
    names = [field.upper() for group in groups for field, _ in group]
    if len(set(names)) != len(names):
        raise ValueError(f"{name}: duplicate field names in {names}")
    return IntEnum(name, [(n, i) for i, n in enumerate(names)])


def fresh_row(
    fields: type[IntEnum], nan: Iterable[str] = (), values: Mapping[str, float] | None = None
) -> np.ndarray:
    """A row of ``fields``: the ``nan`` fields NaN (events that have not happened), ``values``
    set by name, everything else zero."""
    row = np.zeros(len(fields))
    for name in nan:
        row[fields[name.upper()]] = np.nan
    for name, value in (values or {}).items():
        row[fields[name.upper()]] = value
    return row


@kernel
def flag(value: float | np.ndarray) -> bool | np.ndarray:
    """A flag field as a boolean (flags are stored as 0.0 and 1.0; works on arrays too)."""
    return value > 0.5


@kernel
def as_flag(value: bool) -> float:
    """A boolean as the float a flag field stores."""
    return 1.0 if value else 0.0


def flat_layout(name: str, record: type, lengths: Mapping[str, int] | None = None) -> type[IntEnum]:
    """An ``IntEnum`` naming the leaves of a nested ``NamedTuple`` type in field order.

    A field whose type is itself a NamedTuple contributes its leaves with its name as a prefix
    (``hand.k`` is ``HAND_K``); a tuple of floats ``lengths[field]`` long contributes
    ``FIELD_0``, ``FIELD_1``, ...; every other field is one float. ``flatten`` lays a record out
    in the same order, so ``vector[P.HAND_K]`` reads ``record.hand.k``.
    """
    lengths = dict(lengths or {})
    names: list[str] = []

    def walk(kind: type, prefix: str) -> None:
        hints = typing.get_type_hints(kind)
        for field in kind._fields:
            full = f"{prefix}{field}"
            sub = hints.get(field)
            if isinstance(sub, type) and issubclass(sub, tuple) and hasattr(sub, "_fields"):
                walk(sub, f"{full}_")
            elif field in lengths:
                names.extend(f"{full}_{i}" for i in range(lengths.pop(field)))
            else:
                names.append(full)

    walk(record, "")
    if lengths:
        raise ValueError(f"{name}: no tuple fields {sorted(lengths)} in {record.__name__}")
    return layout(name, tuple((n, "") for n in names))


def flatten(record: tuple) -> list[float]:
    """The floats of a nested record in field order (booleans as 0.0 / 1.0): the order of
    ``flat_layout``."""
    values: list[float] = []
    for value in record:
        if isinstance(value, tuple):
            values.extend(flatten(value))
        else:
            values.append(float(value))
    return values
