"""train/enjoy.py: replay a run's policy; the video path, headless."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from train import enjoy, ppo  # noqa: E402

TINY = ["n_timesteps=1000", "n_envs=4", "n_steps=128", "batch_size=128", "n_epochs=1",
        "eval_freq=100000", "n_eval_episodes=2", "checkpoint_freq=100000"]  # fmt: skip


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    return ppo.main(["--out", str(tmp_path_factory.mktemp("enjoy") / "run"), "--no-eval", *TINY])


@pytest.mark.slow
def test_video_of_two_falls_headless(run, tmp_path, monkeypatch):
    moviepy = pytest.importorskip("moviepy")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    out = tmp_path / "fall.mp4"
    results = enjoy.main([str(run), "--episodes", "2", "--video", str(out), "v0=0.5"])
    assert [r["v0"] for r in results] == [0.5, 0.5]
    assert out.is_file() and sorted(os.listdir(tmp_path)) == ["fall.mp4"]  # no folder left
    clip = moviepy.VideoFileClip(str(out))
    assert clip.size == [600, 400] and clip.fps == 100  # one frame per 10 ms control step
    assert clip.duration > 0.1  # both falls (each reset frame plus one frame per step)
    clip.close()


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["{run}", "vo=0.5"], "unknown reset option.*vo.*allowed.*v0"),
        (["{run}", "v0=20.0"], "v0"),
        (["{run}", "--episodes", "0"], "--episodes: must be >= 1"),
        (["{run}", "--video", "{tmp}/fall.gif"], "FILE.mp4"),
        (["{run}", "--video", "{tmp}/no/such/fall.mp4"], "does not exist"),
        (["{tmp}/missing"], "no such run folder"),
    ],
)
def test_inputs_are_checked_first(run, tmp_path, capsys, argv, match):
    import re

    with pytest.raises(SystemExit) as exit_:
        enjoy.main([a.format(run=run, tmp=tmp_path) for a in argv])
    assert exit_.value.code == 2 and re.search(match, capsys.readouterr().err)
    assert not list(tmp_path.iterdir())
