"""Compare every agent on a fixed, seeded held-out set of falls; pool PPO over the runs given.

    python train/evaluate.py runs/ForwardFall-v0/ppo_seed0 [more runs ...] [--out DIR]
    python train/evaluate.py --envelope RUN [...] [--falls-per-cell N] [--optimal]
                             [--blind-optimal]
    python train/evaluate.py --envelope --out DIR        # the baselines alone
    python train/evaluate.py --env ForwardFallElbow-v0 --out DIR   # another model's baselines
    python train/evaluate.py --envelope --config configs/elbow.yaml --out DIR  # the elbow's

The runs may be of any registered environment (all of one, with one training distribution);
the agents are those that support it (``agents.AGENTS``). Held-out set: ``--scenarios`` falls
(default 60) with v0 on a grid from 0 to 1 m/s and the ground drawn from the runs' training
ranges with its own seed (``train/common/scenarios.py``). Envelope (``--envelope``,
ForwardFall-v0 and -v1): 36 stratified cells; ``--optimal`` adds the optimal agent and
``--blind-optimal`` the blind optimum, whose plans are cached in ``runs/optimal_cache``
(``--cache``); with both, the optimal agent then searches again from the blind plans that beat
its own on their fall. ``--reuse-plans`` starts the optimal agent from the best plans earlier
evaluations kept for the same falls. Outputs in ``--out`` (default: the first
run, or ``<first run>/envelope``): ``results.md`` / ``envelope.md``, CSV files of the summary
and of every fall, and for the held-out set the figures and ``fall.gif``. Every input is
checked before any work (the statistics, tables and figures: ``train/common/``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import fallenv  # noqa: F401 - before torch: sets the OpenMP wait policy first

# isort: split

from agents.blind_optimal import BlindCEM
from agents.ppo import which_option
from train.common.cluster import ADDRESS_FORMS, ClusterError, check_cluster
from train.common.config import DEFAULT_CONFIG, RUNS
from train.common.evaluation import (
    InputError,
    check_inputs,
    evaluate_envelope,
    evaluate_runs,
    parse_cem,
)
from train.common.scenarios import FALLS_PER_CELL, N_SCENARIOS


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="*", help="run folders of train/ppo.py")
    p.add_argument("--out", default=None, help="output folder (default: the first run)")
    p.add_argument("--env", default=None, metavar="ID",
                   help="the environment, for baselines alone (runs: theirs)")  # fmt: skip
    p.add_argument("--config", default=str(DEFAULT_CONFIG),
                   help="for baselines alone: the training config whose --env section (default "
                        "its first) gives the environment's arguments")  # fmt: skip
    p.add_argument("--scenarios", type=int, default=N_SCENARIOS, help="held-out set size")
    p.add_argument("--which", type=which_option, default="final",
                   help="PPO model: final, best or the steps of a checkpoint")  # fmt: skip
    p.add_argument("--no-gif", action="store_true")
    p.add_argument("--envelope", action="store_true", help="the stratified envelope instead")
    p.add_argument("--falls-per-cell", type=int, default=FALLS_PER_CELL,
                   help=f"--envelope: falls per cell (default {FALLS_PER_CELL})")  # fmt: skip
    p.add_argument("--optimal", action="store_true",
                   help="--envelope: include the optimal agent (a search per cell, cached; "
                        "its cost: the README)")  # fmt: skip
    p.add_argument("--blind-optimal", action="store_true",
                   help="--envelope: include the blind optimum (agents/blind_optimal.py: one "
                        "torque history until touchdown shared by a sample of grounds; a search "
                        "per cell, cached)")  # fmt: skip
    p.add_argument("--cem", nargs="+", default=[], metavar="KEY=VALUE",
                   help="the optimal agent's search settings (agents.optimal.CEMConfig), e.g. "
                        "--cem population=64 iterations=15")  # fmt: skip
    p.add_argument("--blind-cem", nargs="+", default=[], metavar="KEY=VALUE",
                   help="the blind optimum's search settings (agents.blind_optimal.BlindCEM), "
                        "e.g. --blind-cem iterations=60")  # fmt: skip
    p.add_argument("--cache", default=str(RUNS / "optimal_cache"),
                   help="the optimal agent's plans (default runs/optimal_cache)")  # fmt: skip
    p.add_argument("--reuse-plans", action="store_true",
                   help="start the optimal agent from the best plans any earlier evaluation "
                        "kept in --cache for these falls, searching again only the falls where "
                        "an agent given here beats them (results then depend on the cache's "
                        "history; without it they depend on the agents given alone)")  # fmt: skip
    p.add_argument("--cluster", default=None, metavar="ADDRESS",
                   help="--envelope --optimal: where the cells' searches run: "
                        + ADDRESS_FORMS)  # fmt: skip
    args = p.parse_args(argv)
    try:
        check_cluster(args.cluster)
    except ClusterError as e:
        p.error(str(e))
    if args.cluster is not None and not (args.envelope and (args.optimal or args.blind_optimal)):
        p.error("--cluster is an option of --envelope --optimal (or --blind-optimal)")
    try:
        cem = parse_cem(args.cem)
        blind_cem = parse_cem(args.blind_cem, BlindCEM, "--blind-cem")
    except ValueError as e:
        p.error(str(e))
    runs = [Path(r) for r in args.runs]
    if not runs and not args.out:
        p.error("give at least one run folder (--out DIR: the baselines alone)")
    if not args.envelope and (args.optimal or args.blind_optimal
                              or args.falls_per_cell != FALLS_PER_CELL):  # fmt: skip
        p.error("--optimal, --blind-optimal and --falls-per-cell are options of --envelope")
    if args.envelope:
        count, option = args.falls_per_cell, "--falls-per-cell"
    else:
        count, option = args.scenarios, "--scenarios"
    out = Path(args.out) if args.out else None
    try:  # every input before the minutes of work (the optimal agent's search)
        check_inputs(runs, out, count, args.which, option, args.env, Path(args.config))
    except InputError as e:
        p.error(str(e))
    agent_kwargs = {name: {"cem": c} for name, c in (("optimal", cem), ("blind_optimal", blind_cem))
                    if c is not None}  # fmt: skip
    common = {"agent_kwargs": agent_kwargs or None,
              "cache": Path(args.cache), "reuse": args.reuse_plans, "env_id": args.env,
              "config": Path(args.config)}  # fmt: skip
    try:
        if args.envelope:
            evaluate_envelope(runs, out, args.falls_per_cell, args.which, optimal=args.optimal,
                              blind_optimal=args.blind_optimal, cluster=args.cluster,
                              **common)  # fmt: skip
        else:
            evaluate_runs(runs, out, args.scenarios, args.which, gif=not args.no_gif, **common)
    except (InputError, ClusterError) as e:
        p.error(str(e))


if __name__ == "__main__":
    main()
