"""One Gymnasium vector environment class for every model: ``FallVectorEnv``, bound to a
model's ``FallSpec`` by a subclass, as ``fallenv.envs.single.FallEnv`` is
(``gym.make_vec("ForwardFall-v0", num_envs=N)`` builds the model's subclass)."""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from fallenv.core.rows import flag
from fallenv.envs.arguments import cut_message
from fallenv.envs.arguments import frames_per_second as _fps
from fallenv.envs.batch import FallBatch
from fallenv.envs.spec import FallSpec
from fallenv.render import RENDER_HEIGHT, RENDER_WIDTH, check_frame_size


class FallVectorEnv(VectorEnv):
    """``num_envs`` environments of one model stepped in one compiled, parallel call.

    Same arguments as the model's single environment. Autoreset is NEXT_STEP (Gymnasium 1.x's
    default): the step after an episode ends resets that environment, ignores its action and
    returns reward 0. ``infos`` holds the single environment's keys as arrays with ``_key``
    masks; event times are +inf before they happen, as in the single environment. Environment
    i of a batch seeded s replays a single environment seeded s + i.
    """

    fall_spec: ClassVar[FallSpec]

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": 100,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        width: int = RENDER_WIDTH,
        height: int = RENDER_HEIGHT,
        **kwargs: Any,
    ) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        if max_episode_steps is not None and (
            not isinstance(max_episode_steps, (int, np.integer)) or max_episode_steps < 1
        ):
            raise ValueError(f"max_episode_steps must be None or >= 1, got {max_episode_steps!r}")
        check_frame_size(width, height)
        self.width, self.height = int(width), int(height)
        self.batch = FallBatch.from_kwargs(self.fall_spec.config, num_envs, **kwargs)
        self.config = self.batch.config
        self.metadata = {**self.metadata, "render_fps": _fps(self.config.control_dt)}
        self.num_envs = self.batch.num_envs
        self.render_mode = render_mode
        self.max_episode_steps = max_episode_steps
        if max_episode_steps is not None and (
            max_episode_steps
            == self.fall_spec.default_max_episode_steps
            < self.config.max_episode_steps
        ):
            # gym.make_vec passes the registered limit unless given one: t_max was raised alone.
            gym.logger.warn(cut_message(self.fall_spec.name, self.config, max_episode_steps))
        self.single_action_space = self.batch.action_space()
        self.single_observation_space = self.batch.observation_space()
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._renderers: list = []

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        if seed is not None or self.batch.rngs[0] is None:
            self.batch.seed(seed)
        for i in range(self.num_envs):
            self.batch.reset_one(i, options)
        self._autoreset[:] = False
        self._steps[:] = 0
        return self.batch.obs.copy(), self._masked(self.batch.infos())

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict]:
        b = self.batch
        b.step(actions)
        self._steps += 1
        rewards = b.out[:, b.OUT.REWARD].copy()
        terminated = flag(b.out[:, b.OUT.TERMINATED])
        truncated = flag(b.out[:, b.OUT.TRUNCATED])
        if self.max_episode_steps is not None:
            truncated |= (self._steps >= self.max_episode_steps) & ~terminated
        for i in np.flatnonzero(self._autoreset):
            b.reset_one(int(i))
            rewards[i] = 0.0
            terminated[i] = truncated[i] = False
            self._steps[i] = 0
        self._autoreset = terminated | truncated
        return b.obs.copy(), rewards, terminated, truncated, self._masked(b.infos())

    def _masked(self, infos: dict[str, np.ndarray]) -> dict:
        mask = np.ones(self.num_envs, dtype=bool)
        out: dict = {}
        for k, v in infos.items():
            out[k] = v
            out[f"_{k}"] = mask
        return out

    @property
    def dt(self) -> float:
        """s, the time one step advances (``control_dt``)."""
        return self.config.control_dt

    def render(self) -> tuple[np.ndarray, ...] | None:
        if self.render_mode != "rgb_array":
            return None
        if not self._renderers:
            self._renderers = [self.batch.renderer(self.width, self.height)]
        return tuple(
            self._renderers[0].rgb_array(self.batch.frame(i, f"env {i}"))
            for i in range(self.num_envs)
        )

    def close_extras(self, **kwargs: Any) -> None:
        for r in self._renderers:
            r.close()
        self._renderers = []
