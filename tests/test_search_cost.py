"""train/search_cost.py on a model other than the paper's: its envelope's cells, one search each."""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

from train import search_cost  # noqa: E402
from train.common.config import read_run_config  # noqa: E402
from train.common.scenarios import elbow_envelope_cells  # noqa: E402
from train.common.training import build, save  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TINY = ["population=2", "iterations=1", "n_knots=3", "horizon=1.0", "fine_population=2",
        "fine_iterations=1"]  # fmt: skip


def _elbow_run(path: Path) -> Path:
    """An untrained elbow run's files, as train/ppo.py writes them; its falls end at 0.6 s
    (before most hands land: the searches' bookkeeping is tested, not their landings)."""
    path.mkdir(parents=True)
    text = (ROOT / "configs" / "elbow.yaml").read_text()
    assert "  env_kwargs:\n" in text
    text = text.replace("  env_kwargs:\n", "  env_kwargs:\n    t_max: 0.6\n", 1)
    (path / "config.yaml").write_text(text + "run:\n  seed: 0\n  segment: 0\n")
    cfg = read_run_config(path)[0]
    save(build(replace(cfg, n_envs=2), seed=0, n_eval_envs=1)[0], path)
    return path


@pytest.fixture(scope="module")
def elbow_run(tmp_path_factory) -> Path:
    return _elbow_run(tmp_path_factory.mktemp("search_cost") / "run")


@pytest.mark.slow
def test_an_elbow_run_compares_the_searches_cell_by_cell(elbow_run, tmp_path):
    out = tmp_path / "out"
    search_cost.main([str(elbow_run), "--falls-per-cell", "2", "--old", *TINY,
                      "--new", *TINY, "exchange_every=1", "--out", str(out)])  # fmt: skip
    table = (out / "search_cost.md").read_text()
    rows = list(csv.DictReader((out / "search_cost.csv").read_text().splitlines()))
    cells = [line for line in table.splitlines() if line.startswith("| envelope: ")]
    assert len(cells) == 8 and "| envelope: kneeling | padded | v0 [0.5, 1.0] | 2 |" in table
    assert len(rows) == 16
    expected = {(f"envelope: {c.label}", str(i)) for c in elbow_envelope_cells() for i in (0, 1)}
    assert {(r["set"], r["fall"]) for r in rows} == expected
    for r in rows:
        assert math.isfinite(float(r["return_new"])) and math.isfinite(float(r["return_old"]))
        # the same first stage, then the exchanges' episodes (one per other fall of the cell)
        assert int(r["steps_new"]) > int(r["steps_old"])


@pytest.mark.parametrize(
    ("extra", "match"),
    [(["--falls-per-cell", "0"], "--falls-per-cell: must be >= 1"),
     (["--envelope-run", "{run}"], "--envelope-run: a run of the paper's model")],
)  # fmt: skip
def test_bad_inputs_name_the_option(elbow_run, capsys, extra, match):
    argv = [str(elbow_run), *[e.replace("{run}", str(elbow_run)) for e in extra]]
    with pytest.raises(SystemExit):
        search_cost.main(argv)
    assert match in capsys.readouterr().err
