"""``ppo``: a policy trained by ``train/ppo.py``, loaded from its run folder, for the
environment it was trained on (any registered one).

A run folder holds ``model.zip``, ``vecnormalize.pkl`` and ``vecnormalize.npz`` (final),
``best/`` (best by periodic evaluation) and ``checkpoints/``. Nothing of the folder is unpickled
(``train.common.run_files``): the policy is rebuilt from the run's checked ``config.yaml`` and
takes the weights of ``model.zip``, the statistics come from ``vecnormalize.npz``. The
observation is normalised with the saved statistics, frozen, and the action is the policy's
deterministic one. A policy trained with ``frame_stack`` n sees
the last n normalised observations, oldest first, zeros before the episode's first (as SB3's
VecFrameStack gives them); n is the model's observation size over one observation's (the
statistics', which are of single observations, or the environment's at ``reset``).
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from fallenv.envs.single import FallEnv
from train.common.run_files import (
    ModelFiles,
    RunFileError,
    Statistics,
    load_statistics,
    read_model,
    restore,
    stats_path,
)

WHICH = "'final', 'best' or the steps of a checkpoint (RUN/checkpoints/ppo_<steps>_steps.zip)"
"""What ``which`` may be: the final model, the best by periodic evaluation, or a checkpoint."""


def check_which(which: str) -> str:
    """``which`` itself if it names a model (``WHICH``), else ValueError saying what may."""
    if which in ("final", "best") or (which.isdigit() and which.isascii()):
        return which
    raise ValueError(f"which: must be {WHICH}, got {which!r}")


def which_option(text: str) -> str:
    """The argparse ``type`` of the scripts' ``--which``: ``check_which`` as a usage error."""
    try:
        return check_which(text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from e


def _paths(run: Path, which: str) -> tuple[Path, Path]:
    """(model zip, statistics ``.npz``) of a run's model ``which`` (``WHICH``)."""
    check_which(which)
    if which not in ("final", "best"):
        model = run / "checkpoints" / f"ppo_{int(which)}_steps.zip"
        if not model.is_file():
            raise FileNotFoundError(f"{model} not found: no checkpoint of {run} at {which} steps")
        return model, run / "checkpoints" / f"ppo_vecnormalize_{int(which)}_steps.npz"
    folder = run / "best" if which == "best" else run
    model = folder / ("best_model.zip" if which == "best" else "model.zip")
    if not model.is_file():
        raise FileNotFoundError(f"{model} not found: is {run} a finished run of train/ppo.py?")
    return model, stats_path(folder / "vecnormalize.pkl")


def _read(run: Path, which: str) -> tuple[Path, ModelFiles, Statistics]:
    """(model zip, its weights, the statistics) of a run, read once and nothing unpickled: a
    corrupted, empty or truncated file is a ``RunFileError`` naming it, with what to do about an
    older run's missing .npz."""
    model, stats = _paths(run, which)
    return model, read_model(model), load_statistics(stats)


def model_files(run: str | Path, which: str = "final") -> tuple[Path, Path]:
    """(model zip, statistics ``.npz``) of a run, both checked readable (before any work):
    ``which`` as ``WHICH`` says; ``RunFileError`` naming the file otherwise."""
    _read(Path(run), which)
    return _paths(Path(run), which)


def rebuild(run: str | Path, files: ModelFiles, source: Path) -> Any:
    """The PPO model of ``run`` built from its checked ``config.yaml`` with the weights
    ``files`` read from ``source`` (nothing unpickled); ``RunFileError`` naming the run if they
    do not fit."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecFrameStack

    from fallenv.envs.sb3 import sb3_vec_env
    from train.common.config import ConfigError, read_run_config

    try:
        cfg = read_run_config(run)[0]
    except (ConfigError, FileNotFoundError) as e:
        raise RunFileError(f"{run}: {e}") from None
    env = sb3_vec_env(cfg.env_id)(1, **cfg.env_arguments())
    if cfg.frame_stack > 1:
        env = VecFrameStack(env, cfg.frame_stack)
    with warnings.catch_warnings():  # the rollout settings are training's, not this env's
        warnings.simplefilter("ignore", UserWarning)
        model = PPO(cfg.policy, env, device="cpu", verbose=0, **cfg.ppo_kwargs())
    restore(model, files, source)
    return model


class PPOPolicy:
    """Deterministic actions of a trained PPO model with its frozen normalisation."""

    requires = ("run",)
    envs = None

    def __init__(self, run: str | Path, which: str = "final", name: str = "ppo") -> None:
        self.run = Path(run)
        self.name = name
        model_path, files, s = _read(self.run, which)
        self.model = rebuild(run, files, model_path)
        self._mean, self._var = (s.obs_mean, s.obs_var) if s.norm_obs else (None, None)
        self._clip = s.clip_obs
        self._eps = s.epsilon
        self._size = int(self.model.observation_space.shape[-1])
        frame = self._size if self._mean is None else int(np.size(self._mean))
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
        if self._mean is None:
            return np.asarray(obs, dtype=np.float32)
        z = (np.asarray(obs, dtype=np.float64) - self._mean) / np.sqrt(self._var + self._eps)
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
