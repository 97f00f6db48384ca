"""``passive``: zero shoulder torque, the floor any policy should beat."""

from __future__ import annotations

import numpy as np

from fallenv.envs import ForwardFallEnv


class PassivePolicy:
    """The arms hang under gravity and the end stops alone."""

    name = "passive"

    def reset(self, env: ForwardFallEnv) -> None:
        pass

    def act(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros(1, dtype=np.float32)
