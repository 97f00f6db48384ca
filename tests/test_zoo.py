"""configs/ppo.yaml is an rl-baselines3-zoo config: rl-zoo3's own loader builds PPO from it."""

from __future__ import annotations

import argparse
import inspect
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402

from train.common import config as tc  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "configs" / "ppo.yaml"
ZOO_KEYS = {"n_timesteps", "n_envs", "policy", "normalize", "env_kwargs", "policy_kwargs"}


def test_env_sections_hold_only_keys_rl_zoo_knows():
    """rl-zoo3 passes every key it does not handle itself to PPO(...): they must all fit."""
    from fallenv.envs.registration import registered_ids

    data = tc.read_yaml(CONFIG)
    ppo_params = set(inspect.signature(PPO.__init__).parameters)
    sections = tc.env_ids(data)
    assert sections[0] == tc.ENV_ID and set(sections) <= set(registered_ids())
    assert set(data) == {*sections, tc.PROJECT}  # rl-zoo3 reads only the env id's entry
    for env_id in sections:
        unknown = set(data[env_id]) - ZOO_KEYS - ppo_params
        assert not unknown, (env_id, unknown)
        assert not any(tc.SETTINGS[k].project for k in data[env_id])
        assert tc.load(CONFIG, env_id=env_id).env_id == env_id
    assert all(tc.SETTINGS[k].project for k in data[tc.PROJECT])


def test_rl_zoo3_loads_the_config_with_its_own_loader(tmp_path):
    pytest.importorskip("rl_zoo3")
    from rl_zoo3.exp_manager import ExperimentManager
    from stable_baselines3.common.vec_env import VecNormalize

    import fallenv  # noqa: F401  (what --gym-packages fallenv does)

    exp = ExperimentManager(
        argparse.Namespace(),
        "ppo",
        tc.ENV_ID,
        str(tmp_path / "logs"),
        hyperparams={"n_envs": 2, "n_steps": 64, "batch_size": 64},
        config=str(CONFIG),
        seed=0,
        verbose=0,
        device="cpu",
    )
    model, saved = exp.setup_experiment()
    assert isinstance(model, PPO) and model.n_steps == 64 and model.n_envs == 2
    assert saved["learning_rate"] == "lin_1.0e-3"
    assert model.learning_rate(1.0) == pytest.approx(1e-3) and model.learning_rate(0.5) == 5e-4
    assert model.gamma == 0.99 and model.use_sde and model.policy.log_std_init == -2.0
    assert isinstance(model.get_env(), VecNormalize)
    env = model.get_env().venv.envs[0].unwrapped
    assert env.config.max_torque == 150.0 and env.config.v0 == (0.0, 1.0)
    assert not {"torch_threads", "eval_freq", "checkpoint_freq"} & set(saved)
