"""How robust is a landing? Falls of the elbow envelope under every agent, played again with
small errors added to the agent's actions (issue "Learning fall arrest in the model a lab
believes": why cloning the optimum's plans does not carry its landing over to PPO).

    python train/robustness.py [RUN ...] [--which best] [--falls 48] [--cem KEY=VALUE ...]

Every agent of the elbow model plays the same falls (``elbow_envelope_falls``: held-out, spread
over the envelope's cells; the training distribution and preset are the runs', else
``configs/elbow.yaml``'s), first as it is (the optimal agent searched per fall, warm-started
from the others, as ``train/evaluate.py`` does), then with each of ``PERTURBATIONS`` added to
every action it takes (in action units: the action space is [-1, 1] and a muscle's excitation
is (a + 1) / 2, so an error of 0.05 is 2.5 % of full excitation), clipped to [-1, 1]. On one
fall every agent gets the same error sequence, so the comparison is paired. Per agent and
perturbation: the share of falls arrested, the share of its unperturbed arrests it keeps, the
median peak wrist force of the falls it arrests and the median torso impact speed of the
arrests it loses.

A feedback policy (PPO, the strategies) sees what the error did and can correct it; the
optimum's plans are open-loop torque histories fitted to the arrest's very edge.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import fallenv  # noqa: F401 - before torch: sets the OpenMP wait policy first

# isort: split

import numpy as np

from agents.ppo import which_option
from train.common.cloning import GROUP
from train.common.config import DEFAULT_CONFIG, RUNS
from train.common.evaluation import InputError, check_inputs, parse_cem
from train.common.reports import write_rows
from train.common.runner import make_agents, make_env, play_agents, run_episode
from train.common.scenarios import elbow_envelope_falls

ENV_ID = "ForwardFallElbow-v0"
ELBOW_CONFIG = DEFAULT_CONFIG.parent / "elbow.yaml"
ROBUSTNESS_SEED = 0x0B05_7A11
"""Entropy of the perturbations' streams (one per fall and perturbation)."""
DRIFT_TIME = 0.05
"""s, correlation time of the ``drift`` error (an AR(1) process at the control period)."""


@dataclass(frozen=True)
class Perturbation:
    """An error added to every action: ``white`` (independent per step and component, standard
    deviation ``size``), ``drift`` (correlated over ``DRIFT_TIME``, stationary standard
    deviation ``size``) or ``bias`` (``size`` added throughout)."""

    kind: str
    size: float

    def __post_init__(self) -> None:
        if self.kind not in ("none", "white", "drift", "bias"):
            raise ValueError(f"perturbation kind must be none, white, drift or bias, got "
                             f"{self.kind!r}")  # fmt: skip
        if not math.isfinite(self.size) or (self.kind in ("white", "drift") and self.size < 0):
            raise ValueError(f"perturbation size must be finite (>= 0 for {self.kind}), got "
                             f"{self.size}")  # fmt: skip

    @property
    def label(self) -> str:
        if self.kind == "none":
            return "none"
        return f"bias {self.size:+g}" if self.kind == "bias" else f"{self.kind} {self.size:g}"


PERTURBATIONS = (
    Perturbation("none", 0.0),
    Perturbation("white", 0.1),
    Perturbation("drift", 0.05),
    Perturbation("bias", 0.05),
    Perturbation("bias", -0.05),
)


class Perturbed:
    """``policy`` with ``perturbation`` added to its actions; the error's stream restarts at
    every ``reset`` from ``seed`` (the same for every agent on one fall)."""

    def __init__(self, policy: Any, perturbation: Perturbation, control_dt: float) -> None:
        self.policy, self.perturbation = policy, perturbation
        self.name = getattr(policy, "name", "agent")
        self.rho = math.exp(-control_dt / DRIFT_TIME)
        self.seed: Any = 0

    def reset(self, env: Any) -> None:
        self.policy.reset(env)
        self.rng = np.random.default_rng(self.seed)
        self.state: np.ndarray | None = None

    def error(self, shape: tuple[int, ...]) -> np.ndarray:
        p = self.perturbation
        if p.kind == "none":
            return np.zeros(shape)
        if p.kind == "bias":
            return np.full(shape, p.size)
        z = self.rng.standard_normal(shape)
        if p.kind == "white":
            return p.size * z
        if self.state is None:  # drawn from the stationary distribution
            self.state = z
        else:
            self.state = self.rho * self.state + math.sqrt(1.0 - self.rho**2) * z
        return p.size * self.state

    def act(self, obs: np.ndarray) -> np.ndarray:
        a = np.asarray(self.policy.act(obs), dtype=np.float64)
        return np.clip(a + self.error(a.shape), -1.0, 1.0).astype(np.float32)


def main(argv: list[str] | None = None) -> list[dict]:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="*", help="run folders of train/ppo.py on ForwardFallElbow-v0")
    p.add_argument("--which", type=which_option, default="final",
                   help="the runs' final or best model")  # fmt: skip
    p.add_argument("--falls", type=int, default=48, help="falls of the envelope (>= 1)")
    p.add_argument("--config", default=str(ELBOW_CONFIG),
                   help="training distribution when no run is given")  # fmt: skip
    p.add_argument(
        "--cem",
        nargs="+",
        default=[],
        metavar="KEY=VALUE",
        help="the optimal agent's search settings, as train/evaluate.py's",
    )
    p.add_argument("--cache", default=str(RUNS / "optimal_cache"),
                   help="folder of the optimal agent's cached plans")  # fmt: skip
    p.add_argument("--out", default=None, help="folder for the per-fall CSV (default: none)")
    args = p.parse_args(argv)
    runs = [Path(r) for r in args.runs]
    try:
        cem = parse_cem(args.cem)
        env_id, env_kwargs = check_inputs(runs, None, args.falls, args.which, "--falls", ENV_ID,
                                          Path(args.config))  # fmt: skip
    except (ValueError, InputError) as e:
        p.error(str(e))
    env = make_env(env_id, **env_kwargs)
    falls = elbow_envelope_falls(args.falls)
    policies, searched, _ = make_agents(env_id, runs, args.which,
                                        {"optimal": {"cem": cem}} if cem else None, True,
                                        env.config)  # fmt: skip
    groups = [range(i, min(i + GROUP, len(falls))) for i in range(0, len(falls), GROUP)]
    start = time.perf_counter()
    played = play_agents(env, falls, policies, searched, groups, cache=Path(args.cache))
    rows = [row(name, i, PERTURBATIONS[0], e) for name, eps in played.items()
            for i, e in enumerate(eps)]  # fmt: skip
    for k, perturbation in enumerate(PERTURBATIONS[1:], start=1):
        for name, policy in [*policies, *searched]:
            perturbed = Perturbed(policy, perturbation, env.config.control_dt)
            for i, options in enumerate(falls):
                perturbed.seed = [ROBUSTNESS_SEED, k, i]
                rows.append(
                    row(name, i, perturbation, run_episode(env, perturbed, options, i, name))
                )
        print(f"{perturbation.label}: {time.perf_counter() - start:.0f} s", flush=True)
    print(report(rows, list(played)))
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_rows(out / "robustness.csv", rows)
    return rows


def row(name: str, fall: int, perturbation: Perturbation, e: Any) -> dict:
    return {"agent": name, "fall": fall, "perturbation": perturbation.label,
            "arrested": bool(e.arrested), "peak_per_wrist": e.peak_force_y / 2.0,
            "trunk_speed": e.trunk_impact_speed}  # fmt: skip


def report(rows: list[dict], names: list[str]) -> str:
    """The table: per agent and perturbation, arrests (and those kept), the median peak of the
    arrested falls and the median torso impact speed of the arrests lost (a fall arrested
    without any torso contact has none)."""
    by = {(r["agent"], r["perturbation"], r["fall"]): r for r in rows}
    n = 1 + max(r["fall"] for r in rows)
    lines = [f"| agent | error on the actions | arrested ({n} falls) | its unperturbed arrests "
             "kept | median peak, one wrist (N, arrested) | torso impact of the arrests lost "
             "(median, m/s) |", "|---|---|---|---|---|---|"]  # fmt: skip
    for name in names:
        base = [by[(name, "none", i)]["arrested"] for i in range(n)]
        for perturbation in PERTURBATIONS:
            mine = [by[(name, perturbation.label, i)] for i in range(n)]
            arrested = [r["arrested"] for r in mine]
            kept = sum(a and b for a, b in zip(arrested, base, strict=True))
            peaks = [r["peak_per_wrist"] for r in mine if r["arrested"]]
            lost = [r["trunk_speed"] for r, b in zip(mine, base, strict=True)
                    if b and not r["arrested"] and math.isfinite(r["trunk_speed"])]  # fmt: skip
            share = f"{100 * kept / sum(base):.0f} % of {sum(base)}" if sum(base) else "-"
            peak = f"{np.median(peaks):.0f}" if peaks else "-"
            speed = f"{np.median(lost):.2f}" if lost else "-"
            lines.append(f"| {name} | {perturbation.label} | {100 * np.mean(arrested):.0f} % | "
                         f"{share} | {peak} | {speed} |")  # fmt: skip
    return "\n".join(lines)


if __name__ == "__main__":
    main()
