"""Replay a trained run's policy in a window, or record it to an MP4.

    python train/enjoy.py RUN                         # a pygame window, 3 falls
    python train/enjoy.py RUN --episodes 5 v0=0.8     # each fall at v0 = 0.8 m/s
    python train/enjoy.py RUN --video fall.mp4        # no window: an MP4 of the falls

(RUN: a run folder of train/ppo.py, e.g. runs/ForwardFall-v0/ppo_seed0.)

The policy is the run's, loaded as the evaluation loads it (``agents.make("ppo", run=...)``:
deterministic actions, frozen VecNormalize statistics), on the environment the run was trained
on (its environment id and ``env_kwargs``). ``key=value`` arguments are scenario overrides,
passed to every ``reset`` as ``options`` (the environment's: v0, ground_stiffness, ...);
whatever they do not fix is drawn from the run's ranges with ``--seed`` (episode i: seed + i).

Without ``--video`` it renders in ``render_mode="human"`` (a pygame window; needs pygame-ce).
With ``--video FILE.mp4`` it renders ``rgb_array`` frames through Gymnasium's ``RecordVideo``
(needs moviepy: ``pip install -e ".[video]"``) into one file holding every episode, one frame
per control step played in real time; it works headless. Every input is checked before a
window opens or a file is written.
"""

from __future__ import annotations

import argparse
import os
import shutil
import uuid
from pathlib import Path

import fallenv  # noqa: F401 - before torch: sets the OpenMP wait policy first

# isort: split

import yaml

import agents
from agents.ppo import model_files, which_option
from train.common.config import ConfigError, read_run_config
from train.common.runner import make_env


def parse_options(items: list[str]) -> dict:
    """``key=value`` scenario overrides (values are YAML: ``v0=0.5``)."""
    options = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise ValueError(f"scenario override {item!r} must look like key=value")
        try:
            options[key.strip()] = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise ValueError(f"scenario override {item!r}: not YAML: {e}") from e
    return options


def play(env, policy, episodes: int, options: dict, seed: int) -> list[dict]:
    """Play ``episodes`` falls; the final ``info`` of each."""
    results = []
    for i in range(episodes):
        obs, _ = env.reset(seed=seed + i, options=options or None)
        policy.reset(env.unwrapped)
        while True:
            obs, _, terminated, truncated, info = env.step(policy.act(obs))
            if terminated or truncated:
                break
        scenario = env.unwrapped.scenario
        results.append({"v0": scenario.v0, **info})
        outcome = (
            "arrested"
            if info["arrested"]
            else "trunk impact"
            if info["trunk_impact"]
            else "not arrested"
        )
        peak = f"peak {info['peak_force_y']:.0f} N" if info["arrested"] else "no peak counted"
        print(f"fall {i}: v0 = {scenario.v0:.2f} m/s, {outcome}, {peak}", flush=True)
    return results


def main(argv: list[str] | None = None) -> list[dict]:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run", help="run folder of train/ppo.py")
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--video", default=None, metavar="FILE.mp4", help="record instead of a window")
    p.add_argument("--which", type=which_option, default="final",
                   help="PPO model: final, best or the steps of a checkpoint")  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="episode i resets with seed + i")
    p.add_argument("overrides", nargs="*", metavar="key=value", help="scenario overrides")
    args = p.parse_intermixed_args(argv)

    # Every input before a window or a file.
    run = Path(args.run)
    if not run.is_dir():
        p.error(f"{run}: no such run folder")
    if args.episodes < 1:
        p.error(f"--episodes: must be >= 1, got {args.episodes}")
    if args.seed < 0:
        p.error(f"--seed: must be >= 0, got {args.seed}")
    video = Path(args.video) if args.video else None
    if video is not None:
        if video.suffix != ".mp4":
            p.error(f"--video: expected a FILE.mp4, got {video}")
        if not video.parent.is_dir():
            p.error(f"--video: folder {video.parent} does not exist")
        if not os.access(video.parent, os.W_OK | os.X_OK) or video.is_dir():
            p.error(f"--video: {video} cannot be written")
        try:
            import moviepy  # noqa: F401
        except ImportError:
            p.error('--video needs moviepy: pip install -e ".[video]"')
    try:
        model_files(run, args.which)
        cfg = read_run_config(run)[0]
        env_id, env_kwargs = cfg.env_id, cfg.env_arguments()
        options = parse_options(args.overrides)
        make_env(env_id, **env_kwargs).reset(seed=args.seed, options=options or None)
        policy = agents.make("ppo", run=run, which=args.which)  # a corrupted file: named here
    except (FileNotFoundError, ConfigError, ValueError, TypeError) as e:
        p.error(str(e))

    if video is None:
        env = make_env(env_id, render_mode="human", **env_kwargs)
        try:
            return play(env, policy, args.episodes, options, args.seed)
        finally:
            env.close()

    from gymnasium.wrappers import RecordVideo

    # a folder of its own that does not exist yet (RecordVideo warns about existing ones)
    folder = video.parent / f".enjoy-{uuid.uuid4().hex[:12]}"
    try:
        base = make_env(env_id, render_mode="rgb_array", **env_kwargs)
        env = RecordVideo(
            base,
            str(folder),
            fps=round(1 / base.config.control_dt),  # one frame per control step: real time
            episode_trigger=lambda i: i == 0,  # start with the first fall ...
            video_length=10**9,  # ... and keep recording through the next ones
            name_prefix="enjoy",
        )
        results = play(env, policy, args.episodes, options, args.seed)
        env.close()  # writes the file
        (recorded,) = folder.glob("*.mp4")
        shutil.move(str(recorded), video)
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    print(f"video: {video}")
    return results


if __name__ == "__main__":
    main()
