"""The conventions Gymnasium's wrappers, SB3 and an installed wheel rely on."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.wrappers import TimeAwareObservation

import fallenv  # noqa: F401
from fallenv.envs.paper import RESET_OPTIONS
from fallenv.envs.sb3 import ForwardFallSB3VecEnv
from fallenv.reproduce import load_config

ROOT = Path(__file__).resolve().parent.parent


def test_the_spec_knows_the_episode_length_and_time_aware_wrappers_work():
    env = gym.make("ForwardFall-v0")
    assert env.spec.max_episode_steps == 300 == env.unwrapped.max_episode_steps
    obs, _ = TimeAwareObservation(env).reset(seed=0)
    assert obs.shape == (13,)


def test_a_longer_t_max_runs_to_its_end_with_the_matching_limit():
    env = gym.make("ForwardFall-v0", mode="baseline", t_max=4.0, max_episode_steps=400)
    env.reset(seed=0)
    steps = 0
    while True:
        steps += 1
        *_, terminated, truncated, info = env.step(np.zeros(1, np.float32))
        if terminated or truncated:
            break
    assert steps == 400 and info["t"] == pytest.approx(4.0)


def test_a_longer_t_max_cut_by_the_registered_limit_says_what_to_pass():
    env = gym.make("ForwardFall-v0", mode="baseline", t_max=4.0)
    env.reset(seed=0)
    for _ in range(300):
        *_, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
    assert truncated and not terminated
    with pytest.warns(UserWarning, match=r"t_max=4.0 s is 400 steps.*max_episode_steps=400"):
        env.reset(seed=1)
    with pytest.warns(UserWarning, match="max_episode_steps=400"):
        gym.make_vec("ForwardFall-v0", num_envs=2, t_max=4.0)


def test_no_word_when_the_limit_is_given_or_the_episode_ends_itself(recwarn):
    for kwargs in ({"t_max": 4.0, "max_episode_steps": 400}, {"t_max": 2.0}, {}):
        env = gym.make("ForwardFall-v0", mode="baseline", **kwargs)
        env.reset(seed=0)
        while True:
            *_, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
            if terminated or truncated:
                break
        env.reset(seed=1)
        gym.make_vec("ForwardFall-v0", num_envs=2, **kwargs)
    assert not [w for w in recwarn if "max_episode_steps" in str(w.message)]


def test_dt_and_real_time_render_fps():
    for control_dt, fps in ((0.01, 100), (0.02, 50)):
        env = gym.make("ForwardFall-v0", control_dt=control_dt)
        assert env.unwrapped.dt == control_dt and env.metadata["render_fps"] == fps
        venv = gym.make_vec("ForwardFall-v0", num_envs=2, control_dt=control_dt)
        assert venv.unwrapped.dt == control_dt and venv.metadata["render_fps"] == fps


@pytest.mark.parametrize("vectorization_mode", ["vector_entry_point", "sync"])
def test_missing_times_are_the_same_float_in_single_and_vector_envs(vectorization_mode):
    _, info = gym.make("ForwardFall-v0").reset(seed=0)
    assert isinstance(info["touchdown_time"], float) and info["touchdown_time"] == math.inf
    venv = gym.make_vec("ForwardFall-v0", num_envs=2, vectorization_mode=vectorization_mode)
    _, infos = venv.reset(seed=0)
    for key in ("touchdown_time", "peak_time"):
        assert infos[key].dtype == np.float64 and (infos[key] == np.inf).all()


def test_frames_have_the_asked_size_in_every_front_end():
    env = gym.make("ForwardFall-v0", render_mode="rgb_array", width=320, height=200)
    env.reset(seed=0)
    assert env.render().shape == (200, 320, 3)
    venv = gym.make_vec("ForwardFall-v0", num_envs=2, render_mode="rgb_array", width=160, height=96)
    venv.reset(seed=0)
    assert all(frame.shape == (96, 160, 3) for frame in venv.render())
    sb3 = ForwardFallSB3VecEnv(2, seed=0, render_mode="rgb_array", width=64, height=48)
    sb3.reset()
    assert [image.shape for image in sb3.get_images()] == [(48, 64, 3)] * 2
    with pytest.raises(ValueError, match="width and height"):
        gym.make("ForwardFall-v0", width=8)
    with pytest.raises(ValueError, match="render_mode"):
        ForwardFallSB3VecEnv(2, render_mode="human")


def test_reset_options_are_public():
    assert set(RESET_OPTIONS) == {
        "arm_angle_deg", "phi0", "lam", "v0", "ground_stiffness", "ground_damping",
        "dynamics", "adhesive",
    }  # fmt: skip


@pytest.mark.slow
def test_an_installed_wheel_runs_fallenv_reproduce(tmp_path):
    """The wheel holds the package and its data: fallenv-reproduce works from it (built from a
    copy of the checkout, as setuptools builds in the source tree).

    The script runs one short curve with ``NUMBA_DISABLE_JIT=1``: numba keys its cache on a
    kernel's source path, so from the wheel's copy every kernel would compile cold (45 s of
    this suite's time for what every other test compiles and checks); the packaged
    ``paper_figures.yaml`` is read and checked from the wheel as the default configuration."""
    import shutil

    source = tmp_path / "source"
    skip = (".git", ".venv", "venv", "runs", "build", "*.egg-info", "__pycache__", ".*_cache")
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(*skip))
    wheels = tmp_path / "wheels"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(wheels), str(source)],
        check=True, capture_output=True,
    )  # fmt: skip
    wheel = next(wheels.glob("fallenv-*.whl"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = str(venv / "bin" / "python")
    where = "import sysconfig; print(sysconfig.get_path('purelib'))"
    site = Path(subprocess.run([python, "-c", where], check=True, capture_output=True, text=True)
                .stdout.strip())  # fmt: skip
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site),
         str(wheel)],
        check=True, capture_output=True,
    )  # fmt: skip
    # The dependencies come from this interpreter's site-packages as a plain path entry (not as
    # a site dir: its .pth files, among them this checkout's editable install, stay unread).
    (site / "deps.pth").write_text(sysconfig.get_path("purelib") + "\n")
    names = {p.name for p in site.iterdir()}
    assert {"fallenv", "agents", "train"} <= names  # train/ and agents/ too, for the scripts
    assert (site / "fallenv" / "data" / "paper_figures.yaml").is_file()
    work = tmp_path / "elsewhere"
    work.mkdir()
    found = subprocess.run(
        [python, "-c", "import fallenv; print(fallenv.__file__)"],
        cwd=work, check=True, capture_output=True, text=True,
    )  # fmt: skip
    assert found.stdout.startswith(str(site)), found.stdout
    packaged = subprocess.run(
        [python, "-c", "import json, fallenv.reproduce as r; print(json.dumps(r.load_config()))"],
        cwd=work, check=True, capture_output=True, text=True,
    )  # fmt: skip
    assert json.loads(packaged.stdout) == load_config()  # the checkout's figures, from the wheel
    one_curve = {"defaults": {"arm_angle_deg": 13.5, "v0": 0.0, "lam": 4.0,
                              "ground_stiffness": 16000.0, "ground_damping": 1000.0},
                 "figures": {"fig4": {"title": "one curve", "layout": "histories_and_peaks",
                                      "t_max": 1.6, "panels": [{"label": "a", "fixed": {},
                                                                "curves": [{}]}]}}}  # fmt: skip
    (work / "one.yaml").write_text(yaml.safe_dump(one_curve))
    script = site / "bin" / "fallenv-reproduce"  # the wheel's console script
    out = subprocess.run(
        [python, str(script), "--out", "figs", "--config", "one.yaml"], cwd=work,
        capture_output=True, text=True, timeout=600, env={**os.environ, "NUMBA_DISABLE_JIT": "1"},
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    rows = (work / "figs" / "paper_figures.csv").read_text().splitlines()
    assert len(rows) == 2 and (work / "figs" / "fig4.png").is_file()
