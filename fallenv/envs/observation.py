"""One environment's observation vector, defined once: each value's name, meaning, unit and
bounds. The task's kernels clip into the bounds, the observation space is built from them and
the docstring's Observation Space table is generated from them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Observation:
    """One value of the observation vector (float32, clipped into [low, high])."""

    name: str
    meaning: str
    unit: str
    low: float
    high: float


def observation_bounds(
    observations: Sequence[Observation],
) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 arrays of an observation table (the kernels clip into them)."""
    low = np.array([o.low for o in observations], dtype=np.float32)
    high = np.array([o.high for o in observations], dtype=np.float32)
    return low, high


def observations_table(observations: Sequence[Observation], start: int = 0) -> str:
    """The docstring's Observation Space table (Markdown), one row per value (numbered from
    ``start``)."""
    rows = ["| # | name | meaning | unit | low | high |", "|---|---|---|---|---|---|"]
    for i, o in enumerate(observations, start):
        rows.append(f"| {i} | {o.name} | {o.meaning} | {o.unit} | {o.low:g} | {o.high:g} |")
    return "\n".join(rows)


GROUND_STIFFNESS_SCALE = 16000.0
"""N/m: the observed ground stiffness is k / this (the paper's ground, Sect. 3: 1)."""
GROUND_DAMPING_SCALE = 1000.0
"""N s/m: the observed ground damping is b / this (the paper's ground: 1)."""
GROUND_OBSERVATIONS = (
    Observation("ground_stiffness", "the episode's ground k / 16000 N/m (the paper's: 1)", "-",
                0, 100),
    Observation("ground_damping", "the episode's ground b / 1000 N s/m (the paper's: 1)", "-",
                0, 100),
)  # fmt: skip
"""What ``observe_ground=True`` appends to every model's observation, before the model's own
flag (``Engine.ground_flag``); ``ground_noise`` errs in these two, not in the flag."""
