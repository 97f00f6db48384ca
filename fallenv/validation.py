"""Argument checks that name the offending parameter and its allowed range."""

from __future__ import annotations

import math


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

    NaN and infinities are always rejected: every physical parameter here is finite.
    """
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
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value
