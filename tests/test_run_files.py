"""Loading a run executes nothing from it (``train.common.run_files``): a command planted in
each pickle of a run folder does not run when the project evaluates, replays or resumes it, and a
corrupted, empty or truncated file is an error that names it."""

from __future__ import annotations

import base64
import contextlib
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

import agents
from agents.ppo import model_files
from train import ppo
from train.common import run_files as rf

pytestmark = pytest.mark.slow  # a short training run

TINY = ["--timesteps", "2048", "n_envs=2", "n_steps=512", "batch_size=256", "n_epochs=1",
        "eval_freq=100000000", "checkpoint_freq=1024"]  # fmt: skip


class _Plant:
    """Unpickling this creates ``marker``: what a planted command would do."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):
        return (Path.touch, (Path(self.marker),))


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    return ppo.main(["--out", str(tmp_path_factory.mktemp("safe") / "run"), "--no-eval", *TINY])


def _planted_copy(run: Path, tmp_path: Path) -> tuple[Path, Path]:
    """A copy of ``run`` whose every pickle (vecnormalize.pkl, the cloudpickled entries of each
    zip's data, the checkpoints') creates the marker when unpickled."""
    copy, marker = tmp_path / "planted", tmp_path / "PWNED"
    shutil.copytree(run, copy)
    payload = pickle.dumps(_Plant(marker))
    for pkl in copy.rglob("*.pkl"):
        pkl.write_bytes(payload)
    serialized = base64.b64encode(payload).decode()
    for z in copy.rglob("*.zip"):
        with zipfile.ZipFile(z) as src:
            members = {n: src.read(n) for n in src.namelist()}
        data = json.loads(members["data"])
        for value in data.values():
            if isinstance(value, dict) and ":serialized:" in value:
                value[":serialized:"] = serialized
        members["data"] = json.dumps(data).encode()
        with zipfile.ZipFile(z, "w") as dst:
            for name, content in members.items():
                dst.writestr(name, content)
    return copy, marker


def test_the_plant_works_on_sb3s_own_loaders(run, tmp_path):
    """The test's premise: SB3's loaders run the planted commands (so ours must not)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    copy, marker = _planted_copy(run, tmp_path)
    with contextlib.suppress(Exception):  # the payload is no VecNormalize; it has run by then
        VecNormalize.load(str(copy / "vecnormalize.pkl"), None)
    assert marker.exists()
    marker.unlink()
    with contextlib.suppress(Exception):
        PPO.load(copy / "model.zip", device="cpu")
    assert marker.exists()


def test_evaluation_replay_and_resume_execute_nothing_from_the_run(run, tmp_path):
    copy, marker = _planted_copy(run, tmp_path)
    policy = agents.make("ppo", run=copy)  # evaluation and replay load the policy this way
    obs = np.zeros(policy.frame, np.float32)
    policy.reset(None)
    assert policy.act(obs).shape == (1,)
    shutil.rmtree(copy / "checkpoints")
    (copy / "model.zip").unlink()  # resume from the (planted) final files' checkpoint copy
    shutil.copytree(run / "checkpoints", copy / "checkpoints")
    for pkl in (copy / "checkpoints").glob("*.pkl"):
        pkl.write_bytes(pickle.dumps(_Plant(marker)))
    ppo.main(["--resume", str(copy), "--no-eval", "--timesteps", "3072"])
    assert not marker.exists()


def test_the_policy_acts_as_sb3s_load_of_the_same_files(run):
    from stable_baselines3 import PPO

    ours = agents.make("ppo", run=run)
    theirs = PPO.load(run / "model.zip", device="cpu")
    stats = rf.load_statistics(run / "vecnormalize.npz")
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs = rng.normal(size=ours.frame).astype(np.float32)
        ours.reset(None)
        z = np.clip((obs - stats.obs_mean) / np.sqrt(stats.obs_var + stats.epsilon),
                    -stats.clip_obs, stats.clip_obs).astype(np.float32)  # fmt: skip
        want, _ = theirs.predict(z, deterministic=True)
        np.testing.assert_allclose(ours.act(obs), np.clip(want, -1, 1), rtol=1e-6)


@pytest.mark.parametrize("damage", ["empty", "truncated", "garbage", "weights_with_code"])
@pytest.mark.parametrize("which", ["model.zip", "vecnormalize.npz"])
def test_a_damaged_file_is_an_error_that_names_it(run, tmp_path, damage, which):
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    path = copy / which
    content = path.read_bytes()
    if damage == "empty":
        path.write_bytes(b"")
    elif damage == "truncated":
        path.write_bytes(content[: len(content) // 2])
    elif damage == "garbage":
        path.write_bytes(b"not a file of train/ppo.py" * 10)
    elif which == "model.zip":  # a policy.pth that is a pickle of code: weights_only refuses
        import torch

        with zipfile.ZipFile(path) as src:
            members = {n: src.read(n) for n in src.namelist()}
        buffer = tmp_path / "evil.pth"
        torch.save({"x": _Plant(tmp_path / "PWNED")}, buffer)
        members["policy.pth"] = buffer.read_bytes()
        with zipfile.ZipFile(path, "w") as dst:
            for name, data in members.items():
                dst.writestr(name, data)
    else:  # an .npz holding an object array (a pickle): allow_pickle=False refuses
        np.savez(path, obs_mean=np.array([_Plant(tmp_path / "PWNED")], dtype=object))
    with pytest.raises(rf.RunFileError, match=which.replace(".", r"\.")):
        model_files(copy)
    assert not (tmp_path / "PWNED").exists()


def test_an_older_run_without_npz_says_what_to_do(run, tmp_path):
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    (copy / "vecnormalize.npz").unlink()
    with pytest.raises(rf.RunFileError, match="--trust"):
        model_files(copy)
    assert rf.main(["--trust", str(copy / "vecnormalize.pkl")]) == 0
    assert model_files(copy)[1] == copy / "vecnormalize.npz"


def test_atomic_write_leaves_the_old_file_when_the_writer_fails(tmp_path):
    path = tmp_path / "model.zip"
    path.write_bytes(b"old")

    def fail(tmp: Path) -> None:
        tmp.write_bytes(b"half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        rf.atomic_write(path, fail)
    assert path.read_bytes() == b"old" and list(tmp_path.iterdir()) == [path]
