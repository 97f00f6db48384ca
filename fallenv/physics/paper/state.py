"""The state row: one float64 array per simulation, its layout generated from one list of names.

A simulation's whole state (time, angles, contact mode, scenario parameters, running peak, the
last contact event) is one row, so a batch of environments is a 2-D array stepped row by row in
compiled code, and the single and batched environments run exactly the same arithmetic. The
layout is ``PHYSICS_FIELDS`` in order (``fallenv.core.rows.layout``); the task appends its own
fields after them (``fallenv.envs.paper.task.TASK_FIELDS``). Kernels index rows by name
(``row[Field.PHI1]``), and flags are read through ``flag`` and the named kernels below, never by
comparing floats in place.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from fallenv.core.jit import kernel
from fallenv.core.rows import STATUS_OK, flag, layout

PHYSICS_FIELDS: tuple[tuple[str, str], ...] = (
    ("t", "s, time"),
    ("phi1", "rad, body 1's angle from the +x axis"),
    ("dphi1", "rad/s"),
    ("phi2", "rad, shoulder angle from body 1 to body 2"),
    ("dphi2", "rad/s"),
    ("contact", "flag: the hand is in contact (y < 0), the mode of (24)"),
    ("x0", "m, anchor of the horizontal spring (22)"),
    ("kx", "N/m, ground of this scenario, (22)-(23)"),
    ("ky", "N/m"),
    ("bx", "N s/m"),
    ("by", "N s/m"),
    ("adhesive", "flag: (23) as printed, F_y may pull"),
    ("consistent", "flag: the consistent variant of (14)-(15)"),
    ("phi0", "rad, prescribed arm (20); unused by the torque drive"),
    ("lam", "1/s, prescribed arm (20)"),
    ("touchdown_time", "s, first touchdown, NaN before"),
    ("liftoff_time", "s, first lift-off after it, NaN before"),
    ("peak_fy", "N, supremum of F_y so far"),
    ("peak_time", "s, when it occurred, NaN before"),
    ("fx", "N, ground force at the row's time"),
    ("fy", "N"),
    ("m2z", "N m, shoulder torque M2z: commanded (torque drive) or required by (21)"),
    ("stop_torque", "N m, passive end-stop torque of the shoulder (torque drive)"),
    ("ddphi1", "rad/s^2 at the row's time"),
    ("ddphi2", "rad/s^2"),
    ("n_events", "touchdowns and lift-offs so far"),
    ("event_t", "s, time of the last touchdown or lift-off, NaN before"),
    ("event_phi1", "state at the last event"),
    ("event_dphi1", ""),
    ("event_phi2", ""),
    ("event_dphi2", ""),
    ("event_contact", "flag: the contact mode after the last event"),
    ("sample_a_t", "s, F_y samples of the current contact phase (peak refinement)"),
    ("sample_a_fy", "N"),
    ("sample_b_t", "s"),
    ("sample_b_fy", "N"),
    ("status", "STATUS_OK, or STATUS_NONFINITE once the state became non-finite"),
)
"""(name, meaning) of every physics field of a row, in order."""

_NAN_AT_START = ("touchdown_time", "liftoff_time", "peak_time", "event_t")
_NAN_AT_START += ("sample_a_t", "sample_a_fy", "sample_b_t", "sample_b_fy")

Field = layout("Field", PHYSICS_FIELDS)
"""Index of every physics field: ``row[Field.PHI1]``."""

ROW_SIZE = len(Field)


_INDEX = {name: i for i, (name, _) in enumerate(PHYSICS_FIELDS)}
_NAN_INDICES = [_INDEX[name] for name in _NAN_AT_START]


def new_row(size: int = ROW_SIZE, **values: float) -> np.ndarray:
    """A fresh row at t = 0: the given fields set by name, times NaN, everything else zero."""
    row = _blank_row(size).copy()
    if values:
        row[[_INDEX[name] for name in values]] = tuple(values.values())
    return row


@functools.cache
def _blank_row(size: int) -> np.ndarray:
    row = np.zeros(size)
    row[_NAN_INDICES] = np.nan
    row.flags.writeable = False
    return row


@kernel
def in_contact(row: np.ndarray) -> bool:
    """Whether the hand is on (in) the ground: the contact mode of (24)."""
    return flag(row[Field.CONTACT])


@kernel
def is_finite_state(row: np.ndarray) -> bool:
    """Whether the row's state so far never became non-finite."""
    return row[Field.STATUS] == STATUS_OK


@dataclass(frozen=True)
class PhysicalState:
    """A read-only snapshot of one simulation's physical state (SI units; forces on both hands).

    What a model-based controller may read besides its observation: the exact state, the ground
    force and the anchor of (22). Built by ``physical_state`` from a row; changing it changes
    nothing in the simulation.
    """

    t: float
    """s, time since the start of the fall."""
    phi1: float
    """rad, body 1's angle from the +x axis (standing: pi/2)."""
    dphi1: float
    """rad/s."""
    phi2: float
    """rad, shoulder angle from body 1 to body 2 (arms along the body: 0)."""
    dphi2: float
    """rad/s."""
    ddphi1: float
    """rad/s^2, at the state's time under the last torque."""
    ddphi2: float
    """rad/s^2."""
    force_x: float
    """N, horizontal ground force on the hand, (22)."""
    force_y: float
    """N, vertical ground force on the hand, (23)."""
    shoulder_torque: float
    """N m, M2z: the last commanded torque, or the one (21) requires with the prescribed arm."""
    stop_torque: float
    """N m, the shoulder's passive end-stop torque."""
    in_contact: bool
    """Whether the hand is on (in) the ground, the mode of (24)."""
    x0: float
    """m, the anchor of the horizontal spring (22)."""
    peak_force_y: float
    """N, the running maximum of F_y, touchdown instants included."""
    touchdown_time: float
    """s, the first touchdown, NaN before it."""


def physical_state(row: np.ndarray) -> PhysicalState:
    """The ``PhysicalState`` of a row (a copy: the row stays as it is)."""
    return PhysicalState(
        t=float(row[Field.T]),
        phi1=float(row[Field.PHI1]),
        dphi1=float(row[Field.DPHI1]),
        phi2=float(row[Field.PHI2]),
        dphi2=float(row[Field.DPHI2]),
        ddphi1=float(row[Field.DDPHI1]),
        ddphi2=float(row[Field.DDPHI2]),
        force_x=float(row[Field.FX]),
        force_y=float(row[Field.FY]),
        shoulder_torque=float(row[Field.M2Z]),
        stop_torque=float(row[Field.STOP_TORQUE]),
        in_contact=bool(in_contact(row)),
        x0=float(row[Field.X0]),
        peak_force_y=float(row[Field.PEAK_FY]),
        touchdown_time=float(row[Field.TOUCHDOWN_TIME]),
    )
