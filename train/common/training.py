"""One PPO training run on any registered environment: its model and environments, its run
folder, and training that keeps what was learned whatever stops it.

``build`` makes the model and the environments from a ``TrainConfig`` (no files);
``prepare_run`` writes the run folder's config, command and monitor; ``train`` learns with the
checkpoints, the periodic evaluation and the task metrics, and saves the model and its
normalisation statistics on Ctrl-C, SIGTERM or a crash before re-raising.
"""

from __future__ import annotations

import json
import re
import signal
import sys
import threading
import time
from pathlib import Path

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.monitor import ResultsWriter
from stable_baselines3.common.vec_env import VecEnv, VecFrameStack, VecMonitor, VecNormalize

from fallenv.envs.sb3 import sb3_vec_env
from train.common.callbacks import (
    Checkpoints,
    SaveVecNormalizeOnBest,
    TaskEvalCallback,
    TaskMetrics,
)
from train.common.config import TrainConfig, write_run_config
from train.common.run_files import (
    apply_statistics,
    atomic_write,
    load_statistics,
    read_model,
    restore,
    save_vecnormalize,
    stats_path,
    truncate_monitor,
)
from train.common.seeds import env_seeds

INFO_KEYWORDS = ("peak_force_y", "arrested", "trunk_impact")
"""Columns of monitor.csv beside SB3's r, l, t (every environment's info has them)."""


class Terminated(BaseException):
    """SIGTERM arrived (as KeyboardInterrupt is SIGINT): stop, keep what was learned."""


def _raise_terminated(signum, frame) -> None:
    raise Terminated(f"signal {signum}")


def attach_monitor_file(monitor: VecMonitor, path: Path, env_id: str, append: bool) -> None:
    """Write ``monitor``'s episodes to ``path``; ``append`` keeps the rows already there.

    SB3's VecMonitor opens its file with "w"; ``ResultsWriter(override_existing=False)`` appends
    but writes no header to a new file (SB3 issue 2282), so a header is written only to a new
    or empty file, and an appended file keeps its original ``t_start`` (times stay comparable).
    """
    exists = path.is_file() and path.stat().st_size > 0
    if append and exists:
        with open(path) as f:
            first = f.readline()
        if first.startswith("#"):
            monitor.t_start = float(json.loads(first[1:]).get("t_start", monitor.t_start))
    monitor.results_writer = ResultsWriter(
        str(path),
        header={"t_start": monitor.t_start, "env_id": env_id},
        extra_keys=INFO_KEYWORDS,
        override_existing=not (append and exists),
    )


def build(
    cfg: TrainConfig,
    seed: int,
    segment: int = 0,
    resume_from: tuple[Path, Path] | None = None,
    n_eval_envs: int | None = None,
) -> tuple[PPO, VecEnv, VecEnv, VecMonitor]:
    """(model, training env, eval env, training VecMonitor), seeded from ``seed``; no files.

    The environments are ``cfg.env_id``'s batched SB3 VecEnv. ``resume_from`` = (model zip,
    VecNormalize pickle) continues a saved model: the model is built from ``cfg`` and takes the
    zip's weights and counters and the statistics of the ``.npz`` beside the pickle (nothing
    is unpickled, ``train.common.run_files``). The envs are VecNormalize, inside a
    VecFrameStack when ``frame_stack`` > 1 (rl-zoo3's order: the statistics are of single
    observations, so the saved pickle stays that of a plain run).
    """
    if cfg.torch_threads > 0:
        torch.set_num_threads(cfg.torch_threads)
    n_eval_envs = cfg.n_eval_envs if n_eval_envs is None else n_eval_envs
    env_kwargs = cfg.env_arguments()
    vec_env = sb3_vec_env(cfg.env_id)
    train_seeds, eval_seeds = env_seeds(seed, cfg.n_envs, n_eval_envs, segment)
    monitor = VecMonitor(vec_env(cfg.n_envs, **env_kwargs), info_keywords=INFO_KEYWORDS)
    eval_base = VecMonitor(vec_env(n_eval_envs, **env_kwargs))
    norm = cfg.normalize_kwargs() or {"norm_obs": False, "norm_reward": False}
    train_env = VecNormalize(monitor, gamma=cfg.gamma, **norm)
    if resume_from is not None:
        apply_statistics(load_statistics(stats_path(resume_from[1])), train_env)
    eval_env = VecNormalize(eval_base, training=False, norm_obs=norm["norm_obs"], norm_reward=False)
    if cfg.frame_stack > 1:
        train_env = VecFrameStack(train_env, cfg.frame_stack)
        eval_env = VecFrameStack(eval_env, cfg.frame_stack)
    model = PPO(cfg.policy, train_env, seed=seed, device="cpu", verbose=0, **cfg.ppo_kwargs())
    if resume_from is not None:
        # the weights and counters only, read without unpickling (train.common.run_files)
        restore(model, read_model(resume_from[0]), resume_from[0])
    # PPO(seed=s) seeded the envs s + i; give them their independent streams instead.
    model.get_env().seed(train_seeds)
    eval_env.seed(eval_seeds)
    return model, train_env, eval_env, monitor


def save(model: PPO, run: Path) -> None:
    """The model and its VecNormalize statistics (``model.zip``, ``vecnormalize.pkl`` and the
    safe ``vecnormalize.npz``), each written atomically, the model last."""
    save_vecnormalize(model.get_vec_normalize_env(), run / "vecnormalize.pkl")
    atomic_write(run / "model.zip", lambda tmp: model.save(tmp))


def latest_checkpoint(run: Path) -> tuple[Path, Path] | None:
    """(model zip, VecNormalize pickle) of a run's last checkpoint, or None."""
    # only SB3's names, ppo_<steps>_steps.zip (a ppo_final_steps.zip is not a checkpoint)
    numbered = [
        (int(m.group(1)), p)
        for p in (run / "checkpoints").glob("ppo_*_steps.zip")
        if (m := re.fullmatch(r"ppo_(\d+)_steps", p.stem))
    ]
    if not numbered:
        return None
    steps, latest = max(numbered)
    return latest, run / "checkpoints" / f"ppo_vecnormalize_{steps}_steps.pkl"


def resume_files(run: Path) -> tuple[Path, Path] | None:
    """What a run resumes from: its final model, else its last checkpoint, else None."""
    if (run / "model.zip").is_file() and (run / "vecnormalize.pkl").is_file():
        return run / "model.zip", run / "vecnormalize.pkl"
    return latest_checkpoint(run)


def prepare_run(
    run: Path,
    cfg: TrainConfig,
    seed: int,
    segment: int,
    command: str,
    monitor: VecMonitor,
    resumed_at: int = 0,
) -> None:
    """The run folder: ``config.yaml`` (atomically), ``command.txt`` (appended),
    ``monitor.csv`` (when resuming, ``segment`` > 0, cut to the episodes of the first
    ``resumed_at`` steps, the model's, and appended to)."""
    run.mkdir(parents=True, exist_ok=True)
    atomic_write(run / "config.yaml", lambda tmp: write_run_config(tmp, cfg, seed, segment))
    with open(run / "command.txt", "a") as f:
        f.write(command + "\n")
    if segment > 0:
        truncate_monitor(run / "monitor.csv", resumed_at)
    attach_monitor_file(monitor, run / "monitor.csv", cfg.env_id, append=segment > 0)


def train(
    model: PPO,
    eval_env: VecEnv,
    monitor: VecMonitor,
    cfg: TrainConfig,
    run: Path,
    resume: bool = False,
    extra_callbacks: list[BaseCallback] | None = None,
    periodic_eval: bool = True,
) -> float:
    """Learn to ``cfg.n_timesteps`` with checkpoints, the periodic evaluation (the best model
    kept in ``run/best``; none without ``periodic_eval``) and the task metrics; TensorBoard in
    ``run/tb``. Ctrl-C, SIGTERM or a crash saves the model and its statistics, then re-raises.
    Returns the seconds it took."""
    model.tensorboard_log = str(run / "tb")
    callbacks: list[BaseCallback] = [
        Checkpoints(max(cfg.checkpoint_freq // cfg.n_envs, 1), run / "checkpoints"),
        TaskMetrics(),
        *(extra_callbacks or []),
    ]
    if periodic_eval:
        (run / "best").mkdir(exist_ok=True)
        callbacks.insert(1, TaskEvalCallback(
            eval_env,
            n_eval_episodes=cfg.n_eval_episodes,
            eval_freq=max(cfg.eval_freq // cfg.n_envs, 1),
            best_model_save_path=str(run / "best"),
            log_path=str(run),
            deterministic=True,
            callback_on_new_best=SaveVecNormalizeOnBest(run / "best" / "vecnormalize.pkl"),
        ))  # fmt: skip
    remaining = cfg.n_timesteps - model.num_timesteps
    start = time.perf_counter()
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        if remaining > 0:
            model.learn(
                remaining,
                callback=CallbackList(callbacks),
                progress_bar=sys.stdout.isatty(),
                reset_num_timesteps=not resume,
                tb_log_name="ppo",
            )
    except BaseException as error:  # Ctrl-C, SIGTERM or a crash: keep what was learned, re-raise
        save(model, run)
        what = (
            "interrupted"
            if isinstance(error, (KeyboardInterrupt, Terminated))
            else f"stopped by {error!r}"
        )
        print(f"\n{what} at {model.num_timesteps} steps; saved to {run}", flush=True)
        print(f"continue with: python train/ppo.py --resume {run}", flush=True)
        raise
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        monitor.close()
    save(model, run)
    return time.perf_counter() - start
