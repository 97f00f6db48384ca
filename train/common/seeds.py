"""Seeds of a run: every environment's from ``numpy.random.SeedSequence(run seed)``.

Its first child seeds the training environments (one grandchild per environment, a fresh block
of them for each resumed segment), its second the evaluation environments of the
EvalCallback, so runs with different seeds share no scenario stream (SB3's ``seed + i`` would
give seeds 0 and 1 31 of 32 environments in common).
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from train.common.cluster import cores
from train.common.config import N_EVAL_ENVS

MAX_SEED = 2**32 - 1
"""The largest run seed (numpy's seeds are 32-bit here)."""
MAX_RUNS = 1000
"""The most runs one ``--seeds`` may start."""


def _seed_of(ss: np.random.SeedSequence) -> int:
    return int(ss.generate_state(1, np.uint64)[0])


def env_seeds(
    run_seed: int, n_train: int, n_eval: int = N_EVAL_ENVS, segment: int = 0
) -> tuple[list[int], list[int]]:
    """(training, evaluation) environment seeds of a run, from ``SeedSequence(run_seed)``.

    Segment k (the k-th resume) of the training envs gets its own block, so a resumed run
    does not replay the scenarios it already trained on.
    """
    train_root, eval_root = np.random.SeedSequence(run_seed).spawn(2)
    block = train_root.spawn(segment + 1)[segment]
    train = [_seed_of(s) for s in block.spawn(n_train)]
    return train, [_seed_of(s) for s in eval_root.spawn(n_eval)]


def parse_seeds(spec: str) -> list[int]:
    """``"0-4"`` -> [0, 1, 2, 3, 4]; ``"0,3,7"``; ``"0-2,9"`` (ValueError naming ``--seeds``)."""
    seeds: list[int] = []
    for part in spec.split(","):
        a, sep, b = part.strip().partition("-")
        if not a.isdigit() or (sep and not b.isdigit()):
            raise ValueError(f"--seeds: expected A-B or A,B,..., got {spec!r}")
        lo, hi = int(a), int(b) if sep else int(a)
        if hi < lo:
            raise ValueError(f"--seeds: {part!r} is an empty range")
        if hi > MAX_SEED:
            raise ValueError(f"--seeds: seeds must be in [0, {MAX_SEED}], got {hi}")
        if len(seeds) + hi - lo + 1 > MAX_RUNS:  # before building the list
            raise ValueError(f"--seeds: at most {MAX_RUNS} runs, got {spec!r}")
        seeds += range(lo, hi + 1)
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"--seeds: {spec!r} names a seed twice")
    if max(seeds) > MAX_SEED:
        raise ValueError(f"--seeds: seeds must be in [0, {MAX_SEED}]")
    return seeds


# --- a run of --seeds as a task of a cluster (train/common/cluster.py) ---


@dataclass(frozen=True)
class SeedRun:
    """One run of ``--seeds`` as a cluster task: its command (``torch_threads`` added where it
    runs), its folder (on a file system the workers share) and its log."""

    seed: int
    run: Path
    cmd: list[str]
    threads: int | None = None
    """torch and numba threads of the run (None: the worker's share of its machine)."""


def train_on_worker(task: SeedRun) -> int:
    """A cluster task: train one seed in a process of its own on the worker, with the worker's
    share of its machine's cores as the run's thread budget; its exit code."""
    from distributed import get_worker

    threads = task.threads
    if threads is None:  # the worker runs this many tasks at once: its cores are shared out
        worker = get_worker()
        threads = max(
            1, cores() // max(1, getattr(getattr(worker, "state", worker), "nthreads", 1))
        )
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads), "OMP_NUM_THREADS": str(threads)}
    task.run.mkdir(parents=True, exist_ok=True)
    with open(task.run / "train.log", "a") as log:
        return subprocess.run([*task.cmd, f"torch_threads={threads}"], stdout=log,
                              stderr=subprocess.STDOUT, env=env).returncode  # fmt: skip
