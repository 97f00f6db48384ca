"""``python -m fallenv.bench``: steps/s of ForwardFall-v0 beside Acrobot-v1 and Pendulum-v1.

Everything is measured in the same run, as the median of several repeats, and reported as ratios
to Acrobot-v1's single-environment rate, so the numbers mean something on a shared machine.
ForwardFall-v0 runs in action mode with its default 10 ms control step of ten 1 ms RK4 substeps.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import fallenv  # noqa: F401 - registers ForwardFall-v0


def _single(env_id: str, steps: int, **kwargs) -> Callable[[], float]:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(256)]

    def run() -> float:
        t0 = time.perf_counter()
        for k in range(steps):
            _, _, terminated, truncated, _ = env.step(actions[k % 256])
            if terminated or truncated:
                env.reset()
        return steps / (time.perf_counter() - t0)

    return run


def _batched(num_envs: int, steps: int) -> Callable[[], float]:
    venv = gym.make_vec("ForwardFall-v0", num_envs=num_envs, v0=(0.0, 1.0))
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(16, num_envs, 1)).astype(np.float32)

    def run() -> float:
        t0 = time.perf_counter()
        for k in range(steps):
            venv.step(actions[k % 16])
        return steps * num_envs / (time.perf_counter() - t0)

    return run


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs per case; the median counts")
    parser.add_argument("--steps", type=int, default=5000, help="steps per single-env run")
    args = parser.parse_args(argv)
    cases = {
        "Acrobot-v1": _single("Acrobot-v1", args.steps),
        "Pendulum-v1": _single("Pendulum-v1", args.steps),
        "ForwardFall-v0 (single, gym.make)": _single("ForwardFall-v0", args.steps, v0=(0.0, 1.0)),
        "ForwardFall-v0 (make_vec, 64 envs)": _batched(64, max(args.steps // 20, 50)),
        "ForwardFall-v0 (make_vec, 1024 envs)": _batched(1024, max(args.steps // 200, 10)),
    }
    for run in cases.values():
        run()  # warm up: compilation, caches
    rates: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(args.repeats):
        for name, run in cases.items():  # interleaved, so load changes hit every case alike
            rates[name].append(run())
    acrobot = statistics.median(rates["Acrobot-v1"])
    print(f"median of {args.repeats} runs; ratio = steps/s / Acrobot-v1 single-env steps/s\n")
    print("| environment | steps/s | ratio to Acrobot-v1 |")
    print("|---|---:|---:|")
    for name, values in rates.items():
        median = statistics.median(values)
        print(f"| {name} | {median:,.0f} | {median / acrobot:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
