"""How close to the per-fall optimum can a policy come that does not see the ground?

    python train/blind_bound.py [--v0 0.15 0.35] [--grounds 8] [--out runs/blind_bound]
                                [--cluster ADDRESS]

Before the hands touch down nothing of the ground acts on the body, so a policy that does not
observe the ground plays the same torque history until touchdown on every ground: for one fall
start (v0, the equations, the adhesion) the prefix is shared, whatever history or memory the
policy has. ``optimal`` knows its fall's ground, so its prefix is chosen for that ground alone.

For each fall start this script takes soft grounds that must be arrested (issue 11's acceptance
allows no trunk impact in a cell where the optimum has none, and the optimum arrests every soft
fall below v0 = 0.5 m/s) and "stiff or damped" grounds drawn as in the envelope's cells
(``train/evaluate.py``), finds each ground's own optimum (``agents.optimal.optimise``), then
searches one shared prefix and a separate suffix per ground. The suffix is generous to the
policy: it may depend on the ground from the first control step after touchdown on, as if
the ground were identified at once, more than any history can tell. The search minimises the
median over the stiff-or-damped grounds of cost / that ground's optimum cost, with every soft
ground arrested; it starts from every ground's own optimum (prefix and suffixes), first refits
each ground's suffix by a broad CEM (31 knots), then refines prefix and suffixes together at
the resolution of the control step. Cost = -return of ``ForwardFall-v1``'s reward (-peak / W,
the trunk penalty growing with impact speed, the torque cost), so for arrested falls the cost
ratio is the peak ratio up to the small torque cost.

The result is the smallest median ratio the search finds: any policy blind to the ground does
no better on these falls except by what the search misses (it is a local search with
restarts, like ``optimal`` itself), and a better optimum would only raise the ratios. Outputs
``blind_bound.md`` and ``blind_bound.csv`` in ``--out``.

The evaluation's reference for a blind policy is ``agents/blind_optimal.py``: one fall at a time,
the mean return over a sample of grounds, a suffix indexed from touchdown; this script keeps the
README's bound as it was measured (the median ratio to each ground's own optimum, the soft
grounds arrested).
"""

from __future__ import annotations

import argparse
import csv
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from agents.optimal import CEMConfig, as_played, optimise, step_times
from fallenv.core.rows import flag
from fallenv.envs.batch import FallBatch
from fallenv.envs.paper import EnvConfig
from fallenv.envs.paper import ForwardFallScenario as Scenario
from fallenv.envs.paper.task import OBS_NAMES, Out, TaskField
from train.common.cluster import ADDRESS_FORMS, ClusterError, Engine
from train.common.config import RUNS
from train.common.scenarios import GROUNDS, draw_ground

ENV_KWARGS = {"mode": "action", "impact_penalty_per_speed": 4.0, "max_torque": 150.0}
"""ForwardFall-v1's task with the envelope's 150 N m (the envelope evaluation's)."""
OPTIMUM = CEMConfig(
    population=64, iterations=15, fine_population=32, fine_iterations=6, fine_weights="equal"
)
"""The reduced search of the README's envelope evaluation (the arrestable shares come from it)."""
SEED = 20261213
"""Seed of the grounds drawn and of the search."""
CONTACT = OBS_NAMES.index("contact")
NOISE_KNOTS = CEMConfig().n_knots
"""Knots of the smooth perturbations over the episode, as the optimal agent's (31)."""
JOINT_STAGES = 2
"""Stages of the joint search, 40 iterations each (on one fall start a third stage moved the
median ratio by 4e-3, a fourth by 3e-4)."""


@dataclass(frozen=True)
class Budget:
    """What one fall start's search spends: each ground's own optimum (``optimum``), the
    suffix refit from each ground's prefix (CEM, ``refit_iterations`` x ``refit_population``),
    then ``joint_stages`` stages of the joint search (``joint_iterations`` x
    ``joint_population`` each). The defaults are the README's."""

    optimum: CEMConfig = OPTIMUM
    refit_iterations: int = 15
    refit_population: int = 32
    joint_stages: int = JOINT_STAGES
    joint_iterations: int = 40
    joint_population: int = 48


@dataclass(frozen=True)
class Episodes:
    """Costs (-return) and arrests of candidates: ``cost[c, g]`` is candidate c on ground g."""

    cost: np.ndarray
    arrested: np.ndarray


def shared_prefix_episodes(
    config: EnvConfig, scenarios: list[Scenario], prefix: np.ndarray, suffix: np.ndarray
) -> Episodes:
    """Play candidate c on every ground g: ``prefix[c, n]`` at control step n until the step after
    the one the hands first touch in, ``suffix[c, g, n]`` from then on (one action per step).

    The scenarios must share their fall start (v0, equations): only then is the motion before
    touchdown, and so the switching step, the same on every ground.
    """
    n_c, n_g = prefix.shape[0], len(scenarios)
    batch = FallBatch(config, n_c * n_g)
    for g, scenario in enumerate(scenarios):  # environment c * n_g + g
        for c in range(n_c):
            batch.start(c * n_g + g, scenario)
    pre = np.repeat(prefix, n_g, axis=0)
    suf = suffix.reshape(n_c * n_g, -1)
    total = np.zeros(n_c * n_g)
    arrested = np.zeros(n_c * n_g, dtype=bool)
    running = np.arange(n_c * n_g)  # the episodes not yet ended, as the batch's rows
    touched = np.zeros(n_c * n_g, dtype=bool)  # of the running rows
    for n in range(config.max_episode_steps):
        batch.step(np.where(touched, suf[:, n], pre[:, n]))
        out = batch.out
        total[running] += out[:, Out.REWARD]
        ended = flag(out[:, Out.TERMINATED]) | flag(out[:, Out.TRUNCATED])
        arrested[running[ended]] = flag(batch.rows[ended, TaskField.ARRESTED])
        touched |= batch.obs[:, CONTACT] > 0.5
        if ended.all():
            break
        if ended.any():  # an ended episode is stepped no more (as in agents.optimal's search)
            keep = ~ended
            batch, pre, suf = batch.subset(keep), pre[keep], suf[keep]
            touched, running = touched[keep], running[keep]
    return Episodes(-total.reshape(n_c, n_g), arrested.reshape(n_c, n_g))


def objective(ep: Episodes, optimum: np.ndarray, soft: np.ndarray) -> np.ndarray:
    """Median over the non-soft grounds of cost / optimum cost, plus 1000 per soft ground not
    arrested (lower is better), per candidate."""
    ratio = ep.cost / optimum
    return np.median(ratio[:, ~soft], axis=1) + 1000.0 * (~ep.arrested[:, soft]).sum(axis=1)


def _smooth(z: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Values at knots spread over the episode (last axis), interpolated to every control step."""
    knots = np.linspace(0.0, times[-1], z.shape[-1])
    flat = z.reshape(-1, z.shape[-1])
    return np.stack([np.interp(times, knots, row) for row in flat]).reshape(
        z.shape[:-1] + times.shape
    )


def refit_suffixes(
    config: EnvConfig,
    scenarios: list[Scenario],
    prefix: np.ndarray,
    suffix: np.ndarray,
    optimum: np.ndarray,
    rng: np.random.Generator,
    iterations: int = 15,
    population: int = 32,
) -> tuple[np.ndarray, Episodes]:
    """For a fixed prefix, a broad CEM (std 0.3 at ``NOISE_KNOTS``) on each ground's suffix alone;
    returns the best suffixes and their episodes."""
    times = step_times(config)
    n_g = len(scenarios)
    best = suffix.copy()
    best_ep = shared_prefix_episodes(config, scenarios, prefix[None], best[None])
    best_cost = np.where(best_ep.arrested[0], 0.0, 1000.0) + best_ep.cost[0] / optimum
    mean, std = best.copy(), np.full((n_g, NOISE_KNOTS), 0.3)
    for _ in range(iterations):
        z = std * rng.standard_normal((population, n_g, NOISE_KNOTS))
        cand = as_played(mean[None] + _smooth(z, times))
        cand[0] = best
        ep = shared_prefix_episodes(config, scenarios, np.repeat(prefix[None], population, 0),
                                    cand)  # fmt: skip
        score = np.where(ep.arrested, 0.0, 1000.0) + ep.cost / optimum
        order = np.argsort(score, axis=0)
        for g in range(n_g):
            if score[order[0, g], g] < best_cost[g]:
                best_cost[g], best[g] = score[order[0, g], g], cand[order[0, g], g]
            elite = cand[order[:6, g], g]
            mean[g] = elite.mean(axis=0)
            std[g] = np.maximum(np.interp(np.linspace(0, times[-1], NOISE_KNOTS), times,
                                          elite.std(axis=0)), 0.02)  # fmt: skip
    return best, shared_prefix_episodes(config, scenarios, prefix[None], best[None])


def joint_search(
    config: EnvConfig,
    scenarios: list[Scenario],
    prefix: np.ndarray,
    suffix: np.ndarray,
    optimum: np.ndarray,
    soft: np.ndarray,
    rng: np.random.Generator,
    iterations: int = 40,
    population: int = 48,
) -> tuple[np.ndarray, np.ndarray, Episodes]:
    """CEM on prefix and suffixes together, smooth perturbations (std 0.05 at ``NOISE_KNOTS``)."""
    times = step_times(config)
    n_g = len(scenarios)
    best_p, best_s = prefix.copy(), suffix.copy()
    ep = shared_prefix_episodes(config, scenarios, best_p[None], best_s[None])
    best_obj = float(objective(ep, optimum, soft)[0])
    mp, ms = best_p.copy(), best_s.copy()
    sp, ss = np.full(NOISE_KNOTS, 0.05), np.full((n_g, NOISE_KNOTS), 0.05)
    for _ in range(iterations):
        zp = rng.standard_normal((population, NOISE_KNOTS)) * sp
        zs = rng.standard_normal((population, n_g, NOISE_KNOTS)) * ss
        cp, cs = as_played(mp + _smooth(zp, times)), as_played(ms + _smooth(zs, times))
        cp[0], cs[0] = best_p, best_s
        obj = objective(shared_prefix_episodes(config, scenarios, cp, cs), optimum, soft)
        order = np.argsort(obj)
        if obj[order[0]] < best_obj:
            best_obj, best_p, best_s = float(obj[order[0]]), cp[order[0]], cs[order[0]]
        elite = order[:6]
        mp, ms = cp[elite].mean(axis=0), cs[elite].mean(axis=0)
        sp, ss = np.maximum(zp[elite].std(axis=0), 0.005), np.maximum(zs[elite].std(axis=0), 0.005)
    return best_p, best_s, shared_prefix_episodes(config, scenarios, best_p[None], best_s[None])


def fall_start_grounds(
    rng: np.random.Generator, n_soft: int, n_grounds: int
) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """(k, b) of ``n_soft`` soft grounds and ``n_grounds`` stiff-or-damped ones, drawn as the
    envelope's cells draw them."""
    return [draw_ground(rng, "soft") for _ in range(n_soft)], [
        draw_ground(rng, "stiff or damped") for _ in range(n_grounds)
    ]


def bound(
    config: EnvConfig,
    v0: float,
    dynamics: str,
    adhesive: bool,
    soft_grounds: list[tuple[float, float]],
    grounds: list[tuple[float, float]],
    budget: Budget,
    rng: np.random.Generator,
) -> dict:
    """The search for one fall start; a result row (``lines``: what each start found)."""
    kb = list(soft_grounds) + list(grounds)
    scenarios = [Scenario(v0=v0, ground_stiffness=k, ground_damping=b, dynamics=dynamics,
                          adhesive=adhesive) for k, b in kb]  # fmt: skip
    soft = np.arange(len(kb)) < len(soft_grounds)
    plans = optimise(config, scenarios, budget.optimum)
    optimum = np.array([-p.episode_return for p in plans])
    own = np.stack([p.knots for p in plans])
    opt_ep = shared_prefix_episodes(config, scenarios, own, own[:, None].repeat(len(kb), 1))
    optimum_arrests = np.array([opt_ep.arrested[g, g] for g in range(len(kb))])
    starts, lines = [], []
    for j in range(len(kb)):  # the prefix of ground j's optimum, suffixes refitted
        suffix, ep = refit_suffixes(config, scenarios, own[j], own, optimum, rng,
                                    budget.refit_iterations, budget.refit_population)  # fmt: skip
        starts.append((float(objective(ep, optimum, soft)[0]), j, suffix, ep))
        lines.append(f"  start from ground {j} ({'soft' if soft[j] else 'stiff/damped'} "
            f"k={kb[j][0]:.0f} b={kb[j][1]:.0f}): soft arrested "
            f"{int(ep.arrested[0, soft].sum())}/{int(soft.sum())}, median ratio "
            f"{np.median(ep.cost[0, ~soft] / optimum[~soft]):.3f}")  # fmt: skip
    _, j, suffix, _ = min(starts, key=lambda s: s[0])
    prefix = own[j]
    for _ in range(budget.joint_stages):  # each stage restarts the spread
        prefix, suffix, ep = joint_search(
            config, scenarios, prefix, suffix, optimum, soft, rng, budget.joint_iterations,
            budget.joint_population,
        )  # fmt: skip
    ratio = ep.cost[0] / optimum
    blind_best = min((s for s in starts if not soft[s[1]]), key=lambda s: s[0], default=None)
    return {
        "v0": v0,
        "dynamics": dynamics,
        "adhesive": adhesive,
        "soft_grounds": len(soft_grounds),
        "optimum_arrests_soft": int(optimum_arrests[soft].sum()),
        "grounds": len(grounds),
        "soft_arrested": int(ep.arrested[0, soft].sum()),
        "median_ratio": float(np.median(ratio[~soft])),
        "min_ratio": float(ratio[~soft].min()),
        "max_ratio": float(ratio[~soft].max()),
        "soft_ratio_max": float(ratio[soft].max()),
        "from_ground": j,
        "best_stiff_prefix_soft_arrested": (
            int(blind_best[3].arrested[0, soft].sum()) if blind_best else -1
        ),
        "lines": lines,
    }


def markdown(rows: list[dict], n_soft: int, n_grounds: int, seconds: float) -> str:
    lines = [
        "# A bound for policies blind to the ground",
        "",
        f"Per fall start: {n_soft} soft grounds (which must be arrested) and {n_grounds} "
        f"stiff-or-damped grounds ({GROUNDS['stiff or damped'][2]}), drawn with seed {SEED}; "
        "one torque history shared until touchdown, a free one per ground after it. Ratio = "
        "cost / the ground's own optimum (ForwardFall-v1's return; the peak ratio for arrested "
        f"falls). {seconds:.0f} s.",
        "",
        "| v0 (m/s) | dynamics | adhesive | soft arrested by the optimum | soft arrested, shared "
        "prefix | median ratio, stiff or damped [min, max] | soft grounds, max ratio | soft "
        "arrested from the best stiff/damped optimum's prefix |",
        "|---:|---|---|---:|---:|---|---:|---:|",
    ]
    for r in rows:
        lines.append(
            f"| {r['v0']:.2f} | {r['dynamics']} | {r['adhesive']} | "
            f"{r['optimum_arrests_soft']}/{r['soft_grounds']} | "
            f"{r['soft_arrested']}/{r['soft_grounds']} | {r['median_ratio']:.3f} "
            f"[{r['min_ratio']:.3f}, {r['max_ratio']:.3f}] | {r['soft_ratio_max']:.3f} | "
            f"{r['best_stiff_prefix_soft_arrested']}/{r['soft_grounds']} |"
        )
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class FallStart:
    """The search of one fall start (``bound``) as a task that pickles: it runs here or on a
    Dask worker (``train.common.cluster``) with the same result, from its own random stream."""

    v0: float
    dynamics: str
    adhesive: bool
    soft_grounds: list[tuple[float, float]]
    grounds: list[tuple[float, float]]
    budget: Budget
    seed: np.random.SeedSequence

    def run(self) -> dict:
        config = EnvConfig.from_kwargs(**ENV_KWARGS)
        return bound(config, self.v0, self.dynamics, self.adhesive, self.soft_grounds,
                     self.grounds, self.budget, np.random.default_rng(self.seed))  # fmt: skip


def fall_starts(
    starts: list[tuple[float, str, bool]], n_soft: int, n_grounds: int, budget: Budget,
    seed: int = SEED,
) -> list[FallStart]:  # fmt: skip
    """The tasks of ``starts`` ((v0, dynamics, adhesive) each): the grounds drawn from ``seed``
    first, then each start's search stream spawned from it, so that a start's result depends
    neither on where it runs nor on the other starts."""
    rng = np.random.default_rng(seed)
    soft_grounds, grounds = fall_start_grounds(rng, n_soft, n_grounds)
    streams = np.random.SeedSequence(seed).spawn(len(starts))
    return [FallStart(v0, dynamics, adhesive, soft_grounds, grounds, budget, stream)
            for (v0, dynamics, adhesive), stream in zip(starts, streams, strict=True)]  # fmt: skip


def run_starts(engine: Engine, tasks: list[FallStart], done=None) -> list[dict]:
    """Every fall start's row, the starts spread over ``engine``'s workers."""
    return engine.map(FallStart.run, tasks, "blind bound: fall starts", unit="start", done=done)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--v0", type=float, nargs="+", default=[0.15, 0.35],
                   help="m/s, fall starts (default 0.15 0.35: the v0 < 0.5 cells)")  # fmt: skip
    p.add_argument("--dynamics", nargs="+", default=["paper", "consistent"],
                   choices=["paper", "consistent"])  # fmt: skip
    p.add_argument("--adhesive", nargs="+", default=["true", "false"], choices=["true", "false"])
    p.add_argument("--soft", type=int, default=3, help="soft grounds per fall start (default 3)")
    p.add_argument("--grounds", type=int, default=8,
                   help="stiff-or-damped grounds per fall start (default 8)")  # fmt: skip
    p.add_argument("--out", type=Path, default=RUNS / "blind_bound", help="output folder")
    p.add_argument("--cluster", default=None, metavar="ADDRESS",
                   help=f"where the fall starts run: {ADDRESS_FORMS}")  # fmt: skip
    args = p.parse_args(argv)
    try:
        engine = Engine(args.cluster)
    except ClusterError as e:
        p.error(str(e))
    for v0 in args.v0:
        if not 0.0 <= v0 <= 1.5:
            p.error(f"--v0: each must be in [0, 1.5] m/s (the envelope), got {v0}")
    if args.soft < 1 or args.grounds < 1:
        p.error("--soft and --grounds: at least 1 each")
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    starts = [(v0, dynamics, a == "true") for v0 in args.v0 for dynamics in args.dynamics
              for a in args.adhesive]  # fmt: skip
    tasks = fall_starts(starts, args.soft, args.grounds, Budget())

    def report(i: int, r: dict) -> None:
        print("\n".join([f"v0 = {r['v0']} m/s, {r['dynamics']}, adhesive {r['adhesive']}",
                         *r["lines"], f"  shared prefix: soft arrested {r['soft_arrested']}/"
                         f"{args.soft}, median ratio {r['median_ratio']:.3f} "
                         f"[{r['min_ratio']:.3f}, {r['max_ratio']:.3f}] "
                         f"({time.time() - t0:.0f} s)"]), flush=True)  # fmt: skip

    rows = run_starts(engine, tasks, report)
    (args.out / "blind_bound.md").write_text(
        markdown(rows, args.soft, args.grounds, time.time() - t0)
    )
    with open(args.out / "blind_bound.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=[k for k in rows[0] if k != "lines"])
        w.writeheader()
        w.writerows({k: v for k, v in r.items() if k != "lines"} for r in rows)
    print((args.out / "blind_bound.md").read_text())


if __name__ == "__main__":
    # Run as the imported module, so that the tasks' classes pickle by name (a class of
    # __main__ would be sent by value, and rebuilt on every worker)
    from train import blind_bound

    blind_bound.main()
