"""Compare every agent on a fixed, seeded held-out set of falls; pool PPO over the runs given.

    python train/evaluate.py runs/ppo_seed0 [runs/ppo_seed1 ...] [--out DIR] [--scenarios N]
    python train/evaluate.py --envelope runs/ppo_seed0 [...] [--falls-per-cell N] [--optimal]
    python train/evaluate.py --envelope --out DIR        # the baselines alone

Envelope (``--envelope``, ``evaluate_envelope``): falls stratified into 36 cells, v0 in
[0, 0.5), [0.5, 1.0), [1.0, 1.5] m/s x a soft (k <= 10000 N/m, b <= 800 N s/m), paper-like
(k 12000-20000, b 800-1200) or stiff or damped (k >= 20000 or b >= 1500, within k <= 25000,
b <= 2000) ground x ``dynamics`` paper or consistent x an adhesive ground or not, 20 falls per
cell (``--falls-per-cell``), seeded from ``ENVELOPE_ENTROPY`` (disjoint from every training
stream). Per agent, per cell and overall: arrest and trunk-impact rates, median and IQM peak
(N both hands, N per hand, BW) of the arrested falls, the share above 2142 N per hand and the
median trunk impact speed. Outputs ``envelope.md``, ``envelope.csv`` (the summary rows) and
``envelope_episodes.csv`` in ``--out`` (default ``<first run>/envelope``). The optimal agent
is included with ``--optimal`` only: its search (default ``CEMConfig``) took 4.8 s per fall on
2 free cores (95 s for a cell of 20; 10-12 s per fall with the cores shared), about an hour for
the 720 falls, its plans cached per cell under ``runs/optimal_cache``; the other agents take
1-4 s for all 720 falls.

Held-out set (``heldout_scenarios``): N falls (default 60) with v0 on the grid
0, 1/(N-1), ..., 1 m/s through (26) as printed, and ground stiffness and damping drawn uniformly
from the training ranges of the first run's config (default U[12000, 20000] N/m and
U[800, 1200] N s/m) by a generator seeded ``HELDOUT_SEED``, a seed stream no training or
EvalCallback environment uses, so the set is disjoint from training.

Agents: ``passive``, ``exponential`` (paper: phi_Arm = 13.5 deg, lam = 4 1/s, realised as torque
under the same 150 N m limit), ``exponential_tuned`` (if ``configs/exponential_tuned.yaml``
exists), ``optimal`` (per-scenario CEM), ``ppo`` (each run, pooled), and for reference
``baseline_prescribed``: baseline mode, the arms following (20) exactly with whatever torque (21)
needs (unlimited).

Per agent: arrest rate and trunk-impact rate over all falls; then, over the falls it arrests
only, peak F_y (both hands, N; per hand, N; body weights) as median and interquartile mean
(``scipy.stats.trim_mean(x, 0.25)``) with 95 % percentile-bootstrap intervals, the share with a
per-hand peak above 2142 N (mean cadaver fracture load, Burkhart et al. 2012) and the median time
to touchdown. A fall that is not arrested (the trunk hits the ground, or the body still moves at
t_max) has no peak to count: a policy that never puts the hands down cannot look gentle, and an
agent that arrests no fall has no peak statistics at all (shown as "-"). Comparisons between two
agents (PPO against ``exponential`` and ``optimal``) are over the falls both arrest, scenario by
scenario. Every input (run folders, their models, ``--scenarios``, ``--out``) is checked before
any expensive work, and nothing is created but the output folder. Outputs in ``--out``
(default: the first run):
``results.md``, ``results.csv`` (summary), ``episodes.csv`` (every fall), ``force_traces.png``,
``peak_vs_v0.png``, ``learning_curves.png`` and ``fall.gif`` (PPO beside ``exponential``).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # run as a script from a clone

import fallenv  # noqa: F401, E402 - before torch: sets the OpenMP wait policy first

# isort: split

import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

import agents  # noqa: E402
from agents.ppo import model_files  # noqa: E402
from fallenv.envs import ForwardFallEnv  # noqa: E402
from fallenv.physics.paper.parameters import DYNAMICS  # noqa: E402
from train.config import DEFAULT_CONFIG, ConfigError, load, read_run_config  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
HELDOUT_SEED = 20_240_917
"""Seed of the held-out ground parameters (training envs: SeedSequence(run seed) children)."""
N_SCENARIOS = 60
FRACTURE_LOAD = 2142.0
"""N per hand, mean distal radius fracture load in cadaver tests (Burkhart et al. 2012)."""


def default_env_kwargs() -> dict:
    """The training distribution of the default config (``configs/ppo.yaml``)."""
    return load(DEFAULT_CONFIG).env_arguments()


def heldout_scenarios(
    n: int = N_SCENARIOS, env_kwargs: dict | None = None, seed: int = HELDOUT_SEED
) -> list[dict]:
    """Reset options of the held-out falls: a v0 grid on [0, 1] m/s, seeded ground draws."""
    kw = {**default_env_kwargs(), **(env_kwargs or {})}
    rng = np.random.default_rng(seed)
    k_lo, k_hi = np.broadcast_to(kw["ground_stiffness"], 2)
    b_lo, b_hi = np.broadcast_to(kw["ground_damping"], 2)
    v0 = np.linspace(0.0, 1.0, n) if n > 1 else np.array([0.5])
    return [
        {
            "v0": float(v),
            "ground_stiffness": float(rng.uniform(k_lo, k_hi)),
            "ground_damping": float(rng.uniform(b_lo, b_hi)),
        }
        for v in v0
    ]


@dataclass
class Episode:
    """One fall under one agent."""

    agent: str
    scenario: int
    v0: float
    peak_force_y: float
    touchdown_time: float
    arrested: bool
    trunk_impact: bool
    trunk_impact_speed: float = math.nan
    """m/s, the shoulder's downward speed at the trunk impact; NaN without one."""
    cell: str = ""
    """the envelope cell of the fall (``envelope_cells``), "" in the training-range set."""
    dynamics: str = "paper"
    """the equations the fall ran with (drawn by the reset if the environment has a choice)."""
    adhesive: bool = True
    t: list[float] = field(default_factory=list, repr=False)
    force_y: list[float] = field(default_factory=list, repr=False)
    actions: list[float] = field(default_factory=list, repr=False)
    """the actions played, one per control step (warm starts of the optimal agent's search)."""


def run_episode(
    env: ForwardFallEnv, policy, options: dict, index: int, name: str, cell: str = ""
) -> Episode:
    """Reset ``env`` to the scenario ``options`` and play ``policy`` to the end."""
    obs, info = env.reset(seed=index, options=options)
    if policy is not None:
        policy.reset(env)
    t, fy, actions = [info["t"]], [info["force_y"]], []
    while True:
        action = policy.act(obs) if policy is not None else np.zeros(1, np.float32)
        actions.append(float(np.asarray(action).reshape(-1)[0]))
        obs, _, terminated, truncated, info = env.step(action)
        t.append(info["t"])
        fy.append(info["force_y"])
        if terminated or truncated:
            break
    td = info["touchdown_time"]
    return Episode(
        name,
        index,
        options["v0"],
        info["peak_force_y"],
        td if math.isfinite(td) else math.nan,
        info["arrested"],
        info["trunk_impact"],
        float(info["trunk_impact_speed"]),
        cell,
        env.scenario.dynamics,
        env.scenario.ground.adhesive,
        t,
        fy,
        actions,
    )


def _ci(x: np.ndarray, statistic) -> tuple[float, float]:
    if len(x) < 3 or np.ptp(x) == 0:
        v = float(statistic(x))
        return v, v
    res = stats.bootstrap(
        (x,),
        statistic,
        n_resamples=2000,
        confidence_level=0.95,
        method="percentile",
        random_state=np.random.default_rng(0),
    )
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def _iqm(x, axis=-1):
    return stats.trim_mean(x, 0.25, axis=axis)


def summarise(episodes: list[Episode], body_weight: float) -> dict:
    """One table row: rates over every fall, peak statistics over the arrested falls only."""
    arrested = [e for e in episodes if e.arrested]
    peak = np.array([e.peak_force_y for e in arrested])
    nan = math.nan
    if peak.size:
        med, iqm = float(np.median(peak)), float(_iqm(peak))
        med_ci = _ci(peak, lambda x, axis=-1: np.median(x, axis=axis))
        iqm_ci = _ci(peak, _iqm)
    else:  # no arrested fall: no peak statistics (a trunk impact is not a gentle landing)
        med = iqm = nan
        med_ci = iqm_ci = (nan, nan)
    touchdown = [e.touchdown_time for e in arrested if np.isfinite(e.touchdown_time)]
    speeds = [e.trunk_impact_speed for e in episodes if e.trunk_impact]
    return {
        "agent": episodes[0].agent,
        "n": len(episodes),
        "n_arrested": len(arrested),
        "arrest_rate": len(arrested) / len(episodes),
        "trunk_impact_rate": float(np.mean([e.trunk_impact for e in episodes])),
        "median_N": med,
        "median_lo": med_ci[0],
        "median_hi": med_ci[1],
        "iqm_N": iqm,
        "iqm_lo": iqm_ci[0],
        "iqm_hi": iqm_ci[1],
        "median_per_hand_N": med / 2,
        "median_bw": med / body_weight,
        "iqm_per_hand_N": iqm / 2,
        "iqm_bw": iqm / body_weight,
        "over_fracture": float(np.mean(peak / 2 > FRACTURE_LOAD)) if peak.size else nan,
        "touchdown_s": float(np.median(touchdown)) if touchdown else nan,
        # a trunk impact's speed is what is left to compare where no policy arrests
        "median_impact_speed": float(np.median(speeds)) if speeds else nan,
    }


def _f(x: float, fmt: str = ".0f", suffix: str = "") -> str:
    return "-" if not np.isfinite(x) else f"{x:{fmt}}{suffix}"


def markdown_table(rows: list[dict], extra: list[str]) -> str:
    head = (
        "| agent | falls | arrested | trunk impact | median peak F_y of arrested falls "
        "(N, both hands) [95 % CI] | IQM (N) [95 % CI] | median per hand (N) | median (BW) | "
        "per hand > 2142 N | touchdown (s) |\n|---|---|---|---|---|---|---|---|---|---|\n"
    )
    body = "".join(
        f"| {r['agent']} | {r['n']} | {100 * r['arrest_rate']:.0f} % | "
        f"{100 * r['trunk_impact_rate']:.0f} % | {_f(r['median_N'])} [{_f(r['median_lo'])}, "
        f"{_f(r['median_hi'])}] | {_f(r['iqm_N'])} [{_f(r['iqm_lo'])}, {_f(r['iqm_hi'])}] | "
        f"{_f(r['median_per_hand_N'])} | {_f(r['median_bw'], '.2f')} | "
        f"{_f(100 * r['over_fracture'], '.0f', ' %')} | {_f(r['touchdown_s'], '.3f')} |\n"
        for r in rows
    )
    note = (
        "\nPeak statistics are over the falls each agent arrests (a fall whose trunk hits the "
        "ground has no peak hand force to count); '-': no arrested fall."
    )
    return head + body + note + "".join(f"\n{line}" for line in extra) + "\n"


def paired(a: list[Episode], b: list[Episode]) -> tuple[np.ndarray, np.ndarray]:
    """Peaks of ``a`` and ``b`` on the scenarios both arrest (``a`` may hold several runs)."""
    by_scenario = {e.scenario: e for e in b}
    pairs = [
        (e.peak_force_y, by_scenario[e.scenario].peak_force_y)
        for e in a
        if e.arrested and e.scenario in by_scenario and by_scenario[e.scenario].arrested
    ]
    arr = np.array(pairs, dtype=float).reshape(-1, 2)
    return arr[:, 0], arr[:, 1]


def comparisons(groups: dict[str, list[Episode]], ppo: str | None = "ppo") -> list[str]:
    """The headline comparisons, each over the falls both agents arrest."""
    lines = []

    def reduction(a: str, b: str) -> str:
        pa, pb = paired(groups[a], groups[b])
        if not pa.size:
            return f"{a} vs {b}: no fall that both arrest."
        r = 1 - np.median(pa) / np.median(pb)
        how = f"{100 * r:.1f} % lower" if r >= 0 else f"{-100 * r:.1f} % higher"
        return (
            f"{a} vs {b}, over the {pa.size} falls both arrest: median peak {how} "
            f"({np.median(pa):.0f} vs {np.median(pb):.0f} N)."
        )

    if ppo in groups and "exponential" in groups:
        lines.append(reduction(ppo, "exponential") + " Target >= 15 %.")
    if ppo in groups and "optimal" in groups:
        pa, po = paired(groups[ppo], groups["optimal"])
        ratio = float(np.median(pa / po)) if pa.size else math.nan
        lines.append(
            f"Median over the {pa.size} falls both arrest of PPO peak / optimal peak: "
            f"{ratio:.3f} (target <= 1.10)."
        )
    if "optimal" in groups and "exponential" in groups:
        lines.append(reduction("optimal", "exponential"))
    return lines


class InputError(ValueError):
    """An input of the evaluation that is missing or wrong (found before any work)."""


def check_inputs(
    runs: list[Path],
    out: Path | None,
    n_scenarios: int,
    which: str = "final",
    count_option: str = "--scenarios",
) -> dict:
    """Check every input before any work; the env arguments the runs share. Creates nothing.

    ``count_option`` names ``n_scenarios`` in errors (``--falls-per-cell`` for the envelope)."""
    if n_scenarios < 1:
        raise InputError(f"{count_option}: must be >= 1, got {n_scenarios}")
    if which not in ("final", "best"):
        raise InputError(f"which: must be 'final' or 'best', got {which!r}")
    kwargs = []
    for run in runs:
        if not run.is_dir():
            raise InputError(f"{run}: no such run folder")
        try:
            model_files(run, which)
            kwargs.append(read_run_config(run)[0].env_arguments())
        except (FileNotFoundError, ConfigError) as e:
            raise InputError(str(e)) from e
    for run, kw in zip(runs[1:], kwargs[1:], strict=True):
        if kw != kwargs[0]:
            raise InputError(
                f"{run} was trained on env_kwargs {kw}, {runs[0]} on {kwargs[0]}: pool only "
                "runs of one training distribution"
            )
    target = out if out is not None else (runs[0] if runs else None)
    if target is not None and target.exists() and not target.is_dir():
        raise InputError(f"--out {target}: exists and is not a folder")
    return kwargs[0] if kwargs else default_env_kwargs()


def warm_starts(episodes: dict[str, list[Episode]], n: int) -> list[list[list[float]]]:
    """Per fall, what every agent but ``passive`` played on it (PPO's runs, the exponential
    profiles): the optimal agent's search starts from them, so its optimum is at least as good
    as each."""
    return [[e[i].actions for name, e in episodes.items() if name != "passive"] for i in range(n)]


OPTIMAL_CACHE = Path(__file__).resolve().parent.parent / "runs" / "optimal_cache"
"""Plans of the optimal agent, reused across evaluations of the same held-out set."""


def make_agents(
    runs: list[Path], which: str, agent_kwargs: dict[str, dict] | None, optimal: bool = True
) -> tuple[list[tuple[str, object]], list[tuple[str, object]], list[str]]:
    """(agents played first, agents with a search, PPO's names): every registered agent that
    needs no run folder (the optimal agent only if ``optimal``), then PPO from each run."""
    agent_kwargs = agent_kwargs or {}
    policies: list[tuple[str, object]] = []
    searched: list[tuple[str, object]] = []
    for name in agents.AGENTS:
        if agents.requires(name) or (name == "optimal" and not optimal):
            continue
        try:
            policy = agents.make(name, **agent_kwargs.get(name, {}))
        except FileNotFoundError as missing:
            print(f"note: {name} skipped: {missing}")
            continue
        (searched if hasattr(policy, "prepare") else policies).append((name, policy))
    ppo_names = []
    for i, run in enumerate(runs):
        name = "ppo" if len(runs) == 1 else f"ppo[{i}]"
        ppo_names.append(name)
        policies.append((name, agents.make("ppo", run=run, which=which, name=name)))
    return policies, searched, ppo_names


def play_agents(
    env: ForwardFallEnv,
    scenarios: list[dict],
    policies: list[tuple[str, object]],
    searched: list[tuple[str, object]],
    groups: list[range],
    labels: list[str] | None = None,
) -> dict[str, list[Episode]]:
    """Every agent's episode on every fall: ``policies`` first, then each agent of ``searched``
    after its search over each group of falls (one cached search per group), warm-started from
    what the others played (``warm_starts``)."""
    labels = labels or [""] * len(scenarios)

    def play(name: str, policy) -> list[Episode]:
        start = time.perf_counter()
        eps = [run_episode(env, policy, s, i, name, labels[i]) for i, s in enumerate(scenarios)]
        print(f"{name}: {len(scenarios)} falls in {time.perf_counter() - start:.0f} s", flush=True)
        return eps

    episodes = {name: play(name, policy) for name, policy in policies}
    for name, policy in searched:
        warm = warm_starts(episodes, len(scenarios))
        start = time.perf_counter()
        for g, group in enumerate(groups):
            policy.prepare(
                env.config,
                [env.engine.sample(env.np_random, scenarios[i]) for i in group],
                cache=OPTIMAL_CACHE,
                warm=[warm[i] for i in group],
            )
            print(f"{name}: search {g + 1}/{len(groups)} ({len(group)} falls) done after "
                  f"{time.perf_counter() - start:.0f} s", flush=True)  # fmt: skip
        episodes[name] = play(name, policy)
    return episodes


def evaluate_runs(
    runs: list[Path],
    out: Path | None = None,
    n_scenarios: int | None = None,
    which: str = "final",
    gif: bool = True,
    agent_kwargs: dict[str, dict] | None = None,
) -> list[dict]:
    """Evaluate every agent of ``agents.AGENTS`` (PPO from each run) and write the outputs.

    ``agent_kwargs`` maps an agent's name to extra arguments of its factory (for instance the
    optimal agent's search settings). Returns the summary rows.
    """
    runs = [Path(r) for r in runs]
    n_scenarios = N_SCENARIOS if n_scenarios is None else n_scenarios
    env_kwargs = check_inputs(runs, Path(out) if out else None, n_scenarios, which)
    if out is None and not runs:
        raise InputError("--out: needed when no run is given")
    out = Path(out) if out else runs[0]
    scenarios = heldout_scenarios(n_scenarios, env_kwargs)
    env = ForwardFallEnv(**env_kwargs)
    body_weight = env.config.body.weight

    policies, searched, ppo_names = make_agents(runs, which, agent_kwargs)
    # One search over all the falls (the held-out set is small).
    episodes = play_agents(env, scenarios, policies, searched, [range(len(scenarios))])
    policies += searched
    base_env = ForwardFallEnv(**{**env_kwargs, "mode": "baseline"})
    episodes["baseline_prescribed"] = [
        run_episode(base_env, None, s, i, "baseline_prescribed") for i, s in enumerate(scenarios)
    ]

    # Summary, with PPO pooled over runs.
    groups = {k: v for k, v in episodes.items() if k not in ppo_names}
    if ppo_names:
        pooled = [e for n in ppo_names for e in episodes[n]]
        for e in pooled:
            e.agent = "ppo" if len(ppo_names) > 1 else e.agent
        groups = {
            **{k: groups[k] for k in groups if k != "baseline_prescribed"},
            "ppo": pooled,
            "baseline_prescribed": groups["baseline_prescribed"],
        }
    rows = [summarise(v, body_weight) for v in groups.values()]
    for r, name in zip(rows, groups, strict=True):
        r["agent"] = name
        if name == "ppo" and len(ppo_names) > 1:
            r["agent"] = f"ppo (pooled, {len(ppo_names)} runs)"
    extra = comparisons(groups, "ppo" if ppo_names else None)
    extra.append(
        f"Held-out set: {len(scenarios)} falls, v0 grid 0..1 m/s, ground drawn with seed "
        f"{HELDOUT_SEED}; env {env_kwargs}."
    )
    table = markdown_table(rows, extra)
    print(table)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.md").write_text(table)
    with open(out / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_episodes(out / "episodes.csv", episodes, scenarios)
    plot_traces(episodes, out / "force_traces.png")
    plot_peak_vs_v0(episodes, out / "peak_vs_v0.png")
    if runs:
        plot_learning_curves(runs, out / "learning_curves.png")
    if gif and ppo_names:
        make_gif(env_kwargs, scenarios, policies, ppo_names[0], out / "fall.gif")
    print(f"outputs in {out}")
    return rows


EPISODE_COLUMNS = (
    "agent", "scenario", "cell", "v0", "ground_stiffness", "ground_damping", "dynamics",
    "adhesive", "peak_force_y", "touchdown_time", "arrested", "trunk_impact",
    "trunk_impact_speed",
)  # fmt: skip
"""Columns of ``episodes.csv`` (one row per fall and agent; SI units)."""


def write_episodes(path: Path, episodes: dict[str, list[Episode]], scenarios: list[dict]) -> None:
    """Every fall of every agent, with the equations and ground it ran on."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(EPISODE_COLUMNS)
        for name, eps in episodes.items():
            for e in eps:
                s = scenarios[e.scenario]
                w.writerow([
                    name, e.scenario, e.cell, e.v0, s["ground_stiffness"], s["ground_damping"],
                    e.dynamics, e.adhesive,
                    e.peak_force_y, e.touchdown_time, e.arrested, e.trunk_impact,
                    e.trunk_impact_speed,
                ])  # fmt: skip


# --- the envelope: a stratified held-out evaluation ----------------------------------------------

V0_BINS: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.5, "[0, 0.5)"),
    (0.5, 1.0, "[0.5, 1.0)"),
    (1.0, 1.5, "[1.0, 1.5]"),
)
"""m/s, (low, high, label) of the envelope's bins of v0 (walking speed is about 1.3 m/s)."""
GROUNDS: dict[str, tuple[tuple[float, float], tuple[float, float], str]] = {
    # name: (k range N/m, b range N s/m, which of the box counts); Fig. 9's ranges bound them all
    "soft": ((5000.0, 10000.0), (400.0, 800.0), "k <= 10000 N/m, b <= 800 N s/m"),
    "paper-like": ((12000.0, 20000.0), (800.0, 1200.0), "k 12000-20000 N/m, b 800-1200 N s/m"),
    "stiff or damped": (
        (5000.0, 25000.0),
        (400.0, 2000.0),
        "k >= 20000 N/m or b >= 1500 N s/m (k <= 25000, b <= 2000)",
    ),
}
"""The envelope's grounds: k and b are uniform on the box, and for "stiff or damped" on the part
of it where k >= 20000 or b >= 1500 (by rejection)."""
ENVELOPE_ENTROPY = 0x8C3F_5B1E_2D74_4A96_B0E1_7F2C_9D58_A613
"""Entropy of the envelope's ``numpy.random.SeedSequence``. Every seed of training (the
environments of ``train/ppo.py`` descend from ``SeedSequence(run seed)``, run seeds in
[0, 2**32)) and of ``heldout_scenarios`` (``HELDOUT_SEED``) has an entropy below 2**32, so no
stream of theirs is one of the envelope's: its falls are disjoint from training."""
FALLS_PER_CELL = 20


@dataclass(frozen=True)
class Cell:
    """One stratum of the envelope: a v0 bin, a ground, the equations and the adhesion."""

    v0: tuple[float, float]
    v0_label: str
    ground: str
    dynamics: str
    adhesive: bool

    @property
    def label(self) -> str:
        glue = "adhesive" if self.adhesive else "non-adhesive"
        return f"v0 {self.v0_label} | {self.ground} | {self.dynamics} | {glue}"


def envelope_cells() -> list[Cell]:
    """Every cell, in a fixed order (cell i draws from the i-th child of the seed sequence)."""
    return [
        Cell((lo, hi), label, ground, dynamics, adhesive)
        for lo, hi, label in V0_BINS
        for ground in GROUNDS
        for dynamics in DYNAMICS
        for adhesive in (True, False)
    ]


def _ground(rng: np.random.Generator, name: str) -> tuple[float, float]:
    (k_lo, k_hi), (b_lo, b_hi), _ = GROUNDS[name]
    while True:
        k, b = rng.uniform(k_lo, k_hi), rng.uniform(b_lo, b_hi)
        if name != "stiff or damped" or k >= 20000.0 or b >= 1500.0:
            return float(k), float(b)


def envelope_scenarios(
    falls_per_cell: int = FALLS_PER_CELL, entropy: int = ENVELOPE_ENTROPY
) -> list[tuple[Cell, list[dict]]]:
    """Each cell and the reset options of its falls, seeded.

    Cell i draws from ``SeedSequence(entropy).spawn(n_cells)[i]``, fall by fall, so a smaller
    ``falls_per_cell`` gives the first falls of a larger one.
    """
    cells = envelope_cells()
    streams = np.random.SeedSequence(entropy).spawn(len(cells))
    out = []
    for cell, stream in zip(cells, streams, strict=True):
        rng = np.random.default_rng(stream)
        falls = []
        for _ in range(falls_per_cell):
            v0 = float(rng.uniform(*cell.v0))
            k, b = _ground(rng, cell.ground)
            falls.append({"v0": v0, "ground_stiffness": k, "ground_damping": b,
                          "dynamics": cell.dynamics, "adhesive": cell.adhesive})  # fmt: skip
        out.append((cell, falls))
    return out


OPTIMAL_SECONDS_PER_FALL = 5.0
"""s, what the optimal agent's search (default CEMConfig) takes per fall on 2 free cores
(measured: 95 s for the 20 falls of a cell; twice that with the cores shared)."""


def evaluate_envelope(
    runs: list[Path],
    out: Path | None = None,
    falls_per_cell: int = FALLS_PER_CELL,
    which: str = "final",
    optimal: bool = False,
    agent_kwargs: dict[str, dict] | None = None,
) -> list[dict]:
    """Every agent (PPO from each run, pooled) on the envelope's cells; writes the outputs.

    The optimal agent runs only with ``optimal=True`` (its search takes about
    ``OPTIMAL_SECONDS_PER_FALL`` per fall); its plans are cached cell by cell in
    ``OPTIMAL_CACHE``, so an interrupted evaluation resumes and a repeated one is quick.
    Returns the summary rows (per agent: every cell, then "overall").
    """
    runs = [Path(r) for r in runs]
    env_kwargs = check_inputs(
        runs, Path(out) if out else None, falls_per_cell, which, "--falls-per-cell"
    )
    if out is None and not runs:
        raise InputError("--out: needed when no run is given")
    out = Path(out) if out else runs[0] / "envelope"
    cells = envelope_scenarios(falls_per_cell)
    scenarios = [fall for _, falls in cells for fall in falls]
    labels = [cell.label for cell, falls in cells for _ in falls]
    env = ForwardFallEnv(**env_kwargs)
    body_weight = env.config.body.weight

    policies, searched, ppo_names = make_agents(runs, which, agent_kwargs, optimal=optimal)
    cell_falls, first = [], 0
    for _, falls in cells:  # one cached search per cell: an interrupted search resumes
        cell_falls.append(range(first, first + len(falls)))
        first += len(falls)
    episodes = play_agents(env, scenarios, policies, searched, cell_falls, labels)
    groups = dict(episodes)
    if len(ppo_names) > 1:  # every run on its own, and pooled
        groups["ppo"] = [e for n in ppo_names for e in episodes[n]]

    rows = []
    for name, eps in groups.items():
        for cell, _ in cells:
            row = summarise([e for e in eps if e.cell == cell.label], body_weight)
            rows.append({"agent": name, "cell": cell.label, "v0_bin": cell.v0_label,
                         "ground": cell.ground, "dynamics": cell.dynamics,
                         "adhesive": cell.adhesive, **_without(row, "agent")})  # fmt: skip
        overall = _without(summarise(eps, body_weight), "agent")
        rows.append({"agent": name, "cell": "overall", "v0_bin": "all", "ground": "all",
                     "dynamics": "all", "adhesive": "all", **overall})  # fmt: skip
    extra = comparisons(groups, "ppo" if ppo_names else None)
    text = envelope_markdown(rows, extra, falls_per_cell, env_kwargs)
    print(text)
    out.mkdir(parents=True, exist_ok=True)
    (out / "envelope.md").write_text(text)
    with open(out / "envelope.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    write_episodes(out / "envelope_episodes.csv", episodes, scenarios)
    print(f"outputs in {out}")
    return rows


def _without(row: dict, key: str) -> dict:
    return {k: v for k, v in row.items() if k != key}


def envelope_markdown(
    rows: list[dict], extra: list[str], falls_per_cell: int, env_kwargs: dict
) -> str:
    """The overall table (one row per agent), then each agent's table of cells."""
    head = (
        "| {first} | falls | arrested | trunk impact | median peak (N, both / per hand / BW) | "
        "IQM peak (N, both / per hand / BW) | per hand > 2142 N | median impact speed (m/s) |\n"
        "|---|---|---|---|---|---|---|---|\n"
    )

    def line(first: str, r: dict) -> str:
        return (
            f"| {first} | {r['n']} | {100 * r['arrest_rate']:.0f} % | "
            f"{100 * r['trunk_impact_rate']:.0f} % | {_f(r['median_N'])} / "
            f"{_f(r['median_per_hand_N'])} / {_f(r['median_bw'], '.2f')} | {_f(r['iqm_N'])} / "
            f"{_f(r['iqm_per_hand_N'])} / {_f(r['iqm_bw'], '.2f')} | "
            f"{_f(100 * r['over_fracture'], '.0f', ' %')} | "
            f"{_f(r['median_impact_speed'], '.2f')} |\n"
        )

    overall = [r for r in rows if r["cell"] == "overall"]
    parts = ["## Envelope: all cells\n\n", head.format(first="agent")]
    parts += [line(r["agent"], r) for r in overall]
    parts.append("".join(f"\n{x}" for x in extra) + "\n")
    for agent in dict.fromkeys(r["agent"] for r in rows):
        parts += [f"\n## {agent}, by cell\n\n", head.format(first="cell")]
        parts += [line(r["cell"], r) for r in rows if r["agent"] == agent]
    n_cells = len(envelope_cells())
    parts.append(
        f"\nHeld-out envelope: {n_cells} cells (v0 bins x grounds x dynamics x adhesion), "
        f"{falls_per_cell} falls each, drawn from numpy SeedSequence({ENVELOPE_ENTROPY:#x}) "
        "(disjoint from every training seed). Peak statistics are over the falls each agent "
        "arrests ('-': none); IQM = interquartile mean; the impact speed is over the falls "
        f"that end on the trunk. Environment: {env_kwargs}.\n"
    )
    return "".join(parts)


def plot_traces(episodes: dict[str, list[Episode]], path: Path, picks=(0.0, 0.5, 1.0)) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    any_eps = next(iter(episodes.values()))
    v0s = np.array([e.v0 for e in any_eps])
    idx = [int(np.argmin(abs(v0s - p))) for p in picks]
    fig, axes = plt.subplots(1, len(idx), figsize=(5 * len(idx), 3.6), sharey=True)
    for ax, i in zip(np.atleast_1d(axes), idx, strict=True):
        landed, missed = [], []
        for name, eps in episodes.items():
            e = eps[i]
            if not e.arrested:  # no trace: a trunk impact must not look like a gentle landing
                missed.append(name)
                ax.plot([], [], label=f"{name}: not arrested", lw=0)
                continue
            ax.plot(e.t, e.force_y, label=name, lw=1.2)
            landed += [t for t, f in zip(e.t, e.force_y, strict=True) if f != 0.0][:1]
        if missed:
            ax.text(0.02, 0.97, "not arrested: " + ", ".join(missed), transform=ax.transAxes,
                    va="top", fontsize=7)  # fmt: skip
        # From 0.3 s before the first touchdown to 0.6 s after it: the impacts, not the flight.
        first = min(landed, default=0.3)
        ax.set_xlim(max(first - 0.3, 0.0), first + 0.6)
        ax.set_title(f"v0 = {v0s[i]:.2f} m/s")
        ax.set_xlabel("t (s)")
    np.atleast_1d(axes)[0].set_ylabel("F_y, both hands (N)")
    np.atleast_1d(axes)[-1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_peak_vs_v0(episodes: dict[str, list[Episode]], path: Path, n_bins: int = 6) -> None:
    """Median peak per v0 bin with the interquartile range as the interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    edges = np.linspace(0, 1, n_bins + 1)
    for name, eps in episodes.items():
        arrested = [e for e in eps if e.arrested]  # peaks of arrested falls only
        if not arrested:
            ax.plot([], [], lw=0, label=f"{name}: no arrested fall")
            continue
        v0 = np.array([e.v0 for e in arrested])
        pk = np.array([e.peak_force_y for e in arrested])
        ax.scatter(v0, pk, s=6, alpha=0.35)
        centres, med, lo, hi = [], [], [], []
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            sel = (v0 >= a) & (v0 <= b)
            if sel.any():
                centres.append((a + b) / 2)
                q = np.percentile(pk[sel], [25, 50, 75])
                lo.append(q[0])
                med.append(q[1])
                hi.append(q[2])
        line = ax.plot(centres, med, marker="o", label=name)[0]
        ax.fill_between(centres, lo, hi, color=line.get_color(), alpha=0.15)
    ax.axhline(2 * FRACTURE_LOAD, color="k", ls=":", lw=1, label="2 x 2142 N")
    ax.set_xlabel("v0 (m/s)")
    ax.set_ylabel("peak F_y of arrested falls, both hands (N)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_learning_curves(runs: list[Path], path: Path) -> None:
    """Training episodes (monitor.csv, rolling mean) and the periodic evaluations."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
    rate_ax = ax1.twinx()
    rate_ax.set_ylabel("arrest rate (dotted)")
    rate_ax.set_ylim(0, 1.05)
    for i, run in enumerate(runs):
        steps, peak, arrested = _monitor(run / "monitor.csv")
        if arrested.size > 1:
            # peaks of arrested training falls only: a trunk impact has no hand force to count
            color = f"C{i % 10}"
            sel = arrested.astype(bool)
            w = max(1, min(200, int(sel.sum()) // 20))
            if sel.sum() >= w:
                kernel = np.ones(w) / w
                ax1.plot(steps[sel][w - 1 :], np.convolve(peak[sel], kernel, "valid"),
                         label=f"run {i}", color=color)  # fmt: skip
            w = max(1, min(200, arrested.size // 20))
            rate = np.convolve(arrested, np.ones(w) / w, "valid")
            rate_ax.plot(steps[w - 1 :], rate, ls=":", color=color)
        ev = run / "evaluations.npz"
        if ev.is_file():
            d = np.load(ev)
            r = d["results"]
            ax2.plot(d["timesteps"], r.mean(axis=1), marker="o", label=f"run {i}")
    ax1.set_xlabel("environment steps")
    ax1.set_ylabel("training: peak F_y of arrested falls (N), rolling mean")
    ax2.set_xlabel("environment steps")
    ax2.set_ylabel("eval return (= -peak/W - penalties)")
    for ax in (ax1, ax2):
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _monitor(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(cumulative steps, peak_force_y, arrested as 0/1) of a monitor.csv, empty if none."""
    if not path.is_file():
        return np.zeros(0), np.zeros(0), np.zeros(0)
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    steps = np.cumsum([int(r["l"]) for r in rows]) if rows else np.zeros(0)
    peak = np.array([float(r["peak_force_y"]) for r in rows])
    arrested = np.array([r["arrested"] == "True" for r in rows], dtype=float)
    return steps, peak, arrested


def make_gif(env_kwargs, scenarios, policies, ppo_name: str, path: Path) -> None:
    """The middle scenario under PPO (left) and the exponential profile (right)."""
    from PIL import Image

    from fallenv.render import Renderer

    renderer = Renderer()
    options = scenarios[len(scenarios) // 2]
    by_name = dict(policies)
    strips = []
    for name in (ppo_name, "exponential"):
        env = ForwardFallEnv(**env_kwargs)
        obs, _ = env.reset(seed=0, options=options)
        policy = by_name[name]
        policy.reset(env)
        label = f"{name}, v0 = {env.scenario.v0:.2f} m/s"
        frames = [renderer.rgb_array(env.frame(label))]
        done = False
        while not done:
            obs, _, term, trunc, _ = env.step(policy.act(obs))
            done = term or trunc
            frames.append(renderer.rgb_array(env.frame(label)))
        strips.append(frames[::2])
    n = max(len(s) for s in strips)
    strips = [s + [s[-1]] * (n - len(s)) for s in strips]
    images = [Image.fromarray(np.concatenate([a, b], axis=1)) for a, b in zip(*strips, strict=True)]
    images[0].save(path, save_all=True, append_images=images[1:], duration=40, loop=0)


def parse_cem(items: list[str]):
    """``CEMConfig`` of KEY=VALUE settings (None for none); ValueError naming a bad one."""
    from dataclasses import fields

    from agents.optimal import CEMConfig

    if not items:
        return None
    types = {f.name: f.type for f in fields(CEMConfig)}
    values = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or key not in types:
            raise ValueError(f"--cem: {item!r} is not KEY=VALUE with KEY one of {sorted(types)}")
        kind = int if types[key] in (int, "int") else float
        try:
            values[key] = kind(text)
        except ValueError:
            raise ValueError(f"--cem: {key} must be {kind.__name__}, got {text!r}") from None
        if values[key] < 0 or (kind is int and key in ("population", "n_knots")
                               and values[key] < 2):  # fmt: skip
            raise ValueError(f"--cem: {key} out of range, got {text!r}")
    return CEMConfig(**values)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="*", help="run folders of train/ppo.py")
    p.add_argument("--out", default=None, help="output folder (default: the first run)")
    p.add_argument("--scenarios", type=int, default=N_SCENARIOS, help="held-out set size")
    p.add_argument("--which", choices=("final", "best"), default="final", help="PPO model")
    p.add_argument("--no-gif", action="store_true")
    p.add_argument("--envelope", action="store_true", help="the stratified envelope instead")
    p.add_argument("--falls-per-cell", type=int, default=FALLS_PER_CELL,
                   help=f"--envelope: falls per cell (default {FALLS_PER_CELL})")  # fmt: skip
    p.add_argument("--optimal", action="store_true",
                   help="--envelope: include the optimal agent (about "
                        f"{OPTIMAL_SECONDS_PER_FALL:.0f} s per fall, cached)")  # fmt: skip
    p.add_argument("--cem", nargs="+", default=[], metavar="KEY=VALUE",
                   help="the optimal agent's search settings (agents.optimal.CEMConfig), e.g. "
                        "--cem population=64 iterations=15")  # fmt: skip
    args = p.parse_args(argv)
    try:
        cem = parse_cem(args.cem)
    except ValueError as e:
        p.error(str(e))
    runs = [Path(r) for r in args.runs]
    if not runs and not (args.envelope and args.out):
        p.error("give at least one run folder (--envelope --out DIR: the baselines alone)")
    if not args.envelope and (args.optimal or args.falls_per_cell != FALLS_PER_CELL):
        p.error("--optimal and --falls-per-cell are options of --envelope")
    if args.envelope:
        count, option = args.falls_per_cell, "--falls-per-cell"
    else:
        count, option = args.scenarios, "--scenarios"
    try:  # every input before the minutes of work (the optimal agent's search)
        check_inputs(runs, Path(args.out) if args.out else None, count, args.which, option)
    except InputError as e:
        p.error(str(e))
    kwargs = {"optimal": {"cem": cem}} if cem is not None else None
    if args.envelope:
        evaluate_envelope(runs, args.out, args.falls_per_cell, args.which, optimal=args.optimal,
                          agent_kwargs=kwargs)  # fmt: skip
    else:
        evaluate_runs(runs, args.out, args.scenarios, args.which, gif=not args.no_gif,
                      agent_kwargs=kwargs)  # fmt: skip


if __name__ == "__main__":
    main()
