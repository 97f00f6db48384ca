"""Training throughput of ``python train/ppo.py``, this checkout against another, side by side.

    python train/throughput.py --against PATH [--pairs 3] [--timesteps 1000000] [key=value ...]

``PATH`` holds another checkout (e.g. ``git worktree add ../old 03b8ff5``). Each pair runs
``python train/ppo.py --timesteps N --no-comparison`` once in each checkout, one after the other,
with its own default config (the key=value overrides and ``--config`` go to both), and takes the
ratio of their steps per second as each run reports it: the time of ``model.learn``, the
periodic evaluation included (``--no-eval`` leaves it out), not the imports nor the final
comparison. The two take turns at going first, so that neither always meets the other's wake, and
the median ratio over the pairs is reported, so that the drift of a shared machine cancels. The
runs write into a temporary folder, which is removed.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from fallenv.progress import Stage
from train.common.config import ROOT

HERE = ROOT
"""This checkout (the side B of the ratio)."""
TRAINED = re.compile(r"trained to (\d+) steps in ([0-9.]+) s")


def steps_per_second(checkout: Path, args: list[str], out: Path) -> float:
    """Steps/s of one ``train/ppo.py`` run of ``checkout`` (its own packages first on the path)."""
    env = dict(os.environ, PYTHONPATH=str(checkout))
    cmd = [sys.executable, str(checkout / "train" / "ppo.py"), *args, "--out", str(out)]
    done = subprocess.run(cmd, cwd=checkout, env=env, capture_output=True, text=True)
    match = TRAINED.search(done.stdout)
    if done.returncode != 0 or match is None:
        raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}):\n{done.stderr[-2000:]}")
    return int(match[1]) / float(match[2])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--against", type=Path, required=True, help="the other checkout")
    p.add_argument("--pairs", type=int, default=3)
    p.add_argument("--timesteps", type=int, default=1_000_000)
    p.add_argument("--config", help="a config file path relative to each checkout")
    p.add_argument("--no-eval", action="store_true", help="without the periodic evaluation")
    p.add_argument("overrides", nargs="*", metavar="key=value")
    a = p.parse_args(argv)
    peer = a.against.resolve()
    if not (peer / "train" / "ppo.py").is_file():
        p.error(f"--against: {peer} holds no train/ppo.py")
    if a.pairs < 1 or a.timesteps < 1:
        p.error("--pairs and --timesteps must be >= 1")
    args = ["--timesteps", str(a.timesteps), "--no-eval" if a.no_eval else "--no-comparison"]
    args += a.overrides
    if a.config:
        args = ["--config", a.config, *args]
    rates: dict[Path, list[float]] = {peer: [], HERE: []}
    with tempfile.TemporaryDirectory() as tmp, Stage("throughput: runs", 2 * a.pairs) as bar:
        for i in range(a.pairs):
            order = (peer, HERE) if i % 2 == 0 else (HERE, peer)
            for checkout in order:
                out = Path(tmp) / f"{'peer' if checkout == peer else 'here'}_{i}"
                rates[checkout].append(steps_per_second(checkout, args, out))
                bar.advance()
    ratios = [b / a_ for a_, b in zip(rates[peer], rates[HERE], strict=True)]
    print(f"python train/ppo.py {' '.join(args)}; {a.pairs} pairs, alternating")
    print()
    print("| checkout | steps/s per run | median |")
    print("|---|---|---:|")
    for name, checkout in (("A: " + str(peer), peer), ("B: this checkout", HERE)):
        runs = ", ".join(f"{r:,.0f}" for r in rates[checkout])
        print(f"| {name} | {runs} | {statistics.median(rates[checkout]):,.0f} |")
    print()
    print(f"B / A, median of the pairs: {statistics.median(ratios):.2f} "
          f"(pairs: {', '.join(f'{r:.2f}' for r in ratios)})")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
