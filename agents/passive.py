"""``passive``: zero action (no torque, no excitation), the floor any policy should beat."""

from __future__ import annotations

import numpy as np

from fallenv.envs.single import FallEnv


class PassivePolicy:
    """The arms move under gravity and the passive joints alone, in any environment."""

    name = "passive"
    envs = None

    def __init__(self) -> None:
        self._action = np.zeros(1, dtype=np.float32)

    def reset(self, env: FallEnv) -> None:
        self._action = np.zeros(env.action_space.shape, dtype=np.float32)

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self._action.copy()
