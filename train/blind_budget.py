"""Is the blind optimum's search budget enough? The stated budget against a larger one.

    python train/blind_budget.py [--factor 2] [--falls-per-cell 4] [--out runs/blind_budget]

Both searches (``agents.blind_optimal.BlindCEM``: the defaults, and ``--factor`` times their
populations and iterations) plan the same falls from the same warm starts (the exponential
profiles and what ``exponential`` and ``exponential_tuned`` play on each fall): the first
``--falls-per-cell`` falls of the envelope's cells with v0 below 1 m/s, the paper's equations and a
ground that does not pull, one cell per v0 bin and ground class. Per fall it compares the
objective (the mean return over the fall's sample of grounds), the fall's own return and the peak
of playing the fall's plan (what the evaluation compares with): the relative change of the larger
search against the stated one (positive: the larger search found better; for the peak: landed
harder). The stated budget holds when the fall's own return and peak move by less than 1 % on
average. The plans are cached in ``--out``/cache, so a second run only plays them. Outputs
``blind_budget.md`` and ``blind_budget.csv`` in ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import fallenv  # noqa: F401 - before torch: sets the OpenMP wait policy first

# isort: split

import numpy as np

from agents.blind_optimal import BlindCEM, BlindOptimalPolicy
from fallenv.progress import Stage
from train.blind_bound import ENV_KWARGS
from train.common.config import RUNS
from train.common.runner import make_agents, make_env, run_episode, warm_starts
from train.common.scenarios import envelope_scenarios

ENV_ID = "ForwardFall-v1"
V0_BINS = ("[0, 0.5)", "[0.5, 1.0)")
"""The cells' v0 bins (the faster falls are rarely arrested by anyone)."""
CELLS = ("paper", False)
"""(equations, adhesive) of the cells compared."""


def falls(falls_per_cell: int) -> list[tuple[str, dict]]:
    """(cell label, reset options) of the falls compared."""
    return [(cell.label, fall) for cell, fs in envelope_scenarios(falls_per_cell)
            if cell.v0_label in V0_BINS and (cell.dynamics, cell.adhesive) == CELLS
            for fall in fs]  # fmt: skip


def search(
    cem: BlindCEM, env, scenarios: list, warm: list, name: str, cache: Path
) -> tuple[BlindOptimalPolicy, list, float]:
    """The policy holding the blind plans of ``scenarios`` under ``cem`` (searched here, with a
    bar, or read from ``cache``), the plans, and the seconds."""
    start = time.perf_counter()
    policy = BlindOptimalPolicy(cem)
    job = policy.search_for(env.config, scenarios, cache=cache, warm=warm)
    if job is not None:
        with Stage(name, total=policy.search_steps, unit="batch") as bar:
            policy.store(job, job.run(bar.advance))
    plans = [policy.plan(s) for s in scenarios]
    return policy, plans, time.perf_counter() - start


def _pct(x: float) -> str:
    return f"{100 * x:+.2f} %"


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--factor", type=float, default=2.0,
                   help="the larger search's populations and iterations / the stated")  # fmt: skip
    p.add_argument("--falls-per-cell", type=int, default=4, help="falls per cell (4)")
    p.add_argument("--out", type=Path, default=RUNS / "blind_budget", help="output folder")
    args = p.parse_args(argv)
    if not 1.0 < args.factor <= 8.0:
        p.error(f"--factor: must be in (1, 8], got {args.factor}")
    if args.falls_per_cell < 1:
        p.error(f"--falls-per-cell: must be >= 1, got {args.falls_per_cell}")
    args.out.mkdir(parents=True, exist_ok=True)

    chosen = falls(args.falls_per_cell)
    options = [o for _, o in chosen]
    env = make_env(ENV_ID, **ENV_KWARGS)
    policies, _, _ = make_agents(ENV_ID, [], optimal=False, config=env.config)
    played = {n: [run_episode(env, a, o, i, n) for i, o in enumerate(options)]
              for n, a in policies if n in ("exponential", "exponential_tuned")}  # fmt: skip
    warm = warm_starts(played, len(options))
    scenarios = [env.engine.sample(env.np_random, o) for o in options]
    stated = BlindCEM()
    larger = stated.scaled(args.factor)
    cache = args.out / "cache"
    pol_s, p_s, sec_s = search(stated, env, scenarios, warm, "stated budget", cache)
    pol_l, p_l, sec_l = search(larger, env, scenarios, warm, f"{args.factor:g} x budget", cache)
    # what the evaluation reads of each plan: the fall's own episode
    ep_s = [run_episode(env, pol_s, o, i, "stated") for i, o in enumerate(options)]
    ep_l = [run_episode(env, pol_l, o, i, "larger") for i, o in enumerate(options)]
    both = [(a.peak_force_y, b.peak_force_y) for a, b in zip(ep_s, ep_l, strict=True)
            if a.arrested and b.arrested]  # fmt: skip
    d_peak = np.array([b / a - 1.0 for a, b in both])  # positive: the larger plan lands harder
    same = sum(a.arrested == b.arrested for a, b in zip(ep_s, ep_l, strict=True))
    obj_s, obj_l = np.array([p.objective for p in p_s]), np.array([p.objective for p in p_l])
    ret_s = np.array([p.episode_return for p in p_s])
    ret_l = np.array([p.episode_return for p in p_l])
    d_obj = (obj_l - obj_s) / np.abs(obj_s)
    d_ret = (ret_l - ret_s) / np.abs(ret_s)
    steps_s = np.mean([p.steps for p in p_s])
    steps_l = np.mean([p.steps for p in p_l])

    with open(args.out / "blind_budget.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["cell", "v0", "ground_stiffness", "ground_damping", "objective_stated",
                    "objective_larger", "return_stated", "return_larger"])  # fmt: skip
        for (label, o), a, b, c, d in zip(chosen, obj_s, obj_l, ret_s, ret_l, strict=True):
            w.writerow([label, o["v0"], o["ground_stiffness"], o["ground_damping"], a, b, c, d])
    holds = abs(float(np.mean(d_ret))) < 0.01 and abs(float(np.mean(d_peak))) < 0.01
    text = "\n".join([
        "# The blind optimum's budget",
        "",
        f"stated: {stated}",
        f"larger: {larger}",
        "",
        f"{len(options)} falls ({args.falls_per_cell} per cell, v0 bins {', '.join(V0_BINS)}, "
        f"every ground class, {CELLS[0]} equations, adhesive {CELLS[1]}). Change = larger "
        "against stated, relative (positive: the larger search found better).",
        "",
        "| | stated | larger |",
        "|---|---:|---:|",
        f"| environment steps per fall | {steps_s:,.0f} | {steps_l:,.0f} |",
        f"| search, s | {sec_s:.0f} | {sec_l:.0f} |",
        "",
        "| change | median | mean | largest (the peak: both ways) |",
        "|---|---:|---:|---:|",
        f"| objective (mean return over the sample) | {_pct(np.median(d_obj))} | "
        f"{_pct(np.mean(d_obj))} | {_pct(d_obj.max())} |",
        f"| the fall's own return | {_pct(np.median(d_ret))} | {_pct(np.mean(d_ret))} | "
        f"{_pct(d_ret.max())} |",
        f"| the fall's own peak, over the {len(both)} falls both plans arrest (positive: the "
        f"larger lands harder) | {_pct(np.median(d_peak))} | {_pct(np.mean(d_peak))} | "
        f"{_pct(d_peak.max())} / {_pct(d_peak.min())} |",
        "",
        f"Same arrest outcome on the fall's own ground: {same} of {len(options)}.",
        "",
        "The reference the evaluation compares with is the fall's own episode: its return and "
        f"peak move by less than 1 % on average: {'yes' if holds else 'NO'}.",
        "",
    ])  # fmt: skip
    (args.out / "blind_budget.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
