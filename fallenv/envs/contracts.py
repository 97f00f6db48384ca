"""What every front end checks and raises the same way: actions, order of calls, divergence.

- An action of the wrong shape raises ValueError saying the expected shape; NaN raises too;
  values outside [-1, 1] are clipped.
- ``step`` before ``reset`` (and, in the single environment, after the episode ended) raises
  Gymnasium's ``ResetNeeded``.
- A step whose state becomes non-finite or diverges raises FloatingPointError naming the
  environment (its index in a batch), the time and the scenario, with or without numba; the
  state is left as it was before that step, and in a batch no other environment advances.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium.error import ResetNeeded

KERNEL_ERRORS = (ZeroDivisionError, OverflowError, FloatingPointError)
"""What plain Python raises where compiled kernels give inf or NaN (NUMBA_DISABLE_JIT=1)."""


def action_value(action: object) -> float:
    """The action of a single environment as a float in [-1, 1]: shape (1,) or a scalar."""
    if type(action) is np.ndarray and action.shape == (1,):
        value = float(action[0])  # the common case, without numpy's per-call overhead
    else:
        a = np.asarray(action, dtype=np.float64)
        if a.shape not in ((1,), ()):
            raise ValueError(f"action must have shape (1,), got shape {a.shape}")
        value = float(a.reshape(1)[0])
    if value != value:
        raise ValueError("action must not be NaN")
    return min(max(value, -1.0), 1.0)


def action_vector(action: object, size: int) -> tuple[float, ...]:
    """The action of a single environment with ``size`` > 1 values, each clipped into [-1, 1]."""
    a = np.asarray(action, dtype=np.float64)
    if a.shape != (size,):
        raise ValueError(f"action must have shape ({size},), got shape {a.shape}")
    if np.isnan(a).any():
        raise ValueError("action must not be NaN")
    return tuple(min(max(float(x), -1.0), 1.0) for x in a)


def actions_in_range(actions: object, num_envs: int, size: int = 1) -> np.ndarray:
    """The actions of a batch as float64 in [-1, 1]: shape (num_envs, size), or (num_envs,) for
    size 1 (returned flat then)."""
    a = np.asarray(actions, dtype=np.float64)
    shapes = ((num_envs, 1), (num_envs,)) if size == 1 else ((num_envs, size),)
    if a.shape not in shapes:
        expected = " or ".join(str(s) for s in shapes)
        raise ValueError(f"actions must have shape {expected}, got shape {a.shape}")
    if np.isnan(a.sum()):  # one reduction in the common case (inf - inf is NaN too)
        bad = np.flatnonzero(np.isnan(a.reshape(num_envs, -1)).any(axis=1))
        if bad.size:
            raise ValueError(f"action must not be NaN (environments {bad.tolist()})")
    return np.clip(a.reshape(num_envs) if size == 1 else a, -1.0, 1.0)


def reset_needed(what: str) -> ResetNeeded:
    """The error of a ``step`` that needs a ``reset`` first."""
    return ResetNeeded(f"{what}: call reset() before step()")


def describe(scenario: Any) -> str:
    """A scenario in one line: a record's ``describe()``, a string as itself."""
    if scenario is None:
        return "no scenario"
    if isinstance(scenario, str):
        return scenario
    return scenario.describe()


def divergence(where: str, t: float, scenario: Any) -> FloatingPointError:
    """The error of a step whose state became non-finite or diverged."""
    return FloatingPointError(
        f"{where}: the state became non-finite or diverged in the step from t = {t:.6f} s "
        f"({describe(scenario)}); the state is left as it was before this step"
    )


def runs_cleanly(step: Callable[[], None], finite: Callable[[], bool]) -> bool:
    """Run ``step``; False if it raised a kernel error or left a non-finite state."""
    try:
        step()
    except KERNEL_ERRORS:
        return False
    return finite()
