"""A batch of elbow-model falls stepped together: the engine of ``ForwardFallElbow-v0``'s vector
front ends. Environment i's generator is seeded ``seed + i``, as in ``fallenv.envs.batch``."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from fallenv.core.rows import STATUS_OK
from fallenv.envs.batch import RowBatch
from fallenv.envs.elbow import task as tk
from fallenv.envs.elbow.config import ElbowEnvConfig, Episode
from fallenv.envs.elbow.info import info, infos
from fallenv.envs.elbow.spaces import action_space, observation_space

if TYPE_CHECKING:
    from fallenv.render import Frame, Renderer


def describe(values: dict[str, float] | None) -> str:
    """An episode's scenario in one line (SI units)."""
    if values is None:
        return "no scenario"
    return ", ".join(f"{k}={v:g}" for k, v in values.items())


class ElbowBatch(RowBatch):
    """``num_envs`` elbow-model task rows, one model vector each (its ground drawn per reset)."""

    OUT = tk.Out
    action_size = 2

    def __init__(self, config: ElbowEnvConfig, num_envs: int) -> None:
        super().__init__(num_envs)
        self.config = config
        self.episode = Episode(config)
        self.task = self.episode.task
        self.weight = self.episode.weight
        self.params = np.tile(self.episode.base_vector, (self.num_envs, 1))
        self.rows = np.zeros((self.num_envs, tk.ROW_SIZE))
        self.obs = np.zeros((self.num_envs, tk.OBS_SIZE), dtype=np.float32)
        self.out = np.zeros((self.num_envs, tk.OUT_SIZE))

    @classmethod
    def from_kwargs(cls, num_envs: int, **kwargs: Any) -> ElbowBatch:
        """The batch of ``ForwardFallElbowEnv`` keyword arguments."""
        return cls(ElbowEnvConfig.from_kwargs(**kwargs), num_envs)

    def reset_one(self, i: int, options: dict | None = None) -> None:
        values = self.config.sample_values(self.rng(i), self.episode.model, options)
        self.params[i], self.rows[i] = self.episode.start(values)
        self.values[i] = values
        self._never_reset.discard(i)
        self._refresh(i)

    def _step_all(self, a: np.ndarray) -> None:
        tk.task_step_batch(self.params, self.task, self.rows, a, self.obs, self.out)

    def _step_row(self, i: int, row: np.ndarray, action: np.ndarray) -> None:
        obs, out = np.zeros(tk.OBS_SIZE, np.float32), np.zeros(tk.OUT_SIZE)
        tk.task_step(self.params[i], self.task, row, action[0], action[1], obs, out)

    def _refresh(self, i: int) -> None:
        tk.task_reset(self.params[i], self.task, self.rows[i], self.obs[i], self.out[i])

    @staticmethod
    def _status_ok(rows: np.ndarray) -> np.ndarray:
        return rows[:, tk.TaskField.STATUS] == STATUS_OK

    @staticmethod
    def _time(row: np.ndarray) -> float:
        return float(row[tk.TaskField.T])

    def _describe(self, i: int) -> str:
        return describe(self.values[i])

    def action_space(self) -> gym.spaces.Box:
        """One environment's action space."""
        return action_space()

    def observation_space(self) -> gym.spaces.Box:
        """One environment's observation space."""
        return observation_space()

    def renderer(self, width: int, height: int) -> Renderer:
        """A renderer (its scale fits the standing and the fallen body)."""
        from fallenv.render import Renderer

        return Renderer(width, height)

    def frame(self, i: int, label: str) -> Frame:
        """Environment i's current state as a ``fallenv.render.Frame`` with three links."""
        from fallenv.render import elbow_frame

        return elbow_frame(self.params[i], self.rows[i], label)

    def info(self, i: int) -> dict:
        """The single environment's ``info`` of environment i."""
        return info(self.rows[i], self.out[i], self.weight)

    def infos(self) -> dict[str, np.ndarray]:
        """The single environment's ``info`` keys as arrays (events +inf before)."""
        return infos(self.rows, self.out, self.weight)
