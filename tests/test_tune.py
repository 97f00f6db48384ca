"""train/tune.py: Optuna workers sharing one study, pruning, and the best config."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import yaml

optuna = pytest.importorskip("optuna")
pytest.importorskip("stable_baselines3")

from train import tune  # noqa: E402
from train.common import config as tc  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
BASE = ["n_envs=4", "n_steps=128", "batch_size=128", "n_epochs=1"]


def _space(tmp_path: Path, **extra) -> Path:
    space = {
        "base_config": str(ROOT / "configs" / "ppo.yaml"),
        "n_timesteps": 1024,
        "eval_freq": 512,
        "n_eval_episodes": 2,
        "pruner": {"n_startup_trials": 1, "n_warmup_steps": 0},
        "sampler": {"n_startup_trials": 2},
        "params": {
            "learning_rate": {
                "type": "float",
                "low": 1.0e-4,
                "high": 3.0e-3,
                "log": True,
                "format": "lin_{}",
            },
            "gamma": {"type": "categorical", "choices": [0.95, 0.99]},
            "policy_kwargs.net_arch": {
                "type": "categorical",
                "choices": {"small": [16], "wide": [32, 32]},
            },
        },  # fmt: skip
        **extra,
    }
    path = tmp_path / "space.yaml"
    path.write_text(yaml.safe_dump(space))
    return path


def test_default_space_is_valid():
    space = tune.Space(tune.DEFAULT_SPACE)
    assert space.base_path == ROOT / "configs" / "ppo.yaml"
    assert "learning_rate" in space.params


@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({"learnin_rate": {"type": "float", "low": 0.1, "high": 0.2}}, "learnin_rate"),
        ({"gamma": {"type": "float", "low": 0.9, "high": 1.5}}, r"gamma: must be in \(0, 1\]"),
        ({"gamma": {"type": "uniform", "low": 0.9, "high": 0.99}}, "type: one of"),
        ({"n_steps": {"type": "categorical", "choices": []}}, "choices"),
        ({"policy_kwargs.net_arc": {"type": "categorical", "choices": [1]}}, "net_arc"),
        ({"gamma": {"type": "float", "low": "abc", "high": 0.99}}, "low must be a finite number"),
        ({"gamma": {"type": "float", "low": 0.99, "high": 0.9}}, "needs low <= high"),
        (
            {"ent_coef": {"type": "float", "low": 0.0, "high": 0.01, "log": True}},
            r"ent_coef: log: true needs low > 0",
        ),
        (
            {"ent_coef": {"type": "float", "low": 0.001, "high": 0.01, "log": "yes"}},
            "log must be true or false",
        ),
        (
            {"n_steps": {"type": "float", "low": 64, "high": 512}},
            "n_steps: type float samples floats, but n_steps is int",
        ),
        ({"n_steps": {"type": "int", "low": 64.5, "high": 512}}, "low must be an integer"),
        (
            {"learning_rate": {"type": "float", "low": 1e-4, "high": 1e-3, "format": "lin_{x}"}},
            "format must be a str.format pattern",
        ),
    ],
)
def test_bad_spaces_are_usage_errors(tmp_path, capsys, params, match):
    path = _space(tmp_path, params=params)
    with pytest.raises(SystemExit) as exit_:
        tune.main(["--n-trials", "1", "--space", str(path), "--storage", "sqlite://"])
    assert exit_.value.code == 2
    assert re.search(match, capsys.readouterr().err)


def test_trial_budget_on_the_command_line_and_base_config_beside_the_space(tmp_path, capsys):
    space = tune.Space(tune.DEFAULT_SPACE, trial_timesteps=2048)
    assert space.trial_base["n_timesteps"] == 2048
    assert space.best_config({}).n_timesteps == tune.Space(tune.DEFAULT_SPACE).base["n_timesteps"]
    copy = tmp_path / "tune.yaml"
    copy.write_text(tune.DEFAULT_SPACE.read_text())
    with pytest.raises(SystemExit):
        tune.main(["--n-trials", "1", "--space", str(copy), "--storage", "sqlite://"])
    err = capsys.readouterr().err
    assert "base_config 'ppo.yaml' is read from the space file's folder" in err
    assert str(tmp_path / "ppo.yaml") in err
    with pytest.raises(SystemExit):
        tune.main(["--n-trials", "1", "--trial-timesteps", "0", "--storage", "sqlite://"])
    assert "--trial-timesteps: must be >= 1" in capsys.readouterr().err


def _worker(tmp_path: Path, storage: str, name: str) -> subprocess.Popen:
    argv = [sys.executable, str(ROOT / "train" / "tune.py"), "--n-trials", "2",
            "--storage", storage, "--study", "shared", "--space", str(_space(tmp_path)),
            "--best-out", str(tmp_path / f"best_{name}.yaml"), *BASE]  # fmt: skip
    env = {**os.environ, "NUMBA_NUM_THREADS": "1"}
    return subprocess.Popen(argv, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)  # fmt: skip


@pytest.mark.slow
def test_two_workers_share_one_sqlite_study(tmp_path):
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    procs = {name: _worker(tmp_path, storage, name) for name in ("a", "b")}
    outputs = {name: p.communicate(timeout=540)[0] for name, p in procs.items()}
    for name, p in procs.items():
        assert p.returncode == 0, outputs[name]
    study = optuna.load_study(study_name="shared", storage=storage)
    trials = study.trials
    assert len(trials) == 4  # 2 per worker, none lost
    assert sorted(t.number for t in trials) == [0, 1, 2, 3]  # none run twice
    done = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    assert all(t.state in done for t in trials), [t.state for t in trials]
    by_worker: dict[str, set[int]] = {}
    for t in trials:
        by_worker.setdefault(t.user_attrs["worker"], set()).add(t.number)
    assert len(by_worker) == 2 and all(len(v) == 2 for v in by_worker.values())
    for name, out in outputs.items():  # each worker ran exactly the trials it is credited with
        started = {int(line.split("trial ")[1].split()[0]) for line in out.splitlines()
                   if " started" in line}  # fmt: skip
        assert started in by_worker.values(), (name, out)
    # each worker wrote the study's best so far as a config train/ppo.py accepts
    best = tc.load(tmp_path / "best_b.yaml")
    assert best.n_timesteps == tc.load(ROOT / "configs" / "ppo.yaml").n_timesteps
    assert best.gamma in (0.95, 0.99) and best.learning_rate.startswith("lin_")


class _AlwaysPrune(optuna.pruners.BasePruner):
    def prune(self, study, trial) -> bool:
        return True


@pytest.mark.slow
def test_a_pruned_trial_stops_training_at_its_first_evaluation(tmp_path):
    space = tune.Space(_space(tmp_path, n_timesteps=4096), BASE)
    study = optuna.create_study(direction="maximize", pruner=_AlwaysPrune())
    study.optimize(tune.make_objective(space, 0, "test"), n_trials=1)
    (trial,) = study.trials
    assert trial.state == optuna.trial.TrialState.PRUNED
    assert list(trial.intermediate_values) == [1]  # reported once, then stopped


@pytest.mark.slow
def test_a_trial_leaves_nothing_in_the_temporary_directory(tmp_path, monkeypatch):
    # SB3's default logger (no TensorBoard, verbose=0) made an empty SB3-<time> folder there
    temp = tmp_path / "temp"
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))
    space = tune.Space(_space(tmp_path, n_timesteps=1024), BASE)
    study = optuna.create_study(direction="maximize")
    study.optimize(tune.make_objective(space, 0, "test"), n_trials=1)
    assert study.trials[0].state == optuna.trial.TrialState.COMPLETE
    assert list(temp.glob("SB3-*")) == []


def test_journal_storage_url(tmp_path):
    storage = tune.storage_from_url(f"journal:{tmp_path / 'j' / 'tune.log'}")
    study = optuna.create_study(storage=storage, study_name="j", direction="maximize")
    study.optimize(lambda t: t.suggest_float("x", 0, 1), n_trials=2)
    assert len(optuna.load_study(study_name="j", storage=storage).trials) == 2


@pytest.mark.parametrize(
    "storage", ["notaurl", "foo://bar", "postgresql+nodriver://u@h/db", "journal:/proc/1/x/t.log"]
)
def test_a_storage_that_cannot_be_opened_is_a_usage_error_at_once(storage, capsys):
    import time

    start = time.perf_counter()
    with pytest.raises(SystemExit) as exit_:
        tune.main(["--n-trials", "1", "--storage", storage])
    assert exit_.value.code == 2 and "--storage" in capsys.readouterr().err
    assert time.perf_counter() - start < 5.0  # no retries for a URL that cannot work


def test_unknown_pruner_or_sampler_arguments_are_named(tmp_path, capsys):
    space = yaml.safe_load((ROOT / "configs" / "tune.yaml").read_text())
    space["base_config"] = str(ROOT / "configs" / "ppo.yaml")
    space["pruner"] = {"n_startup_trails": 3}
    path = tmp_path / "space.yaml"
    path.write_text(yaml.safe_dump(space))
    with pytest.raises(SystemExit) as exit_:
        tune.main(["--n-trials", "1", "--space", str(path), "--storage", "sqlite:///:memory:"])
    assert exit_.value.code == 2 and "pruner" in capsys.readouterr().err
