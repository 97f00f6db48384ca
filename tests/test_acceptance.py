"""train/acceptance.py: the per-seed checks and the run-level bootstrap, on synthetic falls."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from train import acceptance

COLUMNS = ("agent", "scenario", "cell", "peak_force_y", "arrested", "trunk_impact",
           "trunk_impact_speed")  # fmt: skip


def _write(path: Path, rows: list[tuple]) -> Path:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        w.writerows(rows)
    return path


def _falls(ppo_factor: dict[str, float], n: int = 40) -> list[tuple]:
    """Two cells; the optimum arrests all but the last 4 falls (trunk at 2 m/s); the baselines
    peak at 1000 + i N; PPO runs at ppo_factor x the optimum's peak of 800 + i N."""
    rows = []
    for i in range(n):
        cell = "a" if i < n // 2 else "b"
        arrestable = i < n - 4
        rows.append(("optimal", i, cell, 800 + i if arrestable else 0, arrestable,
                     not arrestable, "" if arrestable else 2.0))  # fmt: skip
        for b in ("exponential", "exponential_tuned"):
            rows.append((b, i, cell, 1000 + i, arrestable, not arrestable,
                         "" if arrestable else 3.0))  # fmt: skip
        for name, k in ppo_factor.items():
            rows.append((name, i, cell, k * (800 + i) if arrestable else 0, arrestable,
                         not arrestable, "" if arrestable else 2.1))  # fmt: skip
    return rows


@pytest.mark.slow
def test_a_seed_that_meets_every_threshold_passes(tmp_path):
    path = _write(tmp_path / "e.csv", _falls({"ppo[0]": 1.02, "ppo[1]": 1.05}))
    assert acceptance.main([str(path)]) == 0
    text = (tmp_path / "acceptance.md").read_text()
    assert "ppo[0]" in text and "Pooled over 2 runs" in text and "**no**" not in text


@pytest.mark.slow
def test_one_bad_seed_fails_on_its_own_numbers(tmp_path):
    # ppo[1] is 20 % worse than the optimum: its own median ratio breaks 1.10 (and 0.85 vs
    # the exponential profile: 960/1000), while ppo[0] still passes.
    path = _write(tmp_path / "e.csv", _falls({"ppo[0]": 1.02, "ppo[1]": 1.20}))
    assert acceptance.main([str(path)]) == 1
    with open(tmp_path / "acceptance.csv") as f:
        rows = list(csv.DictReader(f))
    failed = {(r["run"], r["check"]) for r in rows if r["passed"] == "False"}
    assert all(run == "ppo[1]" for run, _ in failed)
    assert ("ppo[1]", "median PPO / optimal peak, overall") in failed


def test_run_bootstrap_widens_with_the_spread_between_runs():
    cells = np.array(["a"] * 50 + ["b"] * 50)
    rng = np.random.default_rng(0)
    base = rng.normal(0.8, 0.01, (1, 100))
    alike = np.repeat(base, 5, axis=0)
    spread = alike + np.array([[-0.1], [-0.05], [0.0], [0.05], [0.1]])
    _, lo1, hi1 = acceptance.run_bootstrap(alike, cells, np.median, n_boot=400)
    _, lo2, hi2 = acceptance.run_bootstrap(spread, cells, np.median, n_boot=400)
    assert hi2 - lo2 > 5 * (hi1 - lo1)


def test_the_pooled_arrest_rate_is_over_the_arrestable_falls_with_each_run(tmp_path):
    # ppo[1] misses the first 9 of the 36 arrestable falls (cell a): 75 % alone, 87.5 % pooled
    rows = [r if not (r[0] == "ppo[1]" and r[1] < 9) else (*r[:3], 0, False, True, 1.0)
            for r in _falls({"ppo[0]": 1.02, "ppo[1]": 1.02})]  # fmt: skip
    agents = acceptance.read(_write(tmp_path / "e.csv", rows))
    ppos = {k: v for k, v in agents.items() if k.startswith("ppo")}
    (line,) = acceptance.arrest_lines(ppos, agents)
    assert line.startswith("Arrested, of the 36 arrestable falls: 87.5% [")
    assert line.endswith("per run 75.0%, 100.0%.")
    low, high = (float(x) for x in line.split("[")[1].split("]")[0].replace("%", "").split(", "))
    assert low < 87.5 < high


def test_the_misses_are_counted_where_they_happen_with_their_trunk_speed(tmp_path):
    # ppo[1] misses 9 arrestable falls of cell a: 3 with the hands landed at 1.5x the
    # optimum's peak, 6 without landing them; the trunk at 1.0 m/s in all
    rows = []
    for r in _falls({"ppo[0]": 1.02, "ppo[1]": 1.02}):
        if r[0] == "ppo[1]" and r[1] < 9:
            r = (*r[:3], 1.5 * (800 + r[1]) if r[1] < 3 else 0, False, True, 1.0)
        rows.append(r)
    agents = acceptance.read(_write(tmp_path / "e.csv", rows))
    ppos = {k: v for k, v in agents.items() if k.startswith("ppo")}
    lines = acceptance.miss_lines(ppos, agents)
    assert "| a | 9 of 40 | 1.00 | 1.500 (3) |" in lines
    assert "| all | 9 of 72 | 1.00 | 1.500 (3) |" in lines
    assert not any(line.startswith("| b |") for line in lines)
    assert acceptance.miss_lines({"ppo[0]": ppos["ppo[0]"]}, agents) == []


def test_missing_optimal_is_refused(tmp_path):
    path = _write(tmp_path / "e.csv", [r for r in _falls({"ppo": 1.0}) if r[0] != "optimal"])
    with pytest.raises(SystemExit):
        acceptance.main([str(path)])


def _elbow_falls(ppo_factor: float, n: int = 40) -> list[tuple]:
    """The elbow model's evaluation without an optimum: stiff_arm arrests every fall at 1500 +
    i N; natural arrests the even falls at 1000 + i N, soft the first half at 900 + i N; PPO
    arrests every fall at ppo_factor x the best strategy's peak."""
    rows = []
    for i in range(n):
        cell = "a" if i < n // 2 else "b"
        peaks = {"stiff_arm": 1500 + i}
        if i % 2 == 0:
            peaks["natural"] = 1000 + i
        if i < n // 2:
            peaks["soft"] = 900 + i
        for s in ("natural", "stiff_arm", "soft"):
            ok = s in peaks
            rows.append((s, i, cell, peaks.get(s, 0), ok, not ok, "" if ok else 1.5))
        rows.append(("exponential", i, cell, 1600 + i, True, False, ""))
        rows.append(("ppo", i, cell, ppo_factor * min(peaks.values()), True, False, ""))
    return rows


def test_best_strategy_is_the_lowest_arresting_peak_of_each_fall():
    agents = acceptance.read(_write_rows(_elbow_falls(0.7)))
    best = acceptance.best_strategy(agents)
    assert best[0].peak == 900 and best[1].peak == 901  # soft, first half
    assert best[22].peak == 1022 and best[23].peak == 1523  # natural (even) or stiff_arm


def _write_rows(rows: list[tuple], path: Path | None = None) -> Path:
    import tempfile

    path = path or Path(tempfile.mkdtemp()) / "e.csv"
    return _write(path, rows)


@pytest.mark.parametrize(("factor", "ratio_holds"), [(0.7, True), (0.9, False)])
def test_elbow_checks_against_the_best_strategy_and_leave_the_optimum_unmeasured(
    tmp_path, factor, ratio_holds
):
    path = _write(tmp_path / "e.csv", _elbow_falls(factor))
    assert acceptance.main([str(path)]) == 1  # the optimum's checks are not measured
    with open(tmp_path / "acceptance.csv") as f:
        rows = {r["check"]: r for r in csv.DictReader(f)}
    ratio = rows["median PPO / best_strategy peak (both arrest), 95 % interval"]
    assert ratio["value"].startswith(f"{factor:.3f}")
    assert (ratio["passed"] == "True") is ratio_holds
    text = (tmp_path / "acceptance.md").read_text()
    assert "not measured" in text and "no optimum in this evaluation" in text


def test_elbow_with_an_optimum_checks_it_and_reports_the_bound(tmp_path):
    """An optimum at 0.9 x the best strategy's peak: PPO at 0.95 x it (1.056 x the optimum)
    passes the optimum's checks, and the report gives the bound 0.900 any policy meets."""
    rows = _elbow_falls(0.95)
    for i in range(40):
        best = min(p for (a, j, _, p, ok, *_r) in rows if j == i and ok and a in
                   ("natural", "stiff_arm", "soft"))  # fmt: skip
        rows.append(("optimal", i, "a" if i < 20 else "b", 0.9 * best, True, False, ""))
    path = _write(tmp_path / "e.csv", rows)
    acceptance.main([str(path)])
    with open(tmp_path / "acceptance.csv") as f:
        checks = {r["check"]: r for r in csv.DictReader(f)}
    assert checks["median PPO / optimal peak, overall"]["passed"] == "True"
    assert checks["share of arrested falls above 2142 N per wrist"]["passed"] == "True"
    text = (tmp_path / "acceptance.md").read_text()
    assert "| (bound) median optimal / best_strategy peak (both arrest) | 0.900 [" in text


def test_the_blind_optimum_can_be_the_reference(tmp_path):
    # PPO at 1.05 x the blind optimum passes against it and fails against a sighted optimum
    # 20 % below the blind one (1.05 / 0.8 > 1.10)
    rows = [r for r in _falls({"ppo": 1.05}) if r[0] != "optimal"]
    blind = [("blind_optimal", *r[1:]) for r in _falls({}) if r[0] == "optimal"]
    sighted = [("optimal", r[1], r[2], 0.8 * r[3], *r[4:]) for r in blind]
    path = _write(tmp_path / "e.csv", rows + blind + sighted)
    acceptance.main([str(path), "--reference", "blind_optimal"])
    with open(tmp_path / "acceptance.csv") as f:
        blind_rows = {r["check"]: r["passed"] for r in csv.DictReader(f)}
    assert "blind_optimal" in (tmp_path / "acceptance.md").read_text()
    acceptance.main([str(path)])
    with open(tmp_path / "acceptance.csv") as f:
        sighted_rows = {r["check"]: r["passed"] for r in csv.DictReader(f)}
    key = "median PPO / optimal peak, overall"
    assert blind_rows[key] == "True" and sighted_rows[key] == "False"


def test_a_missing_reference_is_refused(tmp_path):
    path = _write(tmp_path / "e.csv", _falls({"ppo": 1.0}))
    with pytest.raises(SystemExit):
        acceptance.main([str(path), "--reference", "blind_optimal"])


@pytest.mark.slow
def test_runs_judges_and_pools_only_the_runs_named(tmp_path):
    # ppo[1] alone fails; without it the other two pass and pool as two runs
    path = _write(tmp_path / "e.csv", _falls({"ppo[0]": 1.02, "ppo[1]": 1.20, "ppo[2]": 1.03}))
    assert acceptance.main([str(path), "--runs", "0,2"]) == 0
    text = (tmp_path / "acceptance.md").read_text()
    assert "### ppo[0]" in text and "### ppo[2]" in text and "### ppo[1]" not in text
    assert "Pooled over 2 runs" in text and "**no**" not in text
    assert acceptance.main([str(path)]) == 1


@pytest.mark.parametrize(
    ("runs", "match"),
    [("3", "--runs: the evaluation has no ppo[3] (its runs: ppo[0], ppo[1])"),
     ("1-0", "--runs: '1-0' is an empty range"), ("a", "--runs: expected A-B")],
)  # fmt: skip
def test_runs_that_are_not_in_the_evaluation_are_named(tmp_path, capsys, runs, match):
    path = _write(tmp_path / "e.csv", _falls({"ppo[0]": 1.02, "ppo[1]": 1.05}))
    with pytest.raises(SystemExit):
        acceptance.main([str(path), "--runs", runs])
    assert match in capsys.readouterr().err
