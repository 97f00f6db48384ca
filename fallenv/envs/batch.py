"""A batch of falls stepped together: the engine of every vectorised front end, for any model.

Each environment i has its own random generator, seeded ``seed + i`` like Gymnasium's sync
vector env, so environment i of a batch replays a single environment seeded ``seed + i``. The
batch holds no autoreset policy of its own (the front ends decide).
"""

from __future__ import annotations

import copy
import threading
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

from fallenv.envs.arguments import Config
from fallenv.envs.contracts import (
    KERNEL_ERRORS,
    actions_in_range,
    divergence,
    reset_needed,
    runs_cleanly,
    seed_list,
)
from fallenv.envs.spec import Engine, FallScenario

if TYPE_CHECKING:
    from fallenv.render import Frame, Renderer

_PARALLEL_LAUNCH = threading.Lock()

MAX_ENVS = 1 << 20
"""The most environments of one batch (about a million: 10**12 asked for 306 TiB of rows)."""


class FallBatch:
    """``num_envs`` environments of one configuration: their rows, parameters, observations,
    outputs, generators and scenarios, stepped by one compiled call with the contracts of
    ``fallenv.envs.contracts``."""

    def __init__(self, config: Config, num_envs: int) -> None:
        if isinstance(num_envs, (bool, np.bool_)) or not isinstance(num_envs, (int, np.integer)):
            raise ValueError(f"num_envs must be an integer, got {num_envs!r}")
        if not 1 <= num_envs <= MAX_ENVS:
            raise ValueError(f"num_envs must be in [1, {MAX_ENVS:,}], got {num_envs!r}")
        self.num_envs = n = int(num_envs)
        self.config = config
        self.engine: Engine = type(config).spec.engine(config)
        e = self.engine
        self.OUT = e.outputs
        """Indices of the step outputs (REWARD, TERMINATED, TRUNCATED, ...)."""
        self.rows = np.zeros((n, e.row_size))
        self.params = np.zeros((n, e.params_size))
        self.obs = np.zeros((n, e.obs_size), dtype=np.float32)
        self.out = np.zeros((n, e.out_size))
        self.rngs: list[np.random.Generator | None] = [None] * n
        self.scenarios: list[FallScenario | None] = [None] * n
        self._never_reset = set(range(n))

    @classmethod
    def from_kwargs(cls, config: type[Config], num_envs: int, **kwargs: Any) -> FallBatch:
        """The batch of an environment's keyword arguments (``config``: its config class)."""
        return cls(config.from_kwargs(**kwargs), num_envs)

    def seed(self, seed: int | Sequence[int | None] | None) -> None:
        if seed is None:
            seeds: Sequence[int | None] = [None] * self.num_envs
        else:
            seeds = seed_list(seed, self.num_envs)
        self.rngs = [seeding.np_random(s)[0] for s in seeds]

    def rng(self, i: int) -> np.random.Generator:
        """Environment i's generator (an unseeded one before any ``seed``)."""
        if self.rngs[i] is None:
            self.rngs[i] = seeding.np_random(None)[0]
        return self.rngs[i]

    def reset_one(self, i: int, options: dict | None = None) -> None:
        """Start environment i on a scenario drawn from its generator (``options`` applied)."""
        self.start(i, self.engine.sample(self.rng(i), options))

    def start(self, indices: int | range, scenario: FallScenario) -> None:
        """Start environment(s) ``indices`` on ``scenario``, without drawing anything."""
        indices = range(indices, indices + 1) if isinstance(indices, int) else indices
        first = indices[0]
        e = self.engine
        e.start(scenario, self.rows[first], self.params[first])
        e.refresh(self.rows[first], self.params[first], self.obs[first], self.out[first])
        e.write_ground(scenario, self.obs[first])
        for i in indices:
            self.scenarios[i] = scenario
            self._never_reset.discard(i)
            if i != first:
                self.rows[i], self.params[i] = self.rows[first], self.params[first]
                self.obs[i], self.out[i] = self.obs[first], self.out[first]

    def subset(self, keep: np.ndarray) -> FallBatch:
        """Environments ``keep`` (indices, or a mask) as a batch of their own, their states
        copied and the engine shared: it steps them exactly as this batch would (each row is
        stepped on its own), for less work once the others are done."""
        idx = np.flatnonzero(keep) if np.asarray(keep).dtype == bool else np.asarray(keep, int)
        new = copy.copy(self)
        new.num_envs = len(idx)
        new.rows, new.params = self.rows[idx].copy(), self.params[idx].copy()
        new.obs, new.out = self.obs[idx].copy(), self.out[idx].copy()
        new.rngs = [self.rngs[i] for i in idx]
        new.scenarios = [self.scenarios[i] for i in idx]
        new._never_reset = {j for j, i in enumerate(idx) if i in self._never_reset}
        return new

    def scenario(self, i: int) -> FallScenario:
        """The scenario environment i is running."""
        return self.scenarios[i]

    def step(self, actions: np.ndarray) -> None:
        """Advance every environment one control step (see ``fallenv.envs.contracts``).

        Raises ``ResetNeeded`` before every environment was reset, ValueError for actions of the
        wrong shape or NaN, FloatingPointError naming the first environment whose state became
        non-finite or diverged; then no environment has advanced.
        """
        if self._never_reset:
            raise reset_needed(f"environments {sorted(self._never_reset)} were never reset")
        e = self.engine
        a = actions_in_range(actions, self.num_envs, e.action_size)
        saved = self.rows.copy()
        try:
            # One parallel launch at a time: numba's workqueue layer (a user's choice, or where
            # OpenMP is missing) aborts the process on concurrent launches from several
            # Python threads (Optuna's n_jobs, say); queued, they are safe on every layer.
            with _PARALLEL_LAUNCH:
                e.step_batch(self.rows, self.params, a, self.obs, self.out)
        except KERNEL_ERRORS:  # plain Python: the loop stopped at a row we do not know
            bad = self._first_failing(saved, a)
        else:
            failed = np.flatnonzero(~e.rows_ok(self.rows))
            if not failed.size:
                return
            bad = int(failed[0])
        self.rows[:] = saved
        for i in range(self.num_envs):
            self._refresh(i)
        raise divergence(f"environment {bad}", e.time(saved[bad]), self.scenarios[bad])

    def _refresh(self, i: int) -> None:
        self.engine.refresh(self.rows[i], self.params[i], self.obs[i], self.out[i])

    def _first_failing(self, saved: np.ndarray, actions: np.ndarray) -> int:
        """The first environment whose step from ``saved`` fails, stepped one by one."""
        e = self.engine
        for i in range(self.num_envs):
            row = saved[i].copy()
            obs, out = np.zeros(e.obs_size, np.float32), np.zeros(e.out_size)
            if not runs_cleanly(
                lambda row=row, i=i, obs=obs, out=out: e.step(
                    row, self.params[i], actions[i], obs, out
                ),
                lambda row=row: bool(e.row_ok(row)),
            ):
                return i
        return 0

    def action_space(self) -> gym.spaces.Box:
        """One environment's action space."""
        return self.engine.action_space()

    def observation_space(self) -> gym.spaces.Box:
        """One environment's observation space."""
        return self.engine.observation_space()

    def renderer(self, width: int, height: int) -> Renderer:
        """A renderer of frames of this size."""
        from fallenv.render import Renderer

        return Renderer(width, height)

    def frame(self, i: int, label: str) -> Frame:
        """Environment i's current state as a ``fallenv.render.Frame``."""
        return self.engine.frame(self.rows[i], self.params[i], label)

    def info(self, i: int) -> dict:
        """The single environment's ``info`` of environment i."""
        return self.engine.info(self.rows[i], self.out[i])

    def infos(self) -> dict[str, np.ndarray]:
        """The single environment's ``info`` keys as arrays (event times +inf before)."""
        return self.engine.infos(self.rows, self.out)
