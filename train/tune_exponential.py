"""Choose phi0 and lam of the exponential profile (20) for ``exponential_tuned`` by grid search.

    python train/tune_exponential.py [--scenarios 48] [--out configs/exponential_tuned.yaml]

The search runs the torque-realised profile (``agents.ExponentialPolicy``, same 150 N m limit) on
training scenarios (the default training distribution of ``configs/ppo.yaml``, drawn with seeds
0..N-1 of a ``ForwardFallEnv``, never the held-out stream) and keeps the (phi_Arm, lam) with the
best mean episode return, i.e. the lowest mean of peak F_y / body weight plus the trunk-impact
penalty: the same objective PPO is trained on. The choice goes to a small YAML read by
``agents.make("exponential_tuned")``, so evaluations are reproducible.
"""

from __future__ import annotations

import argparse
import itertools
from pathlib import Path

import numpy as np
import yaml

from agents.exponential import TUNED_FILE, ExponentialPolicy
from fallenv.envs import ForwardFallEnv
from fallenv.physics.paper.arm_profile import phi0_from_arm_angle
from train.common.config import DEFAULT_CONFIG, load

ARM_ANGLES_DEG = (0.0, 5.0, 10.0, 13.5, 20.0, 30.0, 40.0, 50.0)
LAMS = (2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0)


def mean_return(env: ForwardFallEnv, policy: ExponentialPolicy, n: int) -> tuple[float, float]:
    """(mean return, median peak F_y in N) of ``policy`` on training scenarios 0..n-1."""
    returns, peaks = [], []
    for seed in range(n):
        obs, _ = env.reset(seed=seed)
        policy.reset(env)
        total = 0.0
        while True:
            obs, r, terminated, truncated, info = env.step(policy.act(obs))
            total += r
            if terminated or truncated:
                break
        returns.append(total)
        peaks.append(info["peak_force_y"])
    return float(np.mean(returns)), float(np.median(peaks))


def tune(n_scenarios: int = 48, config: Path = DEFAULT_CONFIG) -> dict:
    """The best (phi0, lam) on the grid, with its score and the paper's for comparison."""
    env = ForwardFallEnv(**load(config).env_arguments())
    results = []
    for angle, lam in itertools.product(ARM_ANGLES_DEG, LAMS):
        policy = ExponentialPolicy(arm_angle_deg=angle, lam=lam)
        ret, peak = mean_return(env, policy, n_scenarios)
        results.append((ret, peak, angle, lam))
        print(
            f"phi_Arm {angle:5.1f} deg  lam {lam:5.1f} 1/s  return {ret:7.2f}  "
            f"median peak {peak:6.0f} N"
        )
    ret, peak, angle, lam = max(results)
    paper = next(r for r in results if r[2] == 13.5 and r[3] == 4.0)
    return {
        "arm_angle_deg": float(angle),
        "phi0": float(phi0_from_arm_angle(angle)),
        "lam": float(lam),
        "mean_return": ret,
        "median_peak_N": peak,
        "paper_mean_return": paper[0],
        "paper_median_peak_N": paper[1],
        "n_training_scenarios": n_scenarios,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scenarios", type=int, default=48)
    p.add_argument("--out", default=str(TUNED_FILE))
    args = p.parse_args(argv)
    best = tune(args.scenarios)
    with open(args.out, "w") as f:
        f.write("# exponential_tuned: written by train/tune_exponential.py (grid search)\n")
        yaml.safe_dump(best, f, sort_keys=False)
    print(
        f"chosen: phi_Arm = {best['arm_angle_deg']} deg (phi0 = {best['phi0']:.4f} rad), "
        f"lam = {best['lam']} 1/s -> {args.out}"
    )


if __name__ == "__main__":
    main()
