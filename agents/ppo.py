"""``ppo``: a policy trained by ``train/ppo.py``, loaded from its run folder, for the
environment it was trained on (any registered one).

A run folder holds ``model.zip`` and ``vecnormalize.pkl`` (final), ``best/`` (best by periodic
evaluation) and ``checkpoints/``. The observation is normalised with the saved statistics, frozen,
and the action is the policy's deterministic one. A policy trained with ``frame_stack`` n sees
the last n normalised observations, oldest first, zeros before the episode's first (as SB3's
VecFrameStack gives them); n is the model's observation size over one observation's (the
statistics', which are of single observations, or the environment's at ``reset``). The model's
training schedules are not unpickled (inference needs none), so models of any version of
``train/ppo.py`` load, also those that pickled a schedule class of the project's scripts.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np

from fallenv.envs.single import FallEnv


def model_files(run: str | Path, which: str = "final") -> tuple[Path, Path]:
    """(model zip, VecNormalize pickle) of a run: ``which`` is "final" or "best"."""
    run = Path(run)
    folder = run / "best" if which == "best" else run
    model = folder / ("best_model.zip" if which == "best" else "model.zip")
    stats = folder / "vecnormalize.pkl"
    for path in (model, stats):
        if not path.is_file():
            raise FileNotFoundError(f"{path} not found: is {run} a finished run of train/ppo.py?")
    return model, stats


def _zero(_progress_remaining: float) -> float:
    return 0.0


_INFERENCE_ONLY = {"learning_rate": 0.0, "lr_schedule": _zero, "clip_range": _zero}
"""Saved training schedules replaced on load: inference uses none of them."""


class PPOPolicy:
    """Deterministic actions of a trained PPO model with its frozen normalisation."""

    requires = ("run",)
    envs = None

    def __init__(self, run: str | Path, which: str = "final", name: str = "ppo") -> None:
        from stable_baselines3 import PPO

        model_path, stats_path = model_files(run, which)
        self.run = Path(run)
        self.name = name
        self.model = PPO.load(model_path, device="cpu", custom_objects=_INFERENCE_ONLY)
        with open(stats_path, "rb") as f:
            vecnorm = pickle.load(f)
        self._obs_rms = vecnorm.obs_rms if vecnorm.norm_obs else None
        self._clip = float(vecnorm.clip_obs)
        self._eps = float(vecnorm.epsilon)
        self._size = int(self.model.observation_space.shape[-1])
        frame = self._size if self._obs_rms is None else int(np.size(self._obs_rms.mean))
        self._frames(frame)

    def _frames(self, frame: int) -> None:
        """Stack ``frame``-value observations (ValueError if the model's are not frames)."""
        if frame < 1 or self._size % frame:
            raise ValueError(
                f"{self.run}: the model's observations of {self._size} values are not frames "
                f"of {frame}"
            )
        self.frame = frame
        self.frame_stack = self._size // frame
        self._stack = np.zeros(self._size, dtype=np.float32)

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        if self._obs_rms is None:
            return np.asarray(obs, dtype=np.float32)
        rms = self._obs_rms
        z = (np.asarray(obs, dtype=np.float64) - rms.mean) / np.sqrt(rms.var + self._eps)
        return np.clip(z, -self._clip, self._clip).astype(np.float32)

    def reset(self, env: FallEnv | None) -> None:
        if env is not None and env.observation_space.shape[0] != self.frame:
            self._frames(env.observation_space.shape[0])
        self._stack[:] = 0.0

    def act(self, obs: np.ndarray) -> np.ndarray:
        frame, n = self.normalise(obs), self.frame
        self._stack[:-n] = self._stack[n:]
        self._stack[-n:] = frame
        action, _ = self.model.predict(self._stack, deterministic=True)
        shape = self.model.action_space.shape
        return np.clip(np.asarray(action, dtype=np.float32).reshape(shape), -1.0, 1.0)
