"""Independent seeds: every environment's seed from SeedSequence(run seed), and --seeds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("stable_baselines3")

import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402

from fallenv.envs import ForwardFallEnv
from train import ppo
from train.common import config as tc
from train.common import seeds, training

ROOT = Path(__file__).resolve().parent.parent
TINY = ["n_timesteps=2000", "n_envs=4", "n_steps=128", "batch_size=128", "n_epochs=1",
        "eval_freq=100000", "n_eval_episodes=2", "checkpoint_freq=100000"]  # fmt: skip


def test_env_seeds_come_from_seed_sequence_spawn():
    train, evaluation = seeds.env_seeds(7, 4, 3)
    a, b = np.random.SeedSequence(7).spawn(2)
    block = a.spawn(1)[0]
    assert train == [int(s.generate_state(1, np.uint64)[0]) for s in block.spawn(4)]
    assert evaluation == [int(s.generate_state(1, np.uint64)[0]) for s in b.spawn(3)]


def test_run_seeds_share_no_seed_and_no_scenario_stream():
    """Seeds 0 and 1 (s + i would overlap in 31 of 32 environments) share nothing."""
    by_seed = {s: seeds.env_seeds(s, 32, 8) for s in (0, 1)}
    flat = {s: set(t) | set(e) for s, (t, e) in by_seed.items()}
    assert len(flat[0]) == 40 and not flat[0] & flat[1]
    # a resumed segment gets fresh training seeds, the same evaluation seeds
    seg1 = seeds.env_seeds(0, 32, 8, segment=1)
    assert not set(seg1[0]) & set(by_seed[0][0]) and seg1[1] == by_seed[0][1]

    kw = tc.load(ROOT / "configs" / "ppo.yaml").env_arguments()
    env = ForwardFallEnv(**kw)

    def first_v0(seed):
        env.reset(seed=seed)
        return env.scenario.v0

    firsts = {s: [first_v0(x) for x in t] for s, (t, _) in by_seed.items()}
    assert not set(firsts[0]) & set(firsts[1])


@pytest.mark.slow
def test_vecenv_is_seeded_after_ppo_construction():
    """PPO(seed=s) seeds the VecEnv s + i; build() must give it the spawned streams after."""
    cfg = tc.load(ROOT / "configs" / "ppo.yaml", TINY)
    model, _, eval_env, _ = training.build(cfg, seed=5)
    model.get_env().reset()  # what learn() does first
    eval_env.reset()
    train_seeds, eval_seeds = seeds.env_seeds(5, cfg.n_envs)
    single = ForwardFallEnv(**cfg.env_arguments())
    for vec, streams in ((model.get_env(), train_seeds), (eval_env, eval_seeds)):
        batch = vec.unwrapped.batch
        for i, s in enumerate(streams):
            single.reset(seed=s)
            assert batch.scenario(i).v0 == single.scenario.v0
            single.reset(seed=5 + i)
            assert batch.scenario(i).v0 != single.scenario.v0  # not SB3's s + i


def test_parse_seeds():
    assert seeds.parse_seeds("0-4") == [0, 1, 2, 3, 4]
    assert seeds.parse_seeds("3,1,7-8") == [3, 1, 7, 8]
    for bad in ("4-0", "a", "1,1", "-1", "", "0-4294967296"):
        with pytest.raises(ValueError, match="--seeds"):
            seeds.parse_seeds(bad)
    with pytest.raises(ValueError, match="at most 1000 runs"):  # refused before any list
        seeds.parse_seeds("0-4294967295")


@pytest.mark.slow
def test_multi_seed_runs_each_seed_in_its_folder(tmp_path, monkeypatch):
    monkeypatch.setattr(ppo, "cores", lambda: 2)
    runs = ppo.main(["--seeds", "0-1", "--runs-dir", str(tmp_path), "--no-eval", *TINY])
    assert runs == [
        tmp_path / "ForwardFall-v0" / "ppo_seed0",
        tmp_path / "ForwardFall-v0" / "ppo_seed1",
    ]
    for seed, run in enumerate(runs):
        assert (run / "model.zip").is_file(), (run / "train.log").read_text()
        saved = yaml.safe_load((run / "config.yaml").read_text())
        assert saved["run"]["seed"] == seed
        assert saved["fallenv"]["torch_threads"] == 1  # 2 runs at once on 2 cores: 1 thread each
        assert "threads: torch 1, numba 1" in (run / "train.log").read_text()
    # a second launch refuses to overwrite them, before starting anything
    with pytest.raises(SystemExit, match="already hold runs"):
        ppo.main(["--seeds", "0-1", "--runs-dir", str(tmp_path), "--no-eval", *TINY])

    # the same seeds as tasks of a two-worker Dask cluster: the same models, bit for bit
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as started:  # fmt: skip
        remote = ppo.main(["--seeds", "0-1", "--runs-dir", str(tmp_path / "cluster"),
                           "--no-eval", "--threads", "1", "--cluster", started.scheduler_address,
                           *TINY])  # fmt: skip
    for run, there in zip(runs, remote, strict=True):
        assert "threads: torch 1, numba 1" in (there / "train.log").read_text()
        here_params = PPO.load(run / "model.zip", device="cpu").policy.state_dict()
        there_params = PPO.load(there / "model.zip", device="cpu").policy.state_dict()
        assert all(torch.equal(here_params[k], there_params[k]) for k in here_params)


def test_multi_seed_checks_the_config_before_starting(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        ppo.main(["--seeds", "0-1", "--runs-dir", str(tmp_path), "gamma=2.0"])
    assert exit_.value.code == 2 and "gamma" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())
