"""Argument checks that name the offending parameter and its allowed range."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np


def check_range(
    name: str,
    value: float,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Return ``value`` as a float, or raise ValueError naming ``name`` and the allowed range.

    NaN and infinities are always rejected: every physical parameter here is finite. Strings and
    booleans are refused too, although ``float`` would take them: ``"1.0"`` or ``True`` passed
    for a speed is a mistake, not a number.
    """
    if isinstance(value, (str, bytes, bool)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    left = "(" if low_open else "["
    right = ")" if high_open else "]"
    allowed = f"{left}{low:g}, {high:g}{right}"
    too_low = v <= low if low_open else v < low
    too_high = v >= high if high_open else v > high
    if not math.isfinite(v) or too_low or too_high:
        raise ValueError(f"{name} must be finite and in {allowed}, got {value!r}")
    return v


def check_positive(name: str, value: float) -> float:
    """A finite, strictly positive quantity (masses, lengths, inertias, time steps)."""
    return check_range(name, value, 0.0, math.inf, low_open=True, high_open=True)


def check_non_negative(name: str, value: float) -> float:
    """A finite quantity that may be zero (damping, stiffness, speeds)."""
    return check_range(name, value, 0.0, math.inf, high_open=True)


def check_choice(name: str, value: str, choices: tuple[str, ...]) -> str:
    """``value`` if it is one of ``choices``, else a ValueError naming ``name`` and the choices."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value


def check_bool(name: str, value: bool) -> bool:
    """A true boolean: ``"no"`` or ``0`` are refused rather than read as True or False."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_output_folder(path: Path, option: str = "--out") -> None:
    """A ValueError naming ``option`` unless ``path`` is a folder that can be written or
    created: checked before any work, so that hours of work are not lost to a typo."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{option} {path}: exists and is not a folder")
    parent = path if path.exists() else next((p for p in path.parents if p.exists()), Path("."))
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"{option} {path}: {parent} cannot be written")


def check_extras(modules: dict[str, str], extra: str) -> None:
    """An ImportError saying which extra to install if one of ``modules`` (import name: pip
    name) is missing: the wheel's commands work, or say what they need."""
    import importlib.util

    missing = [pip for name, pip in modules.items() if importlib.util.find_spec(name) is None]
    if missing:
        raise ImportError(
            f"this command needs {', '.join(missing)}: pip install 'fallenv[{extra}]'"
        )
