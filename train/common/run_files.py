"""Reading a run folder without executing anything from it.

SB3's ``PPO.load`` unpickles the ``data`` entry of ``model.zip`` (cloudpickled spaces and
schedules) and ``VecNormalize.load`` unpickles ``vecnormalize.pkl``: either runs whatever code
the file carries, so a shared or downloaded run folder would be a way in. The project's own
evaluation, replay and resume read instead:

- the weights and the optimiser's state from ``model.zip``'s ``policy.pth`` and
  ``policy.optimizer.pth`` with ``torch.load(weights_only=True)`` (tensors and plain values
  only), and the step count from its ``data`` as plain JSON (its serialised entries are never
  decoded); the policy itself is rebuilt from the run's checked ``config.yaml``;
- the normalisation statistics from ``vecnormalize.npz`` (``numpy.load(allow_pickle=False)``),
  written by ``train/ppo.py`` beside every ``vecnormalize.pkl`` it saves (the SB3 files stay, for
  a plain ``PPO.load``).

Every file is written atomically (a temporary file in the same folder, then ``os.replace``), and
a corrupted, empty or truncated one is a ``RunFileError`` that names it.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np


class RunFileError(ValueError):
    """A run folder's file is missing, corrupted or does not match the run."""


LOCK = ".lock"
"""The file a writing process holds locked in its run folder (``RunLock``)."""


def stats_path(pickle_path: str | Path) -> Path:
    """The ``.npz`` statistics written beside a VecNormalize ``.pkl``."""
    return Path(pickle_path).with_suffix(".npz")


def atomic_write(path: str | Path, write: Callable[[Path], None]) -> None:
    """``write(tmp)`` into a temporary file beside ``path``, then move it onto ``path``: a
    reader (or a crash) never sees half a file."""
    path = Path(path)
    # the same suffix as path's: SB3 appends ".zip" or ".pkl" to a path without its own
    fd, tmp = tempfile.mkstemp(
        prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent
    )
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class Statistics(NamedTuple):
    """What VecNormalize keeps: running mean, variance and count of the observations and the
    returns, and its constants."""

    obs_mean: np.ndarray
    obs_var: np.ndarray
    obs_count: float
    ret_mean: float
    ret_var: float
    ret_count: float
    clip_obs: float
    clip_reward: float
    gamma: float
    epsilon: float
    norm_obs: bool
    norm_reward: bool


def statistics_of(vecnorm: Any) -> Statistics:
    """The statistics of a ``VecNormalize``."""
    o, r = vecnorm.obs_rms, vecnorm.ret_rms
    return Statistics(
        np.asarray(o.mean, dtype=np.float64), np.asarray(o.var, dtype=np.float64),
        float(o.count), float(np.asarray(r.mean)), float(np.asarray(r.var)), float(r.count),
        float(vecnorm.clip_obs), float(vecnorm.clip_reward), float(vecnorm.gamma),
        float(vecnorm.epsilon), bool(vecnorm.norm_obs), bool(vecnorm.norm_reward),
    )  # fmt: skip


def save_statistics(vecnorm: Any, path: str | Path) -> None:
    """``vecnorm``'s statistics as ``.npz`` (plain arrays), atomically."""
    s = statistics_of(vecnorm)

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, **{k: np.asarray(v) for k, v in s._asdict().items()})

    atomic_write(path, write)


def save_vecnormalize(vecnorm: Any, pickle_path: str | Path) -> None:
    """SB3's ``vecnormalize.pkl`` (for ``VecNormalize.load``) and the safe ``.npz`` beside it,
    both atomically."""
    atomic_write(pickle_path, lambda tmp: vecnorm.save(str(tmp)))
    save_statistics(vecnorm, stats_path(pickle_path))


def load_statistics(path: str | Path) -> Statistics:
    """The statistics of a ``vecnormalize.npz``; ``RunFileError`` naming the file if it is
    missing, not an ``.npz`` of statistics, or holds non-finite values."""
    path = Path(path)
    if not path.is_file():
        pkl = path.with_suffix(".pkl")
        hint = (
            f" ({pkl.name} is there, but a pickle can carry code and is not read: a run of "
            "an older train/ppo.py; if you trust the folder, write the .npz with "
            f"`python -m train.common.run_files --trust {pkl}`)"
            if pkl.is_file()
            else ""
        )
        raise RunFileError(f"{path} not found{hint}")
    try:
        with np.load(path, allow_pickle=False) as data:
            values = {k: data[k] for k in Statistics._fields}
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as e:
        raise RunFileError(f"{path}: not normalisation statistics of train/ppo.py ({e})") from None
    mean, var = np.asarray(values["obs_mean"], float), np.asarray(values["obs_var"], float)
    if mean.ndim != 1 or mean.shape != var.shape:
        raise RunFileError(f"{path}: obs_mean and obs_var must be vectors of one size")
    scalars = {k: float(values[k]) for k in Statistics._fields[2:10]}
    if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and np.all(var >= 0)):
        raise RunFileError(f"{path}: obs_mean and obs_var must be finite (var >= 0)")
    if not all(np.isfinite(v) for v in scalars.values()):
        raise RunFileError(f"{path}: non-finite statistics")
    return Statistics(mean, var, **scalars, norm_obs=bool(values["norm_obs"]),
                      norm_reward=bool(values["norm_reward"]))  # fmt: skip


def apply_statistics(stats: Statistics, vecnorm: Any) -> None:
    """Set a fresh ``VecNormalize``'s statistics (``RunFileError`` if the sizes differ)."""
    if vecnorm.obs_rms.mean.shape != stats.obs_mean.shape:
        raise RunFileError(
            f"the statistics are of {stats.obs_mean.size} observation values, the environment "
            f"has {vecnorm.obs_rms.mean.size}"
        )
    vecnorm.obs_rms.mean, vecnorm.obs_rms.var = stats.obs_mean.copy(), stats.obs_var.copy()
    vecnorm.obs_rms.count = stats.obs_count
    vecnorm.ret_rms.mean, vecnorm.ret_rms.var = (
        np.float64(stats.ret_mean),
        np.float64(stats.ret_var),
    )
    vecnorm.ret_rms.count = stats.ret_count
    vecnorm.clip_obs, vecnorm.clip_reward = stats.clip_obs, stats.clip_reward
    vecnorm.gamma, vecnorm.epsilon = stats.gamma, stats.epsilon
    vecnorm.norm_obs, vecnorm.norm_reward = stats.norm_obs, stats.norm_reward


class ModelFiles(NamedTuple):
    """What a ``model.zip`` holds that inference and resuming need, read without unpickling."""

    policy: dict
    """the policy's ``state_dict`` (tensors)."""
    optimizer: dict | None
    """the optimiser's ``state_dict``, None if the zip has none."""
    num_timesteps: int
    n_updates: int


def _weights(z: zipfile.ZipFile, name: str) -> Any:
    import torch

    return torch.load(io.BytesIO(z.read(name)), map_location="cpu", weights_only=True)


def read_model(path: str | Path) -> ModelFiles:
    """The weights and counters of an SB3 ``model.zip``; ``RunFileError`` naming the file if it
    is missing, empty, truncated, not SB3's, or carries anything but weights."""
    path = Path(path)
    if not path.is_file():
        raise RunFileError(f"{path} not found")
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
            if not {"data", "policy.pth"} <= names:
                raise RunFileError(f"{path}: not a stable-baselines3 model (no data/policy.pth)")
            data = json.loads(z.read("data"))
            policy = _weights(z, "policy.pth")
            optimizer = (
                _weights(z, "policy.optimizer.pth") if "policy.optimizer.pth" in names else None
            )
    except RunFileError:
        raise
    except Exception as e:  # noqa: BLE001 - any failure to read is the file's, named
        raise RunFileError(f"{path}: cannot be read as a model of train/ppo.py ({e})") from None
    if not isinstance(policy, dict) or not isinstance(data, dict):
        raise RunFileError(f"{path}: not a stable-baselines3 model")
    steps, updates = data.get("num_timesteps", 0), data.get("_n_updates", 0)
    if not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in (steps, updates)):
        raise RunFileError(f"{path}: num_timesteps and _n_updates must be counts")
    return ModelFiles(policy, optimizer, steps, updates)


def restore(model: Any, files: ModelFiles, source: str | Path) -> None:
    """Load ``files`` into a PPO model built from the run's config (``RunFileError`` naming
    ``source`` if the weights do not fit the policy the config builds)."""
    try:
        model.policy.load_state_dict(files.policy)
        if files.optimizer is not None:
            model.policy.optimizer.load_state_dict(files.optimizer)
    except (RuntimeError, ValueError, KeyError) as e:
        raise RunFileError(
            f"{source}: the weights do not match the run's config.yaml ({e})"
        ) from None
    model.num_timesteps = files.num_timesteps
    model._n_updates = files.n_updates


BEFORE_A_RUN = frozenset({"train.log", LOCK})
"""What a folder may hold before ``train/ppo.py`` writes a run's ``config.yaml`` into it (its
first file): the log ``--seeds`` opens for each run before starting it, and the lock."""


def foreign_files(run: Path) -> list[str]:
    """The entries of an existing folder without a run that ``train/ppo.py`` did not write
    (sorted); a run is started only into a folder without any, so it never writes over files
    that are not its own (a ``monitor.csv`` without a ``config.yaml`` is someone else's)."""
    if not run.is_dir():
        return []
    return sorted(p.name for p in run.iterdir() if p.name not in BEFORE_A_RUN)


class RunLock:
    """An exclusive lock on a run folder held while a process writes it (``fcntl.flock`` on
    ``.lock``, released when the process ends, however it ends); a second writer gets a
    ``RunFileError`` naming the holder. Where ``fcntl`` is missing (Windows) nothing is
    locked."""

    def __init__(self, run: Path) -> None:
        self.path = Path(run) / LOCK
        self._file = open(self.path, "a+")  # noqa: SIM115 - held for the process's lifetime
        try:
            import fcntl
        except ImportError:
            return
        try:
            fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._file.seek(0)
            holder = self._file.read().strip() or "another process"
            self._file.close()
            raise RunFileError(
                f"{run} is being written by {holder}: wait for it, or use another --out"
            ) from None
        self._file.seek(0)
        self._file.truncate()
        self._file.write(f"pid {os.getpid()}\n")
        self._file.flush()

    def release(self) -> None:
        self._file.close()


def truncate_monitor(path: Path, steps: int) -> int:
    """Keep the episodes of ``monitor.csv`` whose steps add up to at most ``steps`` (the
    checkpoint a run resumes from: the episodes logged after it were trained again), atomically;
    returns the rows dropped."""
    if not path.is_file():
        return 0
    lines = path.read_text().splitlines(keepends=True)
    head = [ln for ln in lines[:2] if ln.startswith("#") or ln.startswith("r,")]
    rows = lines[len(head) :]
    if not head or not head[-1].startswith("r,"):
        return 0
    column = head[-1].rstrip("\n").split(",").index("l")
    kept, total = [], 0
    for row in rows:
        try:
            total += int(float(row.split(",")[column]))
        except (IndexError, ValueError):
            break  # a row cut by a kill: everything after it is gone too
        if total > steps:
            break
        kept.append(row)
    dropped = len(rows) - len(kept)
    if dropped:
        atomic_write(path, lambda tmp: tmp.write_text("".join(head + kept)))
    return dropped


def _trust(pickle_path: Path) -> None:
    """Write the ``.npz`` of a ``vecnormalize.pkl`` one trusts (unpickles it: runs its code)."""
    import pickle

    with open(pickle_path, "rb") as f:
        vecnorm = pickle.load(f)  # noqa: S301 - the user vouches for this file
    save_statistics(vecnorm, stats_path(pickle_path))
    print(f"wrote {stats_path(pickle_path)}")


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(
        prog="python -m train.common.run_files",
        description="Write vecnormalize.npz beside the vecnormalize.pkl of an older run you "
        "trust (this unpickles the file: only for folders you made or trust).",
    )
    parser.add_argument("--trust", type=Path, required=True, metavar="PKL", help="vecnormalize.pkl")
    args = parser.parse_args(argv)
    if not args.trust.is_file() or args.trust.suffix != ".pkl":
        parser.error(f"--trust must be an existing .pkl file, got {args.trust}")
    _trust(args.trust)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
