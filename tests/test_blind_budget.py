"""train/blind_budget.py: its arguments, and one tiny run read back from its files."""

from __future__ import annotations

import csv

import pytest

from agents.blind_optimal import BlindCEM
from train import blind_budget

TINY = BlindCEM(companions=1, coarse_population=4, coarse_iterations=1, refit_population=2,
                refit_iterations=1, prefix_population=2, suffix_population=2,
                iterations=1)  # fmt: skip


@pytest.mark.parametrize(
    ("argv", "match"),
    [(["--factor", "1"], "--factor: must be in (1, 8]"),
     (["--falls-per-cell", "0"], "--falls-per-cell: must be >= 1")],
)  # fmt: skip
def test_bad_arguments_are_refused(argv, match, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        blind_budget.main([*argv, "--out", str(tmp_path / "out")])
    assert exit_.value.code == 2 and match in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_tiny_run_compares_the_two_searches_fall_by_fall(tmp_path, monkeypatch):
    monkeypatch.setattr(blind_budget, "BlindCEM", lambda: TINY)
    out = tmp_path / "out"
    blind_budget.main(["--falls-per-cell", "1", "--factor", "2", "--out", str(out)])
    with open(out / "blind_budget.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6  # two v0 bins x three ground classes, one fall each
    assert {r["cell"].split(" | ")[1] for r in rows} == {"soft", "paper-like", "stiff or damped"}
    text = (out / "blind_budget.md").read_text()
    assert "prefix_population=4" in text  # the larger search: twice the stated populations
    assert len(list((out / "cache").glob("blind_optimal-*.npz"))) == 2
