"""The callbacks of a training run: the task's metrics beside SB3's, and the best model's
normalisation statistics kept with it.

``rollout/`` and ``eval/`` ``arrest_rate``, ``trunk_impact_rate``, ``task_episodes``,
``peak_bw_arrested`` (the mean peak in body weights of the arrested falls; not logged when none
was) and ``trunk_impact_speed`` (m/s, over the falls that end on the trunk) reach TensorBoard
beside SB3's scalars; they read the keys every environment's ``info`` has.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

from train.common.run_files import atomic_write, save_vecnormalize


class TaskEpisode(NamedTuple):
    """What the task metrics read from a finished episode's info."""

    peak_bw: float
    """peak F_y / body weight."""
    arrested: bool
    trunk_impact: bool
    impact_speed: float = math.nan
    """m/s, the trunk's impact speed (NaN without an impact)."""


def record_task_metrics(
    logger, prefix: str, episodes: Sequence[TaskEpisode | tuple[float, bool, bool]]
) -> None:
    """Arrest and trunk-impact rates, the peak force (body weights) over arrested falls and the
    trunk's mean impact speed over the falls that end on it, as ``<prefix>/...`` scalars."""
    if not episodes:
        return
    eps = [TaskEpisode(*e) for e in episodes]
    peaks = np.array([e.peak_bw for e in eps if e.arrested])
    speeds = np.array([e.impact_speed for e in eps if e.trunk_impact])
    logger.record(f"{prefix}/arrest_rate", float(np.mean([e.arrested for e in eps])))
    logger.record(f"{prefix}/trunk_impact_rate", float(np.mean([e.trunk_impact for e in eps])))
    logger.record(f"{prefix}/task_episodes", len(eps))
    if peaks.size:  # a fall that never lands on the hands has no peak to average
        logger.record(f"{prefix}/peak_bw_arrested", float(np.mean(peaks)))
    speeds = speeds[np.isfinite(speeds)]
    if speeds.size:
        logger.record(f"{prefix}/trunk_impact_speed", float(np.mean(speeds)))


def task_episode(info: dict) -> TaskEpisode | None:
    if "arrested" not in info:
        return None
    return TaskEpisode(
        float(info["peak_body_weights"]),
        bool(info["arrested"]),
        bool(info["trunk_impact"]),
        float(info.get("trunk_impact_speed", math.nan)),
    )


class TaskMetrics(BaseCallback):
    """``rollout/arrest_rate``, ``rollout/trunk_impact_rate``, ``rollout/peak_bw_arrested``,
    ``rollout/trunk_impact_speed``: over the episodes that finished in the last rollout (from
    the infos of the environments that were done), logged beside SB3's ``rollout/ep_rew_mean``.
    """

    def __init__(self) -> None:
        super().__init__()
        self.episodes: list[TaskEpisode] = []

    def _on_rollout_start(self) -> None:
        self.episodes = []

    def _on_step(self) -> bool:
        infos = self.locals["infos"]
        for i in np.flatnonzero(self.locals["dones"]):
            if (ep := task_episode(infos[i])) is not None:
                self.episodes.append(ep)
        return True

    def _on_rollout_end(self) -> None:
        record_task_metrics(self.logger, "rollout", self.episodes)


class TaskEvalCallback(EvalCallback):
    """EvalCallback that also logs ``eval/arrest_rate``, ``eval/trunk_impact_rate``, ..."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.task_episodes: list[TaskEpisode] = []

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            self.task_episodes = []
        return super()._on_step()

    def _log_success_callback(self, locals_: dict[str, Any], globals_: dict[str, Any]) -> None:
        super()._log_success_callback(locals_, globals_)
        if locals_["done"] and (ep := task_episode(locals_["info"])) is not None:
            self.task_episodes.append(ep)
            # recorded after every episode: the last record before EvalCallback's dump holds all
            record_task_metrics(self.logger, "eval", self.task_episodes)


class SaveVecNormalizeOnBest(BaseCallback):
    """Called by EvalCallback on a new best model: save the matching VecNormalize statistics
    (SB3's pickle and the safe ``.npz``, ``train.common.run_files``)."""

    def __init__(self, path: Path) -> None:
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        save_vecnormalize(self.model.get_vec_normalize_env(), self.path)
        return True


class Checkpoints(BaseCallback):
    """Every ``save_freq`` calls: ``ppo_vecnormalize_<steps>_steps.pkl`` and ``.npz``, then
    ``ppo_<steps>_steps.zip`` (SB3's CheckpointCallback's names), each written atomically and
    the model last, so that a checkpoint whose zip exists is whole."""

    def __init__(self, save_freq: int, folder: Path) -> None:
        super().__init__()
        self.save_freq, self.folder = save_freq, Path(folder)

    def _init_callback(self) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)

    def _on_step(self) -> bool:
        if self.n_calls % self.save_freq == 0:
            steps = self.num_timesteps
            vecnorm = self.model.get_vec_normalize_env()
            if vecnorm is not None:
                save_vecnormalize(vecnorm, self.folder / f"ppo_vecnormalize_{steps}_steps.pkl")
            model_path = self.folder / f"ppo_{steps}_steps.zip"
            atomic_write(model_path, lambda tmp: self.model.save(tmp))
        return True
