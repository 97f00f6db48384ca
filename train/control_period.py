"""Does the control period decide the result? Falls of the elbow envelope under the agents, at
control periods of 10, 5 and 2 ms against 1 ms (issue "Learning fall arrest in the model a lab
believes", item 3).

    python train/control_period.py [--falls 200] [--strength young_male] [--run RUN] [--out DIR]

Every fall is played at each control period with the same RK4 substep (``--physics-dt``,
default 0.5 ms, which divides them all), so that only the period at which the agent acts
changes. Per agent and period: the share of falls whose outcome (arrested or not) agrees with
the 1-ms one, and the share whose peak wrist force is within 2 % of it (over the falls
arrested at both). A last row plays the environment at its own defaults (a 2-ms control period
of one 2-ms RK4 step) against the same reference. ``--run`` adds a policy trained by
``train/ppo.py`` on ForwardFallElbow-v0 with four excitations (its preset is the run's), played
at every period: a feedback policy acts on the state it sees, whatever the period.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import fallenv  # noqa: F401 - before torch: sets the OpenMP wait policy first

# isort: split

import agents
from fallenv.envs.elbow import ForwardFallElbowEnv
from train.common.config import ConfigError, excitation_run
from train.common.runner import run_episode
from train.common.scenarios import elbow_envelope_falls

PERIODS = (0.010, 0.005, 0.002, 0.001)
"""s, the control periods compared; the last is the reference."""
DEFAULTS = "defaults"
"""The key of the environment at its default control period and substep."""
AGENTS = ("natural", "stiff_arm", "soft", "exponential")
PEAK_TOLERANCE = 0.02
"""Relative difference of the peak wrist force that counts as agreeing."""


def play(env: ForwardFallElbowEnv, policy, options: dict) -> tuple[bool, float, float]:
    """(arrested, peak wrist force in N per wrist, torso impact speed in m/s or NaN)."""
    e = run_episode(env, policy, options, 0, policy.name)
    return bool(e.arrested), e.peak_force_y / 2.0, e.trunk_impact_speed


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--falls", type=int, default=200, help="falls of the envelope (>= 1)")
    p.add_argument("--strength", default="young_male", help="the muscles' preset")
    p.add_argument("--physics-dt", type=float, default=0.0005, help="s, RK4 substep")
    p.add_argument("--run", default=None, help="a run folder of train/ppo.py to add as ppo")
    p.add_argument("--out", default=None, help="folder for the per-fall CSV (default: none)")
    args = p.parse_args(argv)
    if args.falls < 1:
        sys.exit("--falls must be >= 1")
    policies = {name: agents.make(name) for name in AGENTS}
    if args.run is not None:
        try:
            args.strength = excitation_run(args.run)[0]
        except ConfigError as e:
            p.error(f"--run: {e}")
        policies["ppo"] = agents.make("ppo", run=args.run)
    falls = elbow_envelope_falls(args.falls)
    kwargs = {"actuation": "excitations", "strength": args.strength,
              "start": ("release", "kneeling"), "surface": ("rigid", "padded"),
              "physics_dt": args.physics_dt}  # fmt: skip
    # The unwrapped class: gym.make's TimeLimit counts the default control period's 300 steps.
    envs: dict = {dt: ForwardFallElbowEnv(control_dt=dt, **kwargs) for dt in PERIODS}
    del kwargs["physics_dt"]
    envs[DEFAULTS] = ForwardFallElbowEnv(**kwargs)
    rows, start = [], time.perf_counter()
    for name, policy in policies.items():
        for i, options in enumerate(falls):
            for dt, env in envs.items():
                arrested, peak, speed = play(env, policy, options)
                rows.append({"agent": name, "fall": i, "control_dt": dt, "arrested": arrested,
                             "peak_per_wrist": peak, "trunk_speed": speed, **options})  # fmt: skip
        print(f"{name}: {len(falls)} falls x {len(envs)} settings, "
              f"{time.perf_counter() - start:.0f} s", flush=True)  # fmt: skip
    report(rows, len(falls), tuple(policies))
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        with open(out / "control_period.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


def report(rows: list[dict], n: int, names: tuple[str, ...] = AGENTS) -> None:
    """The table: per agent and period, agreement with the 1-ms result."""
    ref_dt = PERIODS[-1]
    print(f"\n| agent | control period | outcome agrees ({n} falls) | peak within 2 % "
          "(both arrested) | worst peak difference | arrested |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    by = {(r["agent"], r["fall"], r["control_dt"]): r for r in rows}
    default_dt = ForwardFallElbowEnv().config
    for name in names:
        for dt in (*PERIODS, DEFAULTS):
            same = within = both = 0
            worst = 0.0
            arrested = 0
            for i in range(n):
                a, ref = by[(name, i, dt)], by[(name, i, ref_dt)]
                same += a["arrested"] == ref["arrested"]
                arrested += a["arrested"]
                if a["arrested"] and ref["arrested"]:
                    both += 1
                    d = abs(a["peak_per_wrist"] / ref["peak_per_wrist"] - 1.0)
                    within += d <= PEAK_TOLERANCE
                    worst = max(worst, d)
            share = f"{100 * within / both:.1f} % of {both}" if both else "-"
            label = (f"{1000 * dt:g} ms" if dt != DEFAULTS else
                     f"defaults ({1000 * default_dt.control_dt:g} ms, "
                     f"{1000 * default_dt.physics_dt:g}-ms RK4)")  # fmt: skip
            print(f"| {name} | {label} | {100 * same / n:.1f} % | {share} | "
                  f"{100 * worst:.1f} % | {100 * arrested / n:.0f} % |")  # fmt: skip


if __name__ == "__main__":
    main()
