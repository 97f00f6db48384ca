"""The interface every policy implements."""

from __future__ import annotations

from typing import ClassVar, Protocol

import numpy as np

from fallenv.envs.single import FallEnv

PAPER_IDS = ("ForwardFall-v0", "ForwardFall-v1")
"""The paper's model's environments (the agents built on its equations play only these)."""


class Policy(Protocol):
    """Observation -> action for a fall environment.

    ``reset`` is called after each ``env.reset`` with the unwrapped environment, so that
    time-dependent or model-based policies can read ``env.scenario``, ``env.config`` and (the
    paper's model) the read-only ``env.state``; ``act`` returns an action in [-1, 1] of the
    environment's action shape. ``envs`` lists the registered ids the policy can play (None:
    any). Agents that need an expensive search before an evaluation offer ``prepare(config,
    scenarios, cache=None)``.
    """

    name: str
    envs: ClassVar[tuple[str, ...] | None]

    def reset(self, env: FallEnv) -> None: ...

    def act(self, obs: np.ndarray) -> np.ndarray: ...
