"""Run-level statistics and the per-seed acceptance checks of a held-out envelope evaluation.

    python train/acceptance.py runs/envelope/envelope_episodes.csv [--out DIR]
                               [--reference optimal|blind_optimal]

Reads the falls that ``train/evaluate.py --envelope RUN... --optimal`` played (one row per fall
and agent; PPO's runs are ``ppo`` or ``ppo[0]``, ``ppo[1]``...) and writes ``acceptance.md`` and
``acceptance.csv``.

- A fall is **arrestable** when the optimal agent (the per-fall optimum) arrests it.
- ForwardFallElbow-v0 (an evaluation with the strategies ``natural``, ``stiff_arm``, ``soft``)
  has its own targets (``ELBOW``): its first baseline is ``best_strategy``, per fall the
  strategy that arrests it with the lowest peak (where none arrests, the one whose trunk lands
  slowest), and PPO's share of falls above the 2142-N fracture load is held to the optimum's +
  2 points. Without an optimum (there is none yet for this model) the checks against it say
  "not measured" (and do not pass), and the arrest rate is over the falls some other agent
  arrests: a lower bound of the arrestable ones.
- **Per seed**, on its own: the arrest rate on arrestable falls, the cells where it has a trunk
  impact although the optimum has none, the falls a baseline arrests and it does not, the
  median over the falls both arrest of its peak / the baseline's (``exponential``,
  ``exponential_tuned``, ``optimal``; per cell for the optimum) with a 95 % interval that
  resamples falls, and on the falls the optimum does not arrest its median trunk impact speed
  against theirs. Each line says whether the issue's threshold holds.
- **Pooled over seeds**: the IQM and the median of the peak ratios over runs and falls with a
  95 % interval from a two-level bootstrap that resamples runs (with replacement) and, inside,
  falls stratified by cell, so the spread between seeds widens it (rliable's point: report
  run-level uncertainty), and the probability that PPO's peak is below a baseline's on a fall
  (ties count half), with its interval; the arrested share of the arrestable falls, pooled the
  same way and run by run.
- **Where the arrestable falls are missed**, over all runs, by v0 bin and ground: how many,
  the trunk's impact speed in them, and PPO's peak against the optimum's where the hands landed.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from train.common.seeds import parse_seeds


@dataclass(frozen=True)
class Targets:
    """One environment's acceptance numbers: (median, upper end of its 95 % interval) for each
    baseline's peak ratio, and the ratios to the optimum overall and in every cell."""

    baselines: tuple[str, ...]
    ratios: dict[str, tuple[float, float]]
    optimal_overall: float
    optimal_cell: float
    arrest_rate: float = 0.99
    impact_speed_vs_optimal: float = 1.10
    fracture_points: float | None = None
    """PPO's share above the fracture load at most the optimum's + this (None: not checked)."""


PAPER = Targets(
    ("exponential", "exponential_tuned"),
    {"exponential": (0.85, 0.90), "exponential_tuned": (0.90, 0.95)},
    1.10,
    1.15,
)
ELBOW = Targets(("best_strategy", "exponential"), {"best_strategy": (0.80, 0.85)}, 1.10, 1.20,
                fracture_points=0.02)  # fmt: skip
"""The issues' targets: ForwardFall's envelope, and the elbow model's."""
BASELINES = PAPER.baselines
THRESHOLDS = {"arrest_rate": PAPER.arrest_rate, **PAPER.ratios,
              "optimal_overall": PAPER.optimal_overall, "optimal_cell": PAPER.optimal_cell,
              "impact_speed_vs_optimal": PAPER.impact_speed_vs_optimal}  # fmt: skip
STRATEGIES = ("natural", "stiff_arm", "soft")
"""The elbow model's documented strategies (``agents/strategies.py``)."""
FRACTURE_LOAD = 2142.0
"""N per wrist, Burkhart et al. (2012)."""
N_BOOT = 2000


@dataclass
class Fall:
    scenario: int
    cell: str
    peak: float
    arrested: bool
    trunk_impact: bool
    speed: float


def read(path: Path) -> dict[str, dict[int, Fall]]:
    """Agent -> scenario index -> fall."""
    by_agent: dict[str, dict[int, Fall]] = defaultdict(dict)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            speed = float(row["trunk_impact_speed"]) if row["trunk_impact_speed"] else math.nan
            fall = Fall(
                int(row["scenario"]),
                row["cell"],
                float(row["peak_force_y"]),
                row["arrested"] == "True",
                row["trunk_impact"] == "True",
                speed,
            )
            by_agent[row["agent"]][fall.scenario] = fall
    return dict(by_agent)


def best_strategy(agents: dict[str, dict[int, Fall]]) -> dict[int, Fall]:
    """Per fall, the strategy that arrests it with the lowest peak; where none arrests, the one
    whose trunk lands slowest."""
    present = [agents[s] for s in STRATEGIES if s in agents]
    best = {}
    for i in present[0]:
        falls = [a[i] for a in present]
        arrested = [f for f in falls if f.arrested]
        if arrested:
            best[i] = min(arrested, key=lambda f: f.peak)
        else:
            best[i] = min(falls, key=lambda f: f.speed if math.isfinite(f.speed) else math.inf)
    return best


def ratio_array(a: dict[int, Fall], b: dict[int, Fall], falls: list[int]) -> np.ndarray:
    """a's peak / b's peak on the falls of ``falls`` both arrest (NaN elsewhere)."""
    return np.array(
        [
            a[i].peak / b[i].peak if a[i].arrested and b[i].arrested and b[i].peak > 0 else math.nan
            for i in falls
        ]
    )


def _median_ci(x: np.ndarray) -> tuple[float, float, float]:
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan, math.nan, math.nan
    if x.size < 3 or np.ptp(x) == 0:
        return float(np.median(x)), float(np.median(x)), float(np.median(x))
    ci = stats.bootstrap(
        (x,),
        np.median,
        n_resamples=N_BOOT,
        confidence_level=0.95,
        method="percentile",
        random_state=np.random.default_rng(0),
    )
    return (
        float(np.median(x)),
        float(ci.confidence_interval.low),
        float(ci.confidence_interval.high),
    )


def run_bootstrap(
    values: np.ndarray, cells: np.ndarray, statistic, n_boot: int = N_BOOT, seed: int = 0
) -> tuple[float, float, float]:
    """(statistic, 2.5 %, 97.5 %) of ``values`` (runs x falls, NaN = not counted) resampling
    runs with replacement and, inside, falls with replacement within each cell."""
    rng = np.random.default_rng(seed)
    n_runs = values.shape[0]
    groups = [np.flatnonzero(cells == c) for c in np.unique(cells)]

    def stat(v: np.ndarray) -> float:
        v = v[np.isfinite(v)]
        return float(statistic(v)) if v.size else math.nan

    point = stat(values.ravel())
    boots = []
    for _ in range(n_boot):
        runs = rng.integers(0, n_runs, n_runs)
        cols = np.concatenate([rng.choice(g, g.size) for g in groups])
        boots.append(stat(values[np.ix_(runs, cols)].ravel()))
    boots = np.array(boots)
    boots = boots[np.isfinite(boots)]
    if boots.size == 0:
        return point, math.nan, math.nan
    return point, float(np.percentile(boots, 2.5)), float(np.percentile(boots, 97.5))


def iqm(x: np.ndarray) -> float:
    return float(stats.trim_mean(x, 0.25))


def _ok(flag: bool) -> str:
    return "yes" if flag else "**no**"


def _adder(name: str, rows: list[dict], lines: list[str]):
    """``add(check, value, threshold, passed)``: one check as a CSV row and a table line
    (``passed`` None: not measured, which does not pass)."""

    def add(check: str, value: str, threshold: str, passed: bool | None) -> None:
        rows.append({"run": name, "check": check, "value": value, "threshold": threshold,
                     "passed": bool(passed)})  # fmt: skip
        holds = "not measured" if passed is None else _ok(passed)
        lines.append(f"| {check} | {value} | {threshold} | {holds} |")

    return add


def _baseline_checks(add, ppo: dict[int, Fall], agents: dict[str, dict[int, Fall]],
                     falls: list[int], t: Targets) -> None:  # fmt: skip
    """Per baseline: the falls it arrests and PPO does not, and the median peak ratio."""
    for b in t.baselines:
        if b not in agents:
            continue
        missed = [i for i in falls if agents[b][i].arrested and not ppo[i].arrested]
        add(f"falls {b} arrests and PPO does not", str(len(missed)), "0", not missed)
        if b not in t.ratios:
            continue
        med, lo, hi = _median_ci(ratio_array(ppo, agents[b], falls))
        m_thr, hi_thr = t.ratios[b]
        add(f"median PPO / {b} peak (both arrest), 95 % interval",
            f"{med:.3f} [{lo:.3f}, {hi:.3f}]", f"<= {m_thr}, upper < {hi_thr}",
            bool(med <= m_thr and hi < hi_thr))  # fmt: skip


def _fracture_share(agent: dict[int, Fall], falls: list[int]) -> float:
    """The share of the agent's arrested falls above the fracture load per wrist (NaN: none)."""
    over = [agent[i].peak / 2 > FRACTURE_LOAD for i in falls if agent[i].arrested]
    return float(np.mean(over)) if over else math.nan


def seed_report(
    name: str, ppo: dict[int, Fall], agents: dict[str, dict[int, Fall]], t: Targets = PAPER
) -> tuple:
    """Markdown lines and CSV rows of one seed's acceptance (against ``agents["optimal"]``, or
    without an optimum, against the falls some other agent arrests: see the module)."""
    if "optimal" in agents:
        return _seed_report(name, ppo, agents, t)
    return _seed_report_without_optimum(name, ppo, agents, t)


def _seed_report_without_optimum(
    name: str, ppo: dict[int, Fall], agents: dict[str, dict[int, Fall]], t: Targets
) -> tuple:
    falls = sorted(ppo)
    others = {k: v for k, v in agents.items() if not k.startswith("ppo") and k != "passive"}
    reference = [i for i in falls if any(a[i].arrested for a in others.values())]
    rows, lines = [], [f"### {name}", ""]
    add = _adder(name, rows, lines)
    lines += ["| check | value | threshold | holds |", "|---|---|---|---|"]
    rate = np.mean([ppo[i].arrested for i in reference]) if reference else math.nan
    add(f"arrested, of the {len(reference)} falls another agent arrests (a lower bound of the "
        "arrestable)", f"{rate:.1%}", f">= {t.arrest_rate:.0%}",
        bool(rate >= t.arrest_rate))  # fmt: skip
    _baseline_checks(add, ppo, agents, falls, t)
    over = _fracture_share(ppo, falls)
    add("share of PPO's arrested falls above 2142 N per wrist", f"{over:.1%}",
        "<= the optimum's + 2 points", None)  # fmt: skip
    add("median PPO / optimal peak, overall and per cell", "-",
        f"<= {t.optimal_overall} overall, {t.optimal_cell} per cell", None)  # fmt: skip
    none = [i for i in falls if not any(a[i].arrested for a in (ppo, *others.values()))]
    if none:

        def med_speed(agent: dict[int, Fall]) -> float:
            v = [agent[i].speed for i in none if agent[i].trunk_impact]
            return float(np.median(v)) if v else math.nan

        speeds = {k: med_speed(v) for k, v in others.items()}
        add(f"median trunk impact speed on the {len(none)} falls no agent arrests",
            f"{med_speed(ppo):.2f} m/s (" + ", ".join(f"{k} {v:.2f}" for k, v in speeds.items())
            + ")", f"<= {t.impact_speed_vs_optimal} x the optimum's", None)  # fmt: skip
    lines.append("")
    return lines, rows


def _seed_report(
    name: str, ppo: dict[int, Fall], agents: dict[str, dict[int, Fall]], t: Targets
) -> tuple:
    opt = agents["optimal"]
    falls = sorted(ppo)
    cells = sorted({ppo[i].cell for i in falls})
    arrestable = [i for i in falls if opt[i].arrested]
    unarrestable = [i for i in falls if not opt[i].arrested]
    rows, lines = [], [f"### {name}", ""]
    add = _adder(name, rows, lines)
    lines += ["| check | value | threshold | holds |", "|---|---|---|---|"]
    rate = np.mean([ppo[i].arrested for i in arrestable]) if arrestable else math.nan
    add(
        f"arrested, of the {len(arrestable)} arrestable falls",
        f"{rate:.1%}",
        f">= {t.arrest_rate:.0%}",
        bool(rate >= t.arrest_rate),
    )
    bad_cells = [
        c
        for c in cells
        if not any(opt[i].trunk_impact for i in falls if ppo[i].cell == c)
        and any(ppo[i].trunk_impact for i in falls if ppo[i].cell == c)
    ]
    add(
        "cells with a trunk impact where the optimum has none",
        str(len(bad_cells))
        + (
            f" ({'; '.join(label(c) for c in bad_cells[:4])}{'...' if len(bad_cells) > 4 else ''})"
            if bad_cells
            else ""
        ),
        "0",
        not bad_cells,
    )
    _baseline_checks(add, ppo, agents, falls, t)
    if t.fracture_points is not None:
        s_ppo, s_opt = _fracture_share(ppo, falls), _fracture_share(opt, falls)
        add("share of arrested falls above 2142 N per wrist",
            f"{s_ppo:.1%} (optimal {s_opt:.1%})", f"<= optimal's + {t.fracture_points:.0%}",
            bool(s_ppo <= s_opt + t.fracture_points))  # fmt: skip
    med, lo, hi = _median_ci(ratio_array(ppo, opt, falls))
    add(
        "median PPO / optimal peak, overall",
        f"{med:.3f} [{lo:.3f}, {hi:.3f}]",
        f"<= {t.optimal_overall}",
        bool(med <= t.optimal_overall),
    )
    worst = []
    for c in cells:
        r = ratio_array(ppo, opt, [i for i in falls if ppo[i].cell == c])
        r = r[np.isfinite(r)]
        if r.size:
            worst.append((float(np.median(r)), c))
    worst.sort(reverse=True)
    if worst:
        add(
            "largest per-cell median PPO / optimal",
            f"{worst[0][0]:.3f} ({label(worst[0][1])})",
            f"<= {t.optimal_cell} in every cell",
            worst[0][0] <= t.optimal_cell,
        )
    if unarrestable:

        def med_speed(agent: dict[int, Fall]) -> float:
            v = [agent[i].speed for i in unarrestable if agent[i].trunk_impact]
            return float(np.median(v)) if v else math.nan

        s_ppo, s_opt = med_speed(ppo), med_speed(opt)
        s_base = {b: med_speed(agents[b]) for b in t.baselines if b in agents}
        passed = s_ppo <= t.impact_speed_vs_optimal * s_opt and all(
            s_ppo < v for v in s_base.values()
        )
        add(
            f"median trunk impact speed on the {len(unarrestable)} unarrestable falls",
            f"{s_ppo:.2f} m/s (optimal {s_opt:.2f}, "
            + ", ".join(f"{b} {v:.2f}" for b, v in s_base.items())
            + ")",
            "<= 1.10 x optimal's, below both exponentials'",
            bool(passed),
        )
    for b in t.baselines:
        if b in t.ratios and b in agents:
            med, lo, hi = _median_ci(ratio_array(opt, agents[b], falls))
            lines.append(
                f"| (bound) median optimal / {b} peak (both arrest) | {med:.3f} [{lo:.3f}, "
                f"{hi:.3f}] | what any policy can reach, up to the search's gap | - |"
            )
    lines.append("")
    return lines, rows


def pooled_report(
    ppos: dict[str, dict[int, Fall]], agents: dict[str, dict[int, Fall]], t: Targets = PAPER
) -> list:
    falls = sorted(next(iter(ppos.values())))
    cells = np.array([next(iter(ppos.values()))[i].cell for i in falls])
    lines = [
        f"### Pooled over {len(ppos)} runs (two-level bootstrap: runs, then falls by cell)",
        "",
        "| PPO against | IQM of peak ratio [95 %] | median [95 %] | P(PPO peak lower) [95 %] |",
        "|---|---|---|---|",
    ]
    for b in (*t.baselines, "optimal"):
        if b not in agents:
            continue
        ratios = np.stack([ratio_array(p, agents[b], falls) for p in ppos.values()])
        i_p, i_lo, i_hi = run_bootstrap(ratios, cells, iqm)
        m_p, m_lo, m_hi = run_bootstrap(ratios, cells, np.median)
        wins = np.where(np.isfinite(ratios), (ratios < 1) + 0.5 * (ratios == 1), np.nan)
        w_p, w_lo, w_hi = run_bootstrap(wins, cells, np.mean)
        lines.append(
            f"| {b} | {i_p:.3f} [{i_lo:.3f}, {i_hi:.3f}] | {m_p:.3f} [{m_lo:.3f}, "
            f"{m_hi:.3f}] | {w_p:.2f} [{w_lo:.2f}, {w_hi:.2f}] |"
        )
    lines += ["", *arrest_lines(ppos, agents), ""]
    return lines


def arrest_lines(ppos: dict[str, dict[int, Fall]], agents: dict[str, dict[int, Fall]]) -> list:
    """The runs' arrested share of the arrestable falls: pooled with the two-level bootstrap's
    interval, and each run's, lowest to highest (empty without an optimum)."""
    if "optimal" not in agents:
        return []
    opt = agents["optimal"]
    falls = sorted(i for i in next(iter(ppos.values())) if opt[i].arrested)
    if not falls:
        return []
    cells = np.array([opt[i].cell for i in falls])
    arrested = np.array([[float(p[i].arrested) for i in falls] for p in ppos.values()])
    share, lo, hi = run_bootstrap(arrested, cells, np.mean)
    each = ", ".join(f"{r:.1%}" for r in sorted(arrested.mean(axis=1)))
    return [f"Arrested, of the {len(falls)} arrestable falls: {share:.1%} [{lo:.1%}, {hi:.1%}] "
            f"pooled (95 %, runs then falls by cell); per run {each}."]  # fmt: skip


def miss_lines(ppos: dict[str, dict[int, Fall]], agents: dict[str, dict[int, Fall]]) -> list:
    """Where the runs miss the arrestable falls, by the first two parts of the cell (v0 bin and
    ground): the misses over all runs, the trunk's median impact speed in them, and the median
    of PPO's peak over the optimum's where the hands landed (a peak above 0 N)."""
    if "optimal" not in agents:
        return []
    opt = agents["optimal"]
    groups: dict[str, list[tuple[Fall, Fall]]] = defaultdict(list)
    totals: dict[str, int] = defaultdict(int)
    for p in ppos.values():
        for i, f in p.items():
            if opt[i].arrested:
                key = " / ".join(f.cell.split(" | ")[:2])
                totals[key] += 1
                if not f.arrested:
                    groups[key].append((f, opt[i]))
    missed = [m for ms in groups.values() for m in ms]
    if not missed:
        return []
    header = ("| v0 / ground | missed, of the arrestable falls x runs | median trunk impact "
              "speed, m/s | median peak / optimum's (the hands landed) |")  # fmt: skip
    lines = [f"### Where the arrestable falls are missed ({len(ppos)} runs)", "", header,
             "|---|---:|---:|---:|"]  # fmt: skip

    def row(name: str, ms: list[tuple[Fall, Fall]], total: int) -> str:
        speeds = [f.speed for f, _ in ms if math.isfinite(f.speed)]
        ratios = [f.peak / o.peak for f, o in ms if f.peak > 0 and o.peak > 0]
        speed = f"{np.median(speeds):.2f}" if speeds else "-"
        ratio = f"{np.median(ratios):.3f} ({len(ratios)})" if ratios else "-"
        return f"| {name} | {len(ms)} of {total} | {speed} | {ratio} |"

    for key in sorted(groups, key=lambda k: -len(groups[k])):
        lines.append(row(key, groups[key], totals[key]))
    lines += [row("all", missed, sum(totals.values())), ""]
    return lines


def label(cell: str) -> str:
    """A cell's label for a markdown table cell (its parts joined by '/', not '|')."""
    return cell.replace(" | ", " / ")


def arrestable_table(by_cell: dict[str, list[bool]]) -> list[str]:
    """The optimum's arrest rate per cell: rows v0 bin and ground, columns dynamics and
    adhesion (labels "v0 bin | ground | dynamics | adhesion")."""
    parts = {c: c.split(" | ") for c in by_cell}
    if any(len(p) != 4 for p in parts.values()):
        return ["| cell | arrestable |", "|---|---|"] + [
            f"| {label(c)} | {np.mean(v):.0%} |" for c, v in sorted(by_cell.items())
        ]
    rows = sorted({tuple(p[:2]) for p in parts.values()})
    cols = sorted({tuple(p[2:]) for p in parts.values()})
    share = {tuple(parts[c]): np.mean(v) for c, v in by_cell.items()}
    lines = [
        "| v0 / ground | " + " | ".join(f"{d}, {a}" for d, a in cols) + " |",
        "|---|" + "---:|" * len(cols),
    ]
    for r in rows:
        cells = [f"{share[(*r, *c)]:.0%}" if (*r, *c) in share else "-" for c in cols]
        lines.append(f"| {r[0]} / {r[1]} | " + " | ".join(cells) + " |")
    return lines


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("episodes", help="envelope_episodes.csv of train/evaluate.py --envelope")
    p.add_argument("--out", default=None, help="output folder (default: the CSV's)")
    p.add_argument("--reference", default="optimal", choices=["optimal", "blind_optimal"],
                   help="the optimum the checks compare with: the per-fall optimum (default), or "
                        "the blind optimum, for a policy that does not see the ground")  # fmt: skip
    p.add_argument("--runs", default=None, metavar="I-J",
                   help="judge and pool only these PPO runs, by their index in the evaluation "
                        "(ppo[I]: e.g. 0-5, or 0,2); default: every run")  # fmt: skip
    args = p.parse_args(argv)
    path = Path(args.episodes)
    if not path.is_file():
        p.error(f"episodes: no such file {path}")
    agents = read(path)
    if args.reference != "optimal":  # the checks read "optimal": the reference takes its place
        if args.reference not in agents:
            p.error(f"--reference {args.reference}: the evaluation has no such agent (run "
                    "train/evaluate.py with --blind-optimal)")  # fmt: skip
        agents.pop("optimal", None)
        agents["optimal"] = agents.pop(args.reference)
    elbow = any(s in agents for s in STRATEGIES)
    targets = ELBOW if elbow else PAPER
    if "optimal" not in agents and not elbow:
        p.error("the evaluation has no optimal agent: run train/evaluate.py with --optimal")
    ppos = {k: v for k, v in agents.items() if k == "ppo" or k.startswith("ppo[")}
    if not ppos:
        p.error("the evaluation has no PPO run")
    if args.runs is not None:
        try:
            names = [f"ppo[{i}]" for i in parse_seeds(args.runs)]
        except ValueError as e:
            p.error(str(e).replace("--seeds", "--runs").replace("seeds", "runs"))
        if missing := [n for n in names if n not in ppos]:
            p.error(f"--runs: the evaluation has no {', '.join(missing)} (its runs: "
                    f"{', '.join(ppos)})")  # fmt: skip
        ppos = {n: ppos[n] for n in names}
    if elbow:
        agents["best_strategy"] = best_strategy(agents)
    lines = ["## Acceptance on the held-out envelope", ""]
    if args.reference != "optimal":
        lines += [f"The optimum of every check below is {args.reference} (arrestable: the falls "
                  "it arrests).", ""]  # fmt: skip
    if "optimal" in agents:
        opt = agents["optimal"]
        share = np.mean([f.arrested for f in opt.values()])
        lines += [f"{len(opt)} falls; arrestable (the optimum arrests them): {share:.1%}.", ""]
        by_cell = defaultdict(list)
        for f in opt.values():
            by_cell[f.cell].append(f.arrested)
        lines += arrestable_table(by_cell)
    else:
        lines.append(f"{len(next(iter(ppos.values())))} falls; no optimum in this evaluation.")
    lines.append("")
    rows = []
    for name, ppo in ppos.items():
        seed_lines, seed_rows = seed_report(name, ppo, agents, targets)
        lines += seed_lines
        rows += seed_rows
    if len(ppos) > 1:
        lines += pooled_report(ppos, agents, targets)
    lines += miss_lines(ppos, agents)
    text = "\n".join(lines)
    print(text)
    out = Path(args.out) if args.out else path.parent
    out.mkdir(parents=True, exist_ok=True)
    (out / "acceptance.md").write_text(text + "\n")
    with open(out / "acceptance.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return 0 if all(r["passed"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
