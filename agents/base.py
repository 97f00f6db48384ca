"""The interface every policy implements."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from fallenv.env import ForwardFallEnv


class Policy(Protocol):
    """Observation -> action for ``ForwardFall-v0`` in action mode.

    ``reset`` is called after each ``env.reset`` with the unwrapped environment, so that
    time-dependent or model-based policies can read ``env.scenario`` and ``env.config``;
    ``act`` returns an action in [-1, 1] of shape (1,).
    """

    name: str

    def reset(self, env: ForwardFallEnv) -> None: ...

    def act(self, obs: np.ndarray) -> np.ndarray: ...
