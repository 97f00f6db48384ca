"""The interface every policy implements."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from fallenv.envs import ForwardFallEnv


class Policy(Protocol):
    """Observation -> action for ``ForwardFall-v0`` in action mode.

    ``reset`` is called after each ``env.reset`` with the unwrapped environment, so that
    time-dependent or model-based policies can read ``env.scenario``, ``env.config`` and, at
    every step, the read-only ``env.state``; ``act`` returns an action in [-1, 1] of shape (1,).
    Agents that need an expensive search before an evaluation offer ``prepare(config,
    scenarios, cache=None)``.
    """

    name: str

    def reset(self, env: ForwardFallEnv) -> None: ...

    def act(self, obs: np.ndarray) -> np.ndarray: ...
