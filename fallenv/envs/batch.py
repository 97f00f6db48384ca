"""A batch of forward falls stepped together: the engine of both vectorised front ends.

Each environment i has its own random generator, seeded ``seed + i`` like Gymnasium's sync
vector env, so environment i of a batch replays a single ``ForwardFallEnv`` seeded ``seed + i``.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

from fallenv.core.rows import STATUS_OK
from fallenv.envs import task as tk
from fallenv.envs.config import EnvConfig
from fallenv.envs.contracts import (
    KERNEL_ERRORS,
    actions_in_range,
    divergence,
    reset_needed,
    runs_cleanly,
)
from fallenv.envs.info import info, infos
from fallenv.envs.spaces import action_space, observation_space
from fallenv.physics.paper.scenario import Scenario
from fallenv.physics.paper.state import Field

if TYPE_CHECKING:
    from fallenv.render import Frame, Renderer

_PARALLEL_LAUNCH = threading.Lock()


class RowBatch:
    """``num_envs`` state rows and their generators, stepped by one compiled call with the
    contracts of ``fallenv.envs.contracts``; the models' batches say what a step is.

    A subclass sets ``rows``, ``obs``, ``out`` and ``values`` and implements ``_step_all``,
    ``_step_row``, ``_refresh``, ``_status_ok``, ``_time`` and ``_describe``.
    """

    action_size = 1
    """Values per environment's action."""

    def __init__(self, num_envs: int) -> None:
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        self.num_envs = int(num_envs)
        self.rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self.values: list[dict | None] = [None] * self.num_envs
        self._never_reset = set(range(self.num_envs))

    def seed(self, seed: int | Sequence[int | None] | None) -> None:
        if seed is None:
            seeds: Sequence[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must give {self.num_envs} seeds, got {len(seeds)}")
        self.rngs = [seeding.np_random(s)[0] for s in seeds]

    def rng(self, i: int) -> np.random.Generator:
        """Environment i's generator (an unseeded one before any ``seed``)."""
        if self.rngs[i] is None:
            self.rngs[i] = seeding.np_random(None)[0]
        return self.rngs[i]

    def step(self, actions: np.ndarray) -> None:
        """Advance every environment one control step (see ``fallenv.envs.contracts``).

        Raises ``ResetNeeded`` before every environment was reset, ValueError for actions of the
        wrong shape or NaN, FloatingPointError naming the first environment whose state became
        non-finite or diverged; then no environment has advanced.
        """
        if self._never_reset:
            raise reset_needed(f"environments {sorted(self._never_reset)} were never reset")
        a = actions_in_range(actions, self.num_envs, self.action_size)
        saved = self.rows.copy()
        try:
            # One parallel launch at a time: numba's workqueue layer (a user's choice, or where
            # OpenMP is missing) aborts the process on concurrent launches from several
            # Python threads (Optuna's n_jobs, say); queued, they are safe on every layer.
            with _PARALLEL_LAUNCH:
                self._step_all(a)
        except KERNEL_ERRORS:  # plain Python: the loop stopped at a row we do not know
            bad = self._first_failing(saved, a)
        else:
            failed = np.flatnonzero(~self._status_ok(self.rows))
            if not failed.size:
                return
            bad = int(failed[0])
        self.rows[:] = saved
        for i in range(self.num_envs):
            self._refresh(i)
        raise divergence(f"environment {bad}", self._time(saved[bad]), self._describe(bad))

    def _first_failing(self, saved: np.ndarray, actions: np.ndarray) -> int:
        """The first environment whose step from ``saved`` fails, stepped one by one."""
        for i in range(self.num_envs):
            row = saved[i].copy()
            if not runs_cleanly(
                lambda row=row, i=i: self._step_row(i, row, actions[i]),
                lambda row=row: bool(self._status_ok(row[None, :])[0]),
            ):
                return i
        return 0


class FallBatch(RowBatch):
    """``num_envs`` state rows, their generators and scenarios; no autoreset policy of its own."""

    OUT = tk.Out
    """Indices of the step outputs (reward, terminated, truncated, ...)."""

    def __init__(self, config: EnvConfig, num_envs: int) -> None:
        super().__init__(num_envs)
        self.config = config
        self.body = config.body_record()
        self.drive = config.drive()
        self.task = config.task()
        self.weight = config.body.weight
        self.rows = np.zeros((self.num_envs, tk.ROW_SIZE))
        self.obs = np.zeros((self.num_envs, tk.OBS_SIZE), dtype=np.float32)
        self.out = np.zeros((self.num_envs, tk.OUT_SIZE))

    @classmethod
    def from_kwargs(cls, num_envs: int, **kwargs: object) -> FallBatch:
        """The batch of ``ForwardFallEnv`` keyword arguments."""
        return cls(EnvConfig.from_kwargs(**kwargs), num_envs)

    def reset_one(self, i: int, options: dict | None = None) -> None:
        self.start(i, self.config.sample_values(self.rng(i), options))

    def start(self, indices: int | range, values: dict[str, float]) -> None:
        """Start environment(s) ``indices`` on the scenario ``values`` (from
        ``EnvConfig.sample_values`` or ``EnvConfig.values_of``), without drawing anything."""
        indices = range(indices, indices + 1) if isinstance(indices, int) else indices
        row = self.config.initial_task_row(values, self.drive)
        first = indices[0]
        tk.task_reset(self.body, self.task, row, self.obs[first], self.out[first])
        for i in indices:
            self.values[i] = values
            self._never_reset.discard(i)
            self.rows[i] = row
            self.obs[i], self.out[i] = self.obs[first], self.out[first]

    def scenario(self, i: int) -> Scenario:
        """The ``Scenario`` environment i is running (built on demand: resets stay cheap)."""
        return self.config.scenario(self.values[i])

    def _step_all(self, a: np.ndarray) -> None:
        tk.task_step_batch(self.body, self.drive, self.task, self.rows, a, self.obs, self.out)

    def _step_row(self, i: int, row: np.ndarray, action: float) -> None:
        obs, out = np.zeros(tk.OBS_SIZE, np.float32), np.zeros(tk.OUT_SIZE)
        tk.task_step(self.body, self.drive, self.task, row, action, obs, out)

    def _refresh(self, i: int) -> None:
        tk.task_reset(self.body, self.task, self.rows[i], self.obs[i], self.out[i])

    @staticmethod
    def _status_ok(rows: np.ndarray) -> np.ndarray:
        return rows[:, Field.STATUS] == STATUS_OK

    @staticmethod
    def _time(row: np.ndarray) -> float:
        return float(row[Field.T])

    def _describe(self, i: int) -> Scenario:
        return self.scenario(i)

    def action_space(self) -> gym.spaces.Box:
        """One environment's action space."""
        return action_space()

    def observation_space(self) -> gym.spaces.Box:
        """One environment's observation space."""
        return observation_space()

    def renderer(self, width: int, height: int) -> Renderer:
        """A renderer of this batch's body."""
        from fallenv.render import Renderer

        return Renderer(width, height, body=self.body)

    def frame(self, i: int, label: str) -> Frame:
        """Environment i's current state as a ``fallenv.render.Frame``."""
        from fallenv.render import Frame

        return Frame.from_row(self.rows[i], label)

    def info(self, i: int) -> dict:
        """The single environment's ``info`` of environment i."""
        return info(self.rows[i], self.out[i], self.weight)

    def infos(self) -> dict[str, np.ndarray]:
        """The single environment's ``info`` keys as arrays (``touchdown_time`` +inf before)."""
        return infos(self.rows, self.out, self.weight)
