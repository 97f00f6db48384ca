"""Tune PPO's hyperparameters with Optuna (any registered environment); workers may share one study.

    python train/tune.py --n-trials 20                      # default storage and study
    python train/tune.py --n-trials 20 --storage postgresql://user:pw@host/db --study ppo
    python train/tune.py --n-trials 20 --storage journal:/shared/fs/tune.log --study ppo

The search space, the trial length, the evaluation (pruning) frequency, the pruner and the
sampler are in a YAML file (``--space``, default ``configs/tune.yaml``); the settings not searched
come from its ``base_config`` (``configs/ppo.yaml``; ``--env`` picks its section), with
``key=value`` overrides as in
``train/ppo.py``. Each trial trains PPO as ``train/ppo.py`` does (the same environments, seeds
from ``SeedSequence(seed + trial number)``), evaluates it every ``eval_freq`` steps, reports the
mean evaluation return to Optuna, and stops when the MedianPruner prunes it. Its value is the
last evaluation's mean return (maximised). Trials write no files; everything is in the storage.

Storage (``--storage``): an Optuna RDB URL (default ``sqlite:///runs/tune.db`` under this
checkout; SQLite waits up to 60 s for a lock held by another worker), PostgreSQL or MySQL URLs for
workers on several machines, or ``journal:PATH``, Optuna's JournalStorage with a
JournalFileBackend at PATH (a file on a filesystem all workers mount). Every worker that names
the same storage and ``--study`` joins the same study (``load_if_exists``); ``--n-trials`` counts
the trials of this worker.

When the worker is done, the best trial of the study so far is written as a config file that
``train/ppo.py --config`` reads (``--best-out``, default ``runs/tune_<study>_best.yaml``).
"""

from __future__ import annotations

import argparse
import math
import os
import socket
import time
from pathlib import Path
from typing import Any

import fallenv  # noqa: F401 - before torch: sets the OpenMP wait policy first

# isort: split

import optuna
import yaml
from stable_baselines3.common.logger import Logger

from train.common.callbacks import TaskEvalCallback
from train.common.config import (
    ROOT,
    RUNS,
    SETTINGS,
    ConfigError,
    TrainConfig,
    flatten,
    merge,
    parse_overrides,
    read_yaml,
    validate,
)
from train.common.training import build

DEFAULT_SPACE = ROOT / "configs" / "tune.yaml"
DEFAULT_STORAGE = f"sqlite:///{RUNS / 'tune.db'}"
SQLITE_TIMEOUT_S = 60
STORAGE_ATTEMPTS = 5
SPACE_KEYS = {"base_config", "n_timesteps", "eval_freq", "n_eval_episodes", "pruner", "sampler",
              "params"}  # fmt: skip
PARAM_TYPES = {"float": {"low", "high", "log", "format"}, "int": {"low", "high", "log"},
               "categorical": {"choices"}}  # fmt: skip


class SpaceError(ValueError):
    """A search space that cannot be searched (the message names the key)."""


def _dotted(flat: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    *parents, leaf = key.split(".")
    patch: dict[str, Any] = {}
    node = patch
    for p in parents:
        node = node.setdefault(p, {})
    node[leaf] = value
    return merge(flat, patch)


class Space:
    """A search space file: the base settings and the parameters to sample."""

    def __init__(
        self,
        path: str | Path,
        overrides: list[str] | None = None,
        env_id: str | None = None,
        trial_timesteps: int | None = None,
    ) -> None:
        self.path = Path(path)
        data = read_yaml(self.path)
        if not isinstance(data, dict):
            raise SpaceError(f"{self.path}: expected a mapping")
        unknown = sorted(set(data) - SPACE_KEYS)
        if unknown:
            raise SpaceError(
                f"{self.path}: unknown key(s) {', '.join(unknown)}; allowed: "
                f"{', '.join(sorted(SPACE_KEYS))}"
            )
        base = self.path.parent / data.get("base_config", "ppo.yaml")
        if not base.is_file():
            raise SpaceError(
                f"{self.path}: base_config {data.get('base_config', 'ppo.yaml')!r} is read from "
                f"the space file's folder, and {base} is not a file (a copy of configs/tune.yaml "
                f"elsewhere needs an absolute base_config; or keep the file and pass "
                f"--trial-timesteps)"
            )
        self.base_path = base
        self.env_id, flat = flatten(read_yaml(base), str(base), env_id)
        self.base = merge(flat, parse_overrides(overrides or []))
        trial_settings = {k: data[k] for k in ("n_timesteps", "eval_freq", "n_eval_episodes")
                          if k in data}  # fmt: skip
        if trial_timesteps is not None:
            trial_settings["n_timesteps"] = trial_timesteps
        self.trial_base = {**self.base, **trial_settings}
        self.pruner = dict(data.get("pruner") or {})
        self.sampler = dict(data.get("sampler") or {})
        self.params: dict[str, dict] = dict(data.get("params") or {})
        if not self.params:
            raise SpaceError(f"{self.path}: params: nothing to search")
        for key, spec in self.params.items():
            self._check_param(key, spec)
        validate(self.base, source=str(base), env_id=self.env_id)
        validate(self.trial_base, source=str(self.path), env_id=self.env_id)

    def _check_param(self, key: str, spec: Any) -> None:
        where = f"{self.path}: params.{key}"
        top = key.split(".")[0]
        if top not in SETTINGS or ("." in key and dict not in SETTINGS[top].types):
            raise SpaceError(f"{where}: not a setting of configs/ppo.yaml")
        if not isinstance(spec, dict) or spec.get("type") not in PARAM_TYPES:
            raise SpaceError(f"{where}: needs type: one of {', '.join(PARAM_TYPES)}")
        extra = sorted(set(spec) - PARAM_TYPES[spec["type"]] - {"type"})
        if extra:
            raise SpaceError(f"{where}: unknown key(s) {', '.join(extra)}")
        if spec["type"] == "categorical":
            choices = spec.get("choices")
            if not isinstance(choices, (list, dict)) or not choices:
                raise SpaceError(f"{where}: choices must be a non-empty list or mapping")
            values = list(choices.values()) if isinstance(choices, dict) else choices
        else:
            values = self._check_range(where, spec)
            if spec["type"] == "float" and "format" in spec:
                fmt = spec["format"]
                try:
                    values = [fmt.format(v) for v in values]
                except (AttributeError, IndexError, KeyError, ValueError) as e:
                    raise SpaceError(f"{where}: format must be a str.format pattern such as "
                                     f"'lin_{{:.2e}}', got {fmt!r} ({e})") from None  # fmt: skip
            sampled = str if "format" in spec else (float if spec["type"] == "float" else int)
            setting = SETTINGS[top]
            if "." not in key and not any(issubclass(sampled, t) for t in setting.types):
                # Both bounds may be valid while every sample between them is not (a float
                # range on an integer setting): say so before a trial runs.
                allowed = " or ".join(t.__name__ for t in setting.types)
                raise SpaceError(f"{where}: type {spec['type']} samples {sampled.__name__}s, "
                                 f"but {top} is {allowed}")  # fmt: skip
        for v in values:  # every choice and both bounds are valid settings on their own
            try:
                validate(_dotted(self.base, key, v), source=where, env_id=self.env_id)
            except ConfigError as e:
                raise SpaceError(str(e)) from e

    @staticmethod
    def _check_range(where: str, spec: dict) -> list:
        """The bounds of a float or int parameter, checked as Optuna will use them."""
        kind = float if spec["type"] == "float" else int
        bounds = []
        for name in ("low", "high"):
            v = spec.get(name)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            if not ok or (kind is int and not isinstance(v, int)):
                what = "a finite number" if kind is float else "an integer"
                raise SpaceError(f"{where}: {name} must be {what}, got {v!r}")
            bounds.append(v)
        if not bounds[0] <= bounds[1]:
            raise SpaceError(f"{where}: needs low <= high, got {bounds[0]!r} > {bounds[1]!r}")
        log = spec.get("log", False)
        if not isinstance(log, bool):
            raise SpaceError(f"{where}: log must be true or false, got {log!r}")
        if log and not bounds[0] > 0:
            raise SpaceError(f"{where}: log: true needs low > 0, got {bounds[0]!r}")
        return bounds

    def suggest(self, trial) -> dict[str, Any]:
        """The flat settings of one trial: the base with the sampled values."""
        flat = dict(self.trial_base)
        for key, spec in self.params.items():
            kind = spec["type"]
            if kind == "float":
                v = trial.suggest_float(key, spec["low"], spec["high"], log=spec.get("log", False))
                v = spec["format"].format(v) if "format" in spec else v
            elif kind == "int":
                v = trial.suggest_int(key, spec["low"], spec["high"], log=spec.get("log", False))
            else:
                v = trial.suggest_categorical(key, list(spec["choices"]))
                if isinstance(spec["choices"], dict):
                    v = spec["choices"][v]
            flat = _dotted(flat, key, v)
        return flat

    def best_config(self, params: dict[str, Any]) -> TrainConfig:
        """The base config (its own n_timesteps) with a trial's parameters."""
        flat = dict(self.base)
        for key, spec in self.params.items():
            if key not in params:
                continue
            v = params[key]
            if spec["type"] == "float" and "format" in spec:
                v = spec["format"].format(v)
            if spec["type"] == "categorical" and isinstance(spec["choices"], dict):
                v = spec["choices"][v]
            flat = _dotted(flat, key, v)
        return validate(flat, source="best trial", env_id=self.env_id)


def storage_from_url(url: str):
    """An Optuna storage: ``journal:PATH`` (JournalFileBackend) or an RDB URL."""
    if url.startswith("journal:"):
        from optuna.storages.journal import JournalFileBackend

        path = Path(url[len("journal:") :])
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            return optuna.storages.JournalStorage(JournalFileBackend(str(path)))
        except OSError as e:
            raise StorageError(f"--storage {url!r}: cannot be written: {e}") from None
    import sqlalchemy.exc
    from sqlalchemy.engine import make_url

    try:  # a URL that does not parse, or names a database without its driver: at once
        parsed = make_url(url)
        parsed.get_dialect()
    except (sqlalchemy.exc.ArgumentError, sqlalchemy.exc.NoSuchModuleError, ValueError) as e:
        raise StorageError(
            f"--storage {url!r}: not an Optuna storage URL (sqlite:///PATH, postgresql://..., "
            f"mysql://... or journal:PATH): {e}"
        ) from None
    engine_kwargs = None
    if parsed.drivername.startswith("sqlite") and parsed.database:
        try:
            Path(parsed.database).parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise StorageError(f"--storage {url!r}: cannot create its folder: {e}") from None
        engine_kwargs = {"connect_args": {"timeout": SQLITE_TIMEOUT_S}}
    for attempt in range(STORAGE_ATTEMPTS):
        try:
            return optuna.storages.RDBStorage(url, engine_kwargs=engine_kwargs)
        except (sqlalchemy.exc.IntegrityError, sqlalchemy.exc.OperationalError) as e:
            # Workers starting together on a new database race to create its tables (the
            # loser fails on the unique alembic_version row); once one has, a retry loads them.
            if attempt == STORAGE_ATTEMPTS - 1:
                raise StorageError(f"--storage {url!r}: cannot be opened: {e}") from None
            time.sleep(0.5 * (attempt + 1))
        except (sqlalchemy.exc.SQLAlchemyError, ValueError) as e:
            raise StorageError(f"--storage {url!r}: cannot be opened: {e}") from None
    raise AssertionError("unreachable")


class StorageError(ValueError):
    """An Optuna storage that cannot be opened (the message names --storage)."""


def make_objective(space: Space, seed: int, worker: str):
    def objective(trial: optuna.Trial) -> float:
        trial.set_user_attr("worker", worker)
        print(f"{worker}: trial {trial.number} started", flush=True)
        try:
            cfg = validate(space.suggest(trial), source=f"trial {trial.number}",
                           env_id=space.env_id)  # fmt: skip
        except ConfigError as e:  # a combination of valid values that is not (batch > rollout)
            trial.set_user_attr("invalid", str(e))
            raise
        # seeds wrap at numpy's 2^32 (--seed 4294967295 failed on trial 2)
        model, _, eval_env, _ = build(cfg, (seed + trial.number) % 2**32)
        callback = TrialEvalCallback(
            trial,
            eval_env,
            n_eval_episodes=cfg.n_eval_episodes,
            eval_freq=max(cfg.eval_freq // cfg.n_envs, 1),
        )
        # a logger without outputs: SB3's own, with no TensorBoard folder and verbose=0, makes
        # an empty SB3-<time> folder in the temporary directory per trial
        model.set_logger(Logger(folder=None, output_formats=[]))
        model.learn(cfg.n_timesteps, callback=callback)
        if callback.pruned:
            raise optuna.TrialPruned(f"pruned after {callback.n_evals} evaluations")
        if callback.n_evals == 0:  # shorter than one evaluation: evaluate once now
            callback.evaluate_now()
        return float(callback.last_mean_reward)

    return objective


class TrialEvalCallback(TaskEvalCallback):
    """Reports every evaluation to the trial and stops training when the pruner says so."""

    def __init__(self, trial: optuna.Trial, eval_env, **kwargs: Any) -> None:
        super().__init__(eval_env, deterministic=True, verbose=0, **kwargs)
        self.trial = trial
        self.n_evals = 0
        self.pruned = False

    def _on_step(self) -> bool:
        if self.eval_freq > 0 and self.n_calls % self.eval_freq == 0:
            super()._on_step()
            self.n_evals += 1
            self.trial.report(float(self.last_mean_reward), self.n_evals)
            if self.trial.should_prune():
                self.pruned = True
                return False
        return True

    def evaluate_now(self) -> None:
        self.n_calls = self.eval_freq
        self._on_step()


def write_best(path: Path, study, space: Space) -> Path:
    """The study's best trial as a config file for ``train/ppo.py --config``."""
    best = study.best_trial
    cfg = space.best_config(best.params)
    header = (
        f"# Best trial of Optuna study {study.study_name!r}: trial {best.number}, value "
        f"{best.value:.4f} (mean evaluation return after {space.trial_base.get('n_timesteps')} "
        f"steps), by train/tune.py with {space.path.name}.\n# Train with: python train/ppo.py "
        f"--config {path}\n"
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}")
    tmp.write_text(header + yaml.safe_dump(cfg.to_sections(), sort_keys=False))
    tmp.replace(path)  # atomic: workers finishing together never leave half a file
    return path


def main(argv: list[str] | None = None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--n-trials", type=int, required=True, help="trials of this worker")
    p.add_argument("--storage", default=DEFAULT_STORAGE, help="Optuna storage URL or journal:PATH")
    p.add_argument("--study", default="ppo_forwardfall", help="study name (workers share it)")
    p.add_argument("--space", default=str(DEFAULT_SPACE), help="search space YAML")
    p.add_argument("--env", default=None, metavar="ID", help="the base config's section")
    p.add_argument("--seed", type=int, default=0, help="trial n trains with seed + n")
    p.add_argument(
        "--trial-timesteps", type=int, default=None, metavar="N",
        help="steps each trial trains (default: the space file's n_timesteps)",
    )  # fmt: skip
    p.add_argument("--best-out", default=None, help="best config (default runs/tune_<study>_best)")
    p.add_argument("overrides", nargs="*", metavar="key=value", help="base config overrides")
    args = p.parse_intermixed_args(argv)
    if args.n_trials < 1:
        p.error(f"--n-trials: must be >= 1, got {args.n_trials}")
    if not 0 <= args.seed <= 2**32 - 1:
        p.error(f"--seed: must be in [0, {2**32 - 1}], got {args.seed}")
    if args.trial_timesteps is not None and args.trial_timesteps < 1:
        p.error(f"--trial-timesteps: must be >= 1, got {args.trial_timesteps}")
    try:
        space = Space(args.space, args.overrides, args.env, args.trial_timesteps)
    except (ConfigError, SpaceError) as e:
        p.error(str(e))

    try:
        pruner = optuna.pruners.MedianPruner(**space.pruner)
    except (TypeError, ValueError) as e:
        p.error(f"{args.space}: pruner: {e}")
    try:
        sampler = optuna.samplers.TPESampler(**space.sampler)
    except (TypeError, ValueError) as e:
        p.error(f"{args.space}: sampler: {e}")
    try:
        storage = storage_from_url(args.storage)
    except StorageError as e:
        p.error(str(e))
    study = optuna.create_study(
        storage=storage,
        study_name=args.study,
        direction="maximize",
        load_if_exists=True,
        pruner=pruner,
        sampler=sampler,
    )
    worker = f"{socket.gethostname()}:{os.getpid()}"
    study.optimize(
        make_objective(space, args.seed, worker), n_trials=args.n_trials, catch=(ConfigError,)
    )
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if done:
        best = RUNS / f"tune_{args.study}_best.yaml"
        best = Path(args.best_out) if args.best_out else best
        write_best(best, study, space)
        print(f"best trial {study.best_trial.number} ({study.best_value:.4f}); config: {best}")
    else:
        print("no completed trial yet: no best config written")
    return study


if __name__ == "__main__":
    main()
