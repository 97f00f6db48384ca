"""What the `optimal` agent's search costs, and what a cheaper one gives up, side by side.

    python train/search_cost.py RUN [--envelope-run RUN2] [--old KEY=VALUE ...]
                                [--new KEY=VALUE ...] [--falls-per-cell N] [--out runs/search_cost]

Both settings (``agents.optimal.CEMConfig``; by default ``--old`` is the search before 0.3,
``LEGACY``, and ``--new`` today's defaults) search the same falls from the same warm starts (what
every other agent, PPO of the run included, played on each fall, as ``train/evaluate.py`` does):
for a run of the paper's model, the held-out set of ``RUN`` (the main job's 60 falls) and, with
``--envelope-run`` (a run trained over the envelope), one envelope cell of each ground class (v0
[0.5, 1.0), the paper's equations, a ground that does not pull); for a run of another model with
an envelope (ForwardFallElbow-v0), every cell of its envelope (``--falls-per-cell`` falls each,
as ``train/evaluate.py --envelope`` draws them), one search per cell. Per set it prints the
environment steps per fall that each search played (``Plan.steps``: every candidate's episode to
its end) and their ratio, the wall-clock, and the new optimum against the old, fall by fall: the
relative change of the return and of the peak hand force of playing the plan (positive: the new
optimum is worse). Outputs ``search_cost.md`` and ``search_cost.csv`` (one row per fall) in
``--out``.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import fallenv  # noqa: F401 - before torch: sets the OpenMP wait policy first

# isort: split

import numpy as np

from agents.base import PAPER_IDS
from agents.optimal import LEGACY, CEMConfig, OptimalPolicy, Plan
from fallenv.progress import Stage
from train.common.config import RUNS
from train.common.evaluation import InputError, check_inputs, parse_cem
from train.common.runner import make_agents, make_env, played_scenario, run_episode, warm_starts
from train.common.scenarios import (
    FALLS_PER_CELL,
    N_SCENARIOS,
    envelope_for,
    envelope_scenarios,
    heldout_scenarios,
)

CELL = ("[0.5, 1.0)", "paper", False)
"""(v0 bin, equations, adhesive) of the envelope cells compared, one per ground class."""


def fall_sets(
    run: Path, envelope_run: Path | None, falls_per_cell: int = FALLS_PER_CELL
) -> list[tuple[str, Path, list[dict]]]:
    """(name, run whose PPO warm-starts the search, reset options) of each set of falls."""
    env_id, env_kwargs = check_inputs([run], None, falls_per_cell, count_option="--falls-per-cell")
    if env_id not in PAPER_IDS:
        envelope = envelope_for(env_id)
        if envelope is None:
            raise InputError(f"{run}: {env_id} has no envelope; search_cost.py compares "
                             "the searches on the paper's held-out set or an envelope")  # fmt: skip
        if envelope_run is not None:
            raise InputError("--envelope-run: a run of the paper's model; the cells of "
                             f"{env_id}'s envelope are searched with {run}'s PPO")  # fmt: skip
        return [(f"envelope: {cell.label}", run, falls)
                for cell, falls in envelope.scenarios(falls_per_cell)]  # fmt: skip
    sets = [("held-out set", run, heldout_scenarios(N_SCENARIOS, env_kwargs))]
    if envelope_run is not None:
        check_inputs([envelope_run], None, 1)
        for cell, falls in envelope_scenarios():
            if (cell.v0_label, cell.dynamics, cell.adhesive) == CELL:
                sets.append((f"envelope: {cell.label.replace(' | ', ', ')}", envelope_run, falls))
    return sets


def search(policy: OptimalPolicy, env, falls: list, warm: list, name: str) -> tuple[list, float]:
    """The plans of ``falls`` under ``policy``'s settings, here, with a bar; and the seconds."""
    start = time.perf_counter()
    job = policy.search_for(env.config, falls, warm=warm)
    with Stage(name, total=policy.search_steps, unit="batch") as bar:
        plans = job.run(bar.advance)
    policy.store(job, plans)
    return plans, time.perf_counter() - start


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run", help="a run folder of train/ppo.py (its held-out set)")
    p.add_argument("--envelope-run", default=None, help="a run trained over the envelope")
    p.add_argument("--old", nargs="+", default=None, metavar="KEY=VALUE",
                   help="the reference settings (default: the search before 0.3)")  # fmt: skip
    p.add_argument("--new", nargs="+", default=None, metavar="KEY=VALUE",
                   help="the settings compared with them (default: today's)")  # fmt: skip
    p.add_argument("--falls-per-cell", type=int, default=FALLS_PER_CELL,
                   help=f"falls per envelope cell of a model other than the paper's "
                        f"(default {FALLS_PER_CELL})")  # fmt: skip
    p.add_argument("--out", default=str(RUNS / "search_cost"), help="output folder")
    args = p.parse_args(argv)
    try:
        old = parse_cem(args.old) if args.old else CEMConfig(**LEGACY)
        new = parse_cem(args.new) if args.new else CEMConfig()
        envelope_run = Path(args.envelope_run) if args.envelope_run else None
        sets = fall_sets(Path(args.run), envelope_run, args.falls_per_cell)
    except (ValueError, InputError) as e:
        p.error(str(e))

    rows, lines = [], []
    for name, run, options in sets:
        env_id, env_kwargs = check_inputs([run], None, 1)
        env = make_env(env_id, **env_kwargs)
        policies, _, _ = make_agents(env_id, [run], optimal=False, config=env.config)
        played = {n: [run_episode(env, a, o, i, n) for i, o in enumerate(options)]
                  for n, a in policies}  # fmt: skip
        warm = warm_starts(played, len(options))
        falls = [played_scenario(env, o, i) for i, o in enumerate(options)]
        result = {}
        for label, cem in (("old", old), ("new", new)):
            policy = OptimalPolicy(cem)
            plans, seconds = search(policy, env, falls, warm, f"{name}: {label} search")
            peaks = [run_episode(env, policy, o, i, "optimal").peak_force_y
                     for i, o in enumerate(options)]  # fmt: skip
            result[label] = (plans, np.array(peaks), seconds)
            print(f"{name}: {label} search {seconds:.0f} s", flush=True)
        (p_old, f_old, s_old), (p_new, f_new, s_new) = result["old"], result["new"]
        r_old, r_new = _returns(p_old), _returns(p_new)
        d_return = (r_old - r_new) / np.abs(r_old)
        d_peak = f_new / f_old - 1.0
        n_old, n_new = _steps(p_old), _steps(p_new)
        for i in range(len(options)):
            rows.append({"set": name, "fall": i, "v0": options[i]["v0"],
                         "steps_old": p_old[i].steps, "steps_new": p_new[i].steps,
                         "return_old": r_old[i], "return_new": r_new[i],
                         "peak_old": f_old[i], "peak_new": f_new[i]})  # fmt: skip
        lines.append(
            f"| {name} | {len(options)} | {n_old:,.0f} | {n_new:,.0f} | {n_old / n_new:.2f} | "
            f"{s_old:.0f} / {s_new:.0f} | {_pct(np.median(d_return))} | "
            f"{_pct(np.mean(d_return))} | {_pct(d_return.max())} | {_pct(np.median(d_peak))} | "
            f"{_pct(np.mean(d_peak))} | {_pct(d_peak.max())} |"
        )
    head = (
        f"old: {old}\nnew: {new}\n\n"
        "| falls | n | steps per fall, old | new | old / new | search s, old / new | "
        "return change, median | mean | worst | peak change, median | mean | worst |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    text = head + "\n" + "\n".join(lines) + "\n\n(changes: new against old, positive = worse)\n"
    print(text)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "search_cost.md").write_text(text)
    with open(out / "search_cost.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"outputs in {out}")


def _returns(plans: list[Plan]) -> np.ndarray:
    return np.array([p.episode_return for p in plans])


def _steps(plans: list[Plan]) -> float:
    return float(np.mean([p.steps for p in plans]))


def _pct(x: float) -> str:
    return f"{100.0 * x:+.2f} %"


if __name__ == "__main__":
    main()
